// The page's defects of issue 22, each checked on its own in Debian's Chromium (headless, driven
// by playwright-core), on copies of bundled Cootes photos served by `aam annotate --bootstrap 2`
// (two marked, so the first unmarked photo opens with a proposal). Every check runs even when
// an earlier one fails; the run fails if any did:
//   19 Undo disabled on an untouched proposal; undo after a drag comes back to the proposal.
//   13 A press on a dot and a 3,-2 px drag moves that dot by exactly that, and nothing else.
//   14 Two dots in one place: a click selects one, a click again the other, which a drag moves;
//      the current dot is labelled with its number.
//   16 The diagram's hover names a point as its dot does (numbered from 1, said on the page).
//   20 At 1024x600 Save, the feature and zoom buttons and the photo list are in view without
//      scrolling; ? shows the keys; an unmarked photo with no model says to click on it.
//   15 Two tabs on one photo: the second save is refused, the page says so, Reload shows the
//      first tab's points.
//   18 Save while the server is down: made when it is back (.pts written, status "Saved").
//   (issue 20) An ibug68 folder with nothing marked opens with dlib's generic landmarks.
//
//   node annotate_issue22.test.mjs AAM_EXE DATA_DIR OUT_DIR
// Exits 0 when every check passes, 1 when one fails, 77 (skipped) when Chromium or
// playwright-core is missing outside CI (CI=true makes that a failure).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';

const [aamExe, dataDir, outDir] = process.argv.slice(2);
const chromiumPath = process.env.AAM_CHROMIUM || '/usr/bin/chromium';
const FIRST = '107_0764';
const MARKED = ['107_0779', '107_0780'];
const OTHER = '107_0783';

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
  const nums = text.slice(text.indexOf('{') + 1, text.indexOf('}')).trim().split(/\s+/).map(Number);
  const pts = [];
  for (let i = 0; i < nums.length; i += 2) pts.push([nums[i], nums[i + 1]]);
  return pts;
}

function startServer(dir, port = 0, extra = []) {
  const server = spawn(aamExe, ['annotate', dir, '--port', String(port), '--bootstrap', '2', ...extra],
    { stdio: ['ignore', 'pipe', 'pipe'] });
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

async function stopServer(server) {
  const exited = new Promise((resolve) => server.on('exit', resolve));
  server.kill('SIGTERM');
  await exited;
}

const state = (page) => page.evaluate(() => window.annotateState());
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);

// Image pixels to page pixels through the photo's on-screen box, as the page does.
async function screenMap(page) {
  const box = await page.locator('#photo').boundingBox();
  const [w, h] = await page.evaluate(() => [document.getElementById('photo').naturalWidth,
    document.getElementById('photo').naturalHeight]);
  return { toScreen: ([x, y]) => [box.x + (x * box.width) / w, box.y + (y * box.height) / h],
    perPixel: box.width / w };
}

async function openPhoto(page, name) {
  await page.click(`#images li[data-name="${name}"]`);
  await page.waitForSelector(`body[data-ready="${name}"]`, { timeout: 30000 });
}

async function drag(page, [x, y], [dx, dy], steps = 4) {
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + dx, y + dy, { steps });
  await page.mouse.up();
}

// 19: nothing to undo on an untouched proposal; undo after a change returns to the proposal.
async function undoOnProposal(page) {
  const s = await state(page);
  if (!s.proposal) throw new Error('the first photo opened with no proposal');
  if (!(await page.locator('#btn-undo').isDisabled())) throw new Error('Undo is enabled on an untouched proposal');
  const { toScreen } = await screenMap(page);
  await drag(page, toScreen(s.points[40]), [12, 0]);
  if (await page.locator('#btn-undo').isDisabled()) throw new Error('Undo is disabled after a drag');
  await page.click('#btn-undo');
  const after = await state(page);
  if (!same(after.points, s.points)) throw new Error('undo after a drag did not come back to the proposal');
  if (!(await page.locator('#btn-undo').isDisabled())) throw new Error('Undo is still enabled back at the proposal');
}

// 13: a press on dot 2 and a drag of 3,-2 px moves dot 2 by that (the current point stays).
async function tinyDragMovesThatDot(page) {
  const s = await state(page);
  if (s.current === 1) throw new Error('point 2 is current already: the check needs another');
  const { toScreen, perPixel } = await screenMap(page);
  await drag(page, toScreen(s.points[1]), [3, -2], 2);
  const after = await state(page);
  const expected = [s.points[1][0] + 3 / perPixel, s.points[1][1] - 2 / perPixel];
  if (Math.hypot(after.points[1][0] - expected[0], after.points[1][1] - expected[1]) > 0.01) {
    throw new Error(`dot 2 is at ${after.points[1]}, expected ${expected}`);
  }
  const others = after.points.filter((p, i) => i !== 1 && !same(p, s.points[i])).length;
  if (others) throw new Error(`${others} other points moved (the current point ${s.current + 1} jumped?)`);
  await page.click('#btn-undo');
}

