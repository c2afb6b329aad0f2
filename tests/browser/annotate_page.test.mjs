// The annotator in a real browser: Debian's Chromium, headless, driven by playwright-core.
// Starts `aam annotate` on a copy of a bundled Cootes photo, clicks all 58 points where the
// photo's own hand-marked points are, drags one, saves, and checks the .pts written beside the
// photo against the clicks (within half a pixel). Leaves a screenshot in the output folder.
// Then, on a second photo: copies the first photo's points, deletes/undoes/redoes one (its
// draft must appear on disk), nudges one with the keyboard, zooms in and drags one, tries the
// box fit and undoes it, saves, and checks that .pts too.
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
const SECOND = '107_0766';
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
    const timer = setTimeout(() => reject(new Error(`no address from aam annotate: ${out}`)), 30000);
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
  for (const stem of [PHOTO, SECOND]) {
    fs.copyFileSync(path.join(dataDir, 'cootes', 'train', `${stem}.png`), path.join(photoDir, `${stem}.png`));
  }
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
    await page.waitForSelector(`body[data-ready="${PHOTO}.png"]`, { timeout: 30000 });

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
    await page.waitForSelector(`body[data-saved="${PHOTO}.png"]`, { timeout: 20000 });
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
    console.log(`ok: ${saved.length} points saved, worst difference to the clicks ${worst.toFixed(3)} px, ` +
      `dragged point moved ${movedBy.toFixed(1)} px; screenshot ${path.join(outDir, 'annotate-page.png')}`);

    await correctSecondPhoto(page, photoDir, saved);
    if (pageErrors.length) throw new Error(`page errors: ${pageErrors.join('; ')}`);
  } finally {
    await context.close();
    server.kill('SIGTERM');
    fs.rmSync(work, { recursive: true, force: true });
  }
}

const circles = (page) => page.locator('#overlay circle').count();
const state = (page) => page.evaluate(() => window.annotateState());

// Waits (a few seconds at most) for the page to show n points: some actions ask the server first.
async function expectCircles(page, n, what) {
  try {
    await page.waitForFunction((k) => document.querySelectorAll('#overlay circle').length === k, n, { timeout: 15000 });
  } catch {
    throw new Error(`${what}: ${await circles(page)} points shown, expected ${n}`);
  }
}

async function correctSecondPhoto(page, photoDir, first) {
  await page.keyboard.press(']');
  await page.waitForSelector(`body[data-ready="${SECOND}.png"]`, { timeout: 20000 });
  await expectCircles(page, 0, 'second photo before copying');

  await page.keyboard.press('c');  // copy the previous photo's points
  await expectCircles(page, first.length, 'after copying the previous photo');
  let s = await state(page);
  if (s.points.some((p, i) => Math.abs(p[0] - first[i][0]) > 1e-6 || Math.abs(p[1] - first[i][1]) > 1e-6)) {
    throw new Error('the copied points differ from the previous photo\'s');
  }

  await page.keyboard.press('Delete');  // point 0
  await expectCircles(page, first.length - 1, 'after Delete');
  if (!(await page.locator('#btn-save').isDisabled())) throw new Error('Save is enabled with a point missing');
  const draft = path.join(photoDir, '.aam-annotate', `${SECOND}.png.json`);
  await page.waitForSelector(`#images li[data-name="${SECOND}.png"] .state.partial`, { timeout: 15000 });
  const kept = JSON.parse(fs.readFileSync(draft, 'utf8'));
  if (kept.points[0] !== null || kept.points.filter((p) => p).length !== first.length - 1) {
    throw new Error('the draft on disk does not hold the deleted point as unplaced');
  }
  await page.keyboard.press('Control+z');
  await expectCircles(page, first.length, 'after undo');
  await page.keyboard.press('Control+y');
  await expectCircles(page, first.length - 1, 'after redo');
  await page.keyboard.press('Control+z');
  await expectCircles(page, first.length, 'after the second undo');

  await page.keyboard.press('Tab');  // current: point 1
  await page.keyboard.press('Shift+ArrowRight');  // 10 pixels right
  s = await state(page);
  if (s.current !== 1 || Math.abs(s.points[1][0] - (first[1][0] + 10)) > 1e-6) {
    throw new Error(`Tab + Shift+ArrowRight: current ${s.current}, point 1 at ${s.points[1]}`);
  }

  // Box fit: every point lands inside the box; undo brings the corrected points back.
  const before = s.points;
  const box = await page.locator('#photo').boundingBox();
  await page.keyboard.press('b');
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.7, box.y + box.height * 0.9, { steps: 6 });
  await page.mouse.up();
  s = await state(page);
  const [bx0, by0, bx1, by1] = [640 * 0.3, 480 * 0.2, 640 * 0.7, 480 * 0.9];
  if (s.points.some((p) => !p || p[0] < bx0 - 1 || p[0] > bx1 + 1 || p[1] < by0 - 1 || p[1] > by1 + 1)) {
    throw new Error('the box fit put points outside the box');
  }
  await page.screenshot({ path: path.join(outDir, 'annotate-box-fit.png') });
  await page.keyboard.press('Control+z');
  s = await state(page);
  if (JSON.stringify(s.points) !== JSON.stringify(before)) throw new Error('undo after the box fit did not restore');

  // Zoom in around point 20 and drag it: the drag is exact at any zoom.
  const zoomed = 20;
  let b = await page.locator('#photo').boundingBox();
  const at = (p) => [b.x + (p[0] * b.width) / 640, b.y + (p[1] * b.height) / 480];
  await page.mouse.move(...at(before[zoomed]));
  for (let i = 0; i < 4; ++i) await page.mouse.wheel(0, -100);
  // Four wheel notches zoom about 1.75 times: wait until the zoom has settled before measuring.
  await page.waitForFunction((s0) => window.annotateState().scale > s0 * 1.5, s.scale);
  for (let last = 0, now = -1; now !== last;) {
    last = (await state(page)).scale;
    await page.waitForTimeout(150);
    now = (await state(page)).scale;
  }
  b = await page.locator('#photo').boundingBox();
  const [zx, zy] = at(before[zoomed]);
  await page.mouse.move(zx, zy);
  await page.mouse.down();
  await page.mouse.move(zx - 30, zy + 12, { steps: 5 });
  await page.mouse.up();
  const expectedZoomed = [before[zoomed][0] - (30 * 640) / b.width, before[zoomed][1] + (12 * 480) / b.height];
  await page.keyboard.press('0');  // fit again

  await page.keyboard.press('Control+s');
  await page.waitForSelector(`body[data-saved="${SECOND}.png"]`, { timeout: 20000 });
  await page.waitForSelector(`#images li[data-name="${SECOND}.png"] .state.done`);
  const saved = readPts(path.join(photoDir, `${SECOND}.pts`));
  const expected = before.map((p) => p.slice());
  expected[zoomed] = expectedZoomed;
  let worst = 0;
  saved.forEach((p, i) => {
    const d = Math.max(Math.abs(p[0] - expected[i][0]), Math.abs(p[1] - expected[i][1]));
    worst = Math.max(worst, d);
    if (d > 0.5) throw new Error(`${SECOND} point ${i}: saved ${p}, expected ${expected[i]}`);
  });
  if (fs.existsSync(draft)) throw new Error('the second photo\'s draft is still there after saving');
  console.log(`ok: ${SECOND} corrected (copy, delete/undo/redo, nudge, box fit + undo, zoomed drag), ` +
    `worst difference ${worst.toFixed(3)} px`);
}

main().catch((e) => {
  console.error(`FAIL: ${e.message}`);
  process.exit(1);
});
