// The annotator in a real browser: Debian's Chromium, headless, driven by playwright-core.
// Starts `aam annotate` on a copy of a bundled Cootes photo, clicks all 58 points where the
// photo's own hand-marked points are, drags one, saves, and checks the .pts written beside the
// photo against the clicks (within half a pixel). Leaves a screenshot in the output folder.
//
//   node annotate_page.test.mjs AAM_EXE DATA_DIR OUT_DIR
// Exits 0 when the check passes, 1 when it fails, 77 (skipped) when Chromium or playwright-core
// is missing outside CI (CI=true makes that a failure).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';

const [aamExe, dataDir, outDir] = process.argv.slice(2);
const chromiumPath = process.env.AAM_CHROMIUM || '/usr/bin/chromium';
const PHOTO = '107_0764';
const DRAGGED = 30;
const DRAG_BY = [17, -11];  // screen pixels

function skipOrFail(why) {
  if (process.env.CI === 'true') {
    console.error(`FAIL: ${why} (CI must install it: scripts/setup.sh)`);
    process.exit(1);
  }
  console.error(`SKIP: ${why} (run scripts/setup.sh)`);
  process.exit(77);
}

function readPts(file) {
  const text = fs.readFileSync(file, 'utf8');
  const body = text.slice(text.indexOf('{') + 1, text.indexOf('}'));
  const nums = body.trim().split(/\s+/).map(Number);
  const pts = [];
  for (let i = 0; i < nums.length; i += 2) pts.push([nums[i], nums[i + 1]]);
  return pts;
}

// Starts the server on a free port and resolves with its address once it prints it.
function startServer(dir) {
  const server = spawn(aamExe, ['annotate', dir, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
  return new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`no address from aam annotate: ${out}`)), 10000);
    const take = (chunk) => {
      out += chunk;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) { clearTimeout(timer); resolve({ server, url: m[0] }); }
    };
    server.stdout.on('data', take);
    server.stderr.on('data', take);
    server.on('exit', (code) => reject(new Error(`aam annotate exited with ${code}: ${out}`)));
  });
}

async function main() {
  if (!fs.existsSync(chromiumPath)) skipOrFail(`no Chromium at ${chromiumPath}`);
  let chromium;
  try {
    const require = createRequire(import.meta.url);
    ({ chromium } = require('playwright-core'));
  } catch {
    skipOrFail('playwright-core is not installed in tests/browser (npm ci)');
  }

  fs.mkdirSync(outDir, { recursive: true });
  const work = fs.mkdtempSync(path.join(os.tmpdir(), 'aam-annotate-browser-'));
  const photoDir = path.join(work, 'photos');
  fs.mkdirSync(photoDir);
  fs.copyFileSync(path.join(dataDir, 'cootes', 'train', `${PHOTO}.png`), path.join(photoDir, `${PHOTO}.png`));
  const truth = readPts(path.join(dataDir, 'cootes', 'train', `${PHOTO}.pts`));

  const { server, url } = await startServer(photoDir);
  const context = await chromium.launchPersistentContext(path.join(work, 'profile'), {
    executablePath: chromiumPath,
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = context.pages()[0] || (await context.newPage());
    const pageErrors = [];
    page.on('pageerror', (e) => pageErrors.push(e.message));
    await page.goto(url);
    await page.waitForSelector(`body[data-ready="${PHOTO}.png"]`, { timeout: 15000 });

    // Image pixels <-> page pixels through the photo's on-screen box, as the page does.
    const box = await page.locator('#photo').boundingBox();
    const size = await page.evaluate(() => [document.getElementById('photo').naturalWidth,
      document.getElementById('photo').naturalHeight]);
    const toScreen = ([x, y]) => [box.x + (x * box.width) / size[0], box.y + (y * box.height) / size[1]];
    const toImage = ([sx, sy]) => [((sx - box.x) * size[0]) / box.width, ((sy - box.y) * size[1]) / box.height];

    // Click where the photo's hand-marked points are, on whole screen pixels.
    const expected = [];
    for (const p of truth) {
      const [sx, sy] = toScreen(p).map(Math.round);
      await page.mouse.click(sx, sy);
      expected.push(toImage([sx, sy]));
    }
    const placed = await page.locator('#overlay circle').count();
    if (placed !== truth.length) throw new Error(`${placed} points on the page after ${truth.length} clicks`);

    // Drag one point by a few pixels, in steps as a hand would.
    const [dx0, dy0] = toScreen(expected[DRAGGED]);
    await page.mouse.move(dx0, dy0);
    await page.mouse.down();
    await page.mouse.move(dx0 + DRAG_BY[0], dy0 + DRAG_BY[1], { steps: 8 });
    await page.mouse.up();
    expected[DRAGGED] = [expected[DRAGGED][0] + (DRAG_BY[0] * size[0]) / box.width,
      expected[DRAGGED][1] + (DRAG_BY[1] * size[1]) / box.height];

    await page.click('#btn-save');
    await page.waitForSelector(`body[data-saved="${PHOTO}.png"]`, { timeout: 10000 });
    await page.waitForSelector('#images li .state.done');
    await page.screenshot({ path: path.join(outDir, 'annotate-page.png') });

    const saved = readPts(path.join(photoDir, `${PHOTO}.pts`));
    if (saved.length !== truth.length) throw new Error(`the .pts has ${saved.length} points, expected ${truth.length}`);
    let worst = 0;
    saved.forEach((p, i) => {
      const d = Math.max(Math.abs(p[0] - expected[i][0]), Math.abs(p[1] - expected[i][1]));
      worst = Math.max(worst, d);
      if (d > 0.5) throw new Error(`point ${i}: saved ${p}, clicked ${expected[i]} (off by ${d.toFixed(3)} px)`);
    });
    const movedBy = Math.hypot(saved[DRAGGED][0] - truth[DRAGGED][0], saved[DRAGGED][1] - truth[DRAGGED][1]);
    if (movedBy < 5) throw new Error(`the dragged point moved only ${movedBy.toFixed(2)} px`);
    if (fs.existsSync(path.join(photoDir, '.aam-annotate', `${PHOTO}.png.json`))) {
      throw new Error('the draft is still there after a complete save');
    }
    if (pageErrors.length) throw new Error(`page errors: ${pageErrors.join('; ')}`);
    console.log(`ok: ${saved.length} points saved, worst difference to the clicks ${worst.toFixed(3)} px, ` +
      `dragged point moved ${movedBy.toFixed(1)} px; screenshot ${path.join(outDir, 'annotate-page.png')}`);
  } finally {
    await context.close();
    server.kill('SIGTERM');
    fs.rmSync(work, { recursive: true, force: true });
  }
}

main().catch((e) => {
  console.error(`FAIL: ${e.message}`);
  process.exit(1);
});