// 14: dot 21 dragged exactly onto dot 20: a click there selects one, a click again the other,
// and a drag then moves the selected one alone; the current dot shows its number.
async function coincidentDots(page) {
  const a = 19, b = 20;  // indices (points 20 and 21)
  let s = await state(page);
  const { toScreen } = await screenMap(page);
  const [ax, ay] = toScreen(s.points[a]);
  const [bx, by] = toScreen(s.points[b]);
  await drag(page, [bx, by], [ax - bx, ay - by], 6);
  s = await state(page);
  // (the pointer lands on whole or half screen pixels: within a fraction of an image pixel)
  if (Math.hypot(s.points[a][0] - s.points[b][0], s.points[a][1] - s.points[b][1]) > 0.5) {
    throw new Error(`the dots did not end in one place: ${s.points[a]} and ${s.points[b]}`);
  }
  const reached = new Set();
  for (let k = 0; k < 3; ++k) {
    await page.mouse.click(ax, ay);
    const now = await state(page);
    reached.add(now.current);
    const label = await page.locator('#overlay text.current-label').textContent().catch(() => '');
    if (label !== String(now.current + 1)) throw new Error(`the current dot is labelled "${label}", not ${now.current + 1}`);
  }
  if (!reached.has(a) || !reached.has(b)) throw new Error(`clicks on the two dots reached only ${[...reached].map((i) => i + 1)}`);
  // Select the one that is not current, then drag: only it moves.
  if ((await state(page)).current !== b) await page.mouse.click(ax, ay);
  if ((await state(page)).current !== b) throw new Error('a click again did not select the other dot');
  const before = (await state(page)).points;
  await drag(page, [ax, ay], [0, 15]);
  const after = (await state(page)).points;
  if (!same(after[a], before[a]) || same(after[b], before[b])) throw new Error('the drag did not move the selected dot alone');
  for (let k = 0; k < 2; ++k) await page.click('#btn-undo');
}

// 16: the diagram and the dot name point 11 alike, and the page says it counts from 1.
async function labelsAgree(page) {
  const dot = await page.locator('#overlay circle[data-index="10"] title').textContent();
  const diagram = await page.locator('#diagram circle[data-point="10"] title').textContent();
  if (dot !== diagram) throw new Error(`the dot says "${dot}", the diagram "${diagram}"`);
  if (!dot.startsWith('11: ')) throw new Error(`point index 10 is labelled "${dot}"`);
  const next = await page.locator('#next-point').textContent();
  const s = await state(page);
  if (!next.includes(`${s.current + 1}/58`)) throw new Error(`the current point is named "${next}"`);
  const told = await page.locator('#template-name').textContent();
  if (!told.includes('points 1-58')) throw new Error(`the page does not say how points are numbered: "${told}"`);
}

// 20: at 1024x600 the controls and the photo list are in view without scrolling; ? shows keys.
async function fitsSmallDisplay(page) {
  await page.setViewportSize({ width: 1024, height: 600 });
  await page.waitForTimeout(300);
  await page.evaluate(() => { document.getElementById('side').scrollTop = 0; });
  const ids = ['btn-save', 'btn-fit', 'btn-undo', 'btn-group-smaller', 'btn-group-larger', 'btn-zoom-in', 'btn-zoom-out',
    'btn-zoom-fit', 'btn-help', 'images'];
  const outside = [];
  for (const id of ids) {
    const b = await page.locator(`#${id}`).boundingBox({ timeout: 2000 }).catch(() => null);
    if (!b || b.x < 0 || b.y < 0 || b.x + b.width > 1024 || b.y + b.height > 600) outside.push(`#${id} ${JSON.stringify(b)}`);
  }
  const rows = await page.locator('#images li').all();
  for (const row of rows.slice(0, 3)) {
    const b = await row.boundingBox();
    if (!b || b.y + b.height > 600) outside.push(`photo row ${JSON.stringify(b)}`);
  }
  await page.screenshot({ path: path.join(outDir, 'annotate-issue22-1024x600.png') });
  await page.keyboard.press('?');
  const help = page.locator('#help');
  if (!(await help.isVisible().catch(() => false))) outside.push('? shows no key list');
  else if (!(await help.textContent()).includes('Ctrl+S')) outside.push('the key list does not name Ctrl+S');
  await page.keyboard.press('Escape');
  if (await help.isVisible().catch(() => false)) outside.push('Esc does not close the key list');
  await page.setViewportSize({ width: 1280, height: 800 });
  if (outside.length) throw new Error(`at 1024x600: ${outside.join('; ')}`);
}

// 20: a folder with nothing marked (no model): the first photo says to click on it.
async function firstPhotoSaysClick(context, work) {
  const dir = path.join(work, 'fresh');
  fs.mkdirSync(dir);
  fs.copyFileSync(path.join(dataDir, 'cootes', 'train', `${FIRST}.png`), path.join(dir, `${FIRST}.png`));
  const { server, url } = await startServer(dir);
  const page = await context.newPage();
  try {
    await page.goto(url);
    await page.waitForSelector(`body[data-ready="${FIRST}.png"]`, { timeout: 30000 });
    const text = await page.locator('#status').textContent();
    if (!/click on the photo to place the points/i.test(text)) throw new Error(`the first photo says: "${text}"`);
  } finally {
    await page.close();
    await stopServer(server);
  }
}

// Issue 20: an ibug68 folder with nothing marked: the first photo opens with dlib's generic
// landmarks (68 points) and says so.
async function firstPhotoGeneric(context, work) {
  const dir = path.join(work, 'fresh-ibug68');
  fs.mkdirSync(dir);
  const frame = 'frame_00240';
  fs.copyFileSync(path.join(dataDir, 'video', 'franck', 'train', `${frame}.png`), path.join(dir, `${frame}.png`));
  const { server, url } = await startServer(dir, 0, ['--template', 'ibug68']);
  const page = await context.newPage();
  try {
    await page.goto(url);
    await page.waitForSelector(`body[data-ready="${frame}.png"]`, { timeout: 30000 });
    const text = await page.locator('#status').textContent();
    if (!text.includes("Proposed by dlib's generic landmarks: check each point")) {
      throw new Error(`the first photo says: "${text}"`);
    }
    const s = await state(page);
    if (!s.proposal || s.points.filter((p) => p).length !== 68) throw new Error('no 68-point proposal on the page');
  } finally {
    await page.close();
    await stopServer(server);
  }
}

// 15: two tabs on one photo; the second one's save is refused and it offers to reload.
async function twoTabsConflict(context, url, photoDir) {
  const name = `${MARKED[0]}.png`;
  const pts = path.join(photoDir, `${MARKED[0]}.pts`);
  const [a, b] = [await context.newPage(), await context.newPage()];
  try {
    for (const p of [a, b]) {
      await p.goto(url);
      await p.waitForSelector('body[data-ready]', { timeout: 30000 });
      await openPhoto(p, name);
    }
    await a.bringToFront();
    await a.keyboard.press('ArrowRight');
    await a.keyboard.press('Control+s');
    await a.waitForSelector(`body[data-saved="${name}"]`, { timeout: 20000 });
    const savedByA = fs.readFileSync(pts, 'utf8');
    await b.bringToFront();
    await b.keyboard.press('ArrowLeft');
    await b.keyboard.press('Control+s');
    await b.waitForSelector('#conflict:not([hidden])', { timeout: 10000 }).catch(() => {});
    if (!(await b.locator('#conflict').isVisible().catch(() => false))) {
      throw new Error(`the second tab's save was not refused (status: ${await b.locator('#status').textContent()})`);
    }
    const said = await b.locator('#conflict').textContent();
    if (!said.includes('changed in another tab')) throw new Error(`the conflict says "${said}"`);
    if (fs.readFileSync(pts, 'utf8') !== savedByA) throw new Error('the second tab overwrote the first tab\'s save');
    await b.click('#btn-reload');
    await b.waitForSelector('#conflict', { state: 'hidden', timeout: 10000 });
    await b.waitForSelector(`body[data-ready="${name}"]`, { timeout: 20000 });
    const reloaded = (await state(b)).points;
    const onDisk = readPts(pts);
    if (reloaded.some((p, i) => Math.abs(p[0] - onDisk[i][0]) > 1e-3 || Math.abs(p[1] - onDisk[i][1]) > 1e-3)) {
      throw new Error('Reload did not show the saved points');
    }
  } finally {
    await a.close();
    await b.close();
  }
}

// 18: a Save made while the server is down is made once it is back.
async function saveWhileDown(page, photoDir, server, url) {
  const name = `${OTHER}.png`;
  await page.bringToFront();
  await openPhoto(page, name);
  await page.waitForFunction(() => window.annotateState().points.every((p) => p), null, { timeout: 20000 });
  const port = Number(url.match(/:(\d+)\//)[1]);
  await stopServer(server);
  await page.keyboard.press('ArrowDown');
  await page.keyboard.press('Control+s');
  await page.waitForSelector('#server-down:not([hidden])', { timeout: 10000 });
  const pts = path.join(photoDir, `${OTHER}.pts`);
  if (fs.existsSync(pts)) throw new Error('a .pts exists before the server is back');
  const waiting = await page.locator('#status').textContent();
  const problems = [];
  if (!/saved as soon as it is back/.test(waiting)) problems.push(`while down the status says "${waiting}"`);
  const next = await startServer(photoDir, port);
  for (let i = 0; i < 100 && !fs.existsSync(pts); ++i) await page.waitForTimeout(100);
  const text = await page.locator('#status').textContent();
  if (!fs.existsSync(pts)) {
    problems.push(`the Save made while the server was down was never made (status: "${text}")`);
    throw Object.assign(new Error(problems.join('; ')), { server: next.server });
  }
  await page.waitForFunction((n) => document.getElementById('status').textContent.includes(`Saved ${n}`), OTHER,
    { timeout: 10000 }).catch(() => {});
  const after = await page.locator('#status').textContent();
  if (!after.includes(`Saved ${OTHER}.pts`)) problems.push(`the .pts was written but the status says "${after}"`);
  if (problems.length) throw Object.assign(new Error(problems.join('; ')), { server: next.server });
  return next.server;
}

async function main() {
  if (!fs.existsSync(chromiumPath)) skipOrFail(`no Chromium at ${chromiumPath}`);
  let chromium;
  try {
    ({ chromium } = createRequire(import.meta.url)('playwright-core'));
  } catch {
    skipOrFail('playwright-core is not installed in tests/browser (npm ci)');
  }
  fs.mkdirSync(outDir, { recursive: true });
  const work = fs.mkdtempSync(path.join(os.tmpdir(), 'aam-annotate-issue22-'));
  const photoDir = path.join(work, 'photos');
  fs.mkdirSync(photoDir);
  const train = path.join(dataDir, 'cootes', 'train');
  for (const stem of [FIRST, ...MARKED, OTHER]) fs.copyFileSync(path.join(train, `${stem}.png`), path.join(photoDir, `${stem}.png`));
  for (const stem of MARKED) fs.copyFileSync(path.join(train, `${stem}.pts`), path.join(photoDir, `${stem}.pts`));

  let { server, url } = await startServer(photoDir);
  const context = await chromium.launchPersistentContext(path.join(work, 'profile'), {
    executablePath: chromiumPath, headless: true, viewport: { width: 1280, height: 800 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const failures = [];
  const check = async (what, f) => {
    try {
      await f();
      console.log(`ok: ${what}`);
    } catch (e) {
      failures.push(what);
      console.error(`FAIL: ${what}: ${e.message}`);
    }
  };
  try {
    const page = context.pages()[0] || (await context.newPage());
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.goto(url);
    await page.waitForSelector(`body[data-ready="${FIRST}.png"]`, { timeout: 30000 });
    await page.waitForFunction(() => window.annotateState().proposal, null, { timeout: 30000 }).catch(() => {});
    await check('19 undo on an untouched proposal', () => undoOnProposal(page));
    await check('13 a tiny drag of a dot moves that dot', () => tinyDragMovesThatDot(page));
    await check('14 coincident dots reachable on the photo', () => coincidentDots(page));
    await check('16 diagram and dot labels agree, numbered from 1', () => labelsAgree(page));
    await check('20 1024x600 fits; ? shows the keys', () => fitsSmallDisplay(page));
    await check('20 the first unmarked photo says to click on it', () => firstPhotoSaysClick(context, work));
    await check('issue 20: an ibug68 folder with nothing marked opens with the generic landmarks',
      () => firstPhotoGeneric(context, work));
    await check('15 two tabs: the stale save is refused and the page offers to reload', () => twoTabsConflict(context, url, photoDir));
    await check('18 a Save made while the server is down is made when it is back', async () => {
      try {
        server = await saveWhileDown(page, photoDir, server, url);
      } catch (e) {
        if (e.server) server = e.server;  // started again: stopped at the end
        throw e;
      }
    });
    if (errors.length) failures.push(`page errors: ${errors.join('; ')}`);
  } finally {
    await context.close().catch(() => {});
    server.kill('SIGTERM');
    fs.rmSync(work, { recursive: true, force: true });
  }
  if (failures.length) {
    console.error(`FAIL: ${failures.length} check(s): ${failures.join('; ')}`);
    process.exit(1);
  }
}

main().catch((e) => {
  console.error(`FAIL: ${e.message}`);
  process.exit(1);
});
