// The annotator in a real browser: Debian's Chromium, headless, driven by playwright-core.
// Starts `aam annotate --bootstrap 2` on copies of bundled Cootes photos, two of them already
// marked (so a model is trained at start). On the first photo, which opens with a proposal, it
// clears all, then clicks all 58 points where the photo's own hand-marked points are (a click on
// a dot places the next point), drags one, saves, and checks the .pts against the clicks (within
// half a pixel). Save opens the next unmarked photo, proposed by a model retrained on 3 photos:
// one point is corrected by a drag, saved, and the .pts checked. Then, on a third photo: copies
// the previous photo's points (Shift+C), deletes/undoes/redoes one (its draft must appear on
// disk), nudges one, fits from a box and undoes it, moves and scales a feature, zooms in and
// drags one, saves, and checks that .pts too. Then the defects of issue 11: an implausible
// .pts flagged, revert to saved, Tab reaching the buttons, the photo list by keyboard, dot
// names on hover, 1024x600, the server stopped and started again, the warning on closing.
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
const MARKED = ['107_0779', '107_0780'];  // marked before the page opens: the first model's
const THIRD = '107_0783';
const TANGLED = '107_0784';  // gets an IMM .pts: 58 points in another order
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
function startServer(dir, port = 0) {
  const server = spawn(aamExe, ['annotate', dir, '--port', String(port), '--bootstrap', '2'],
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
  const train = path.join(dataDir, 'cootes', 'train');
  for (const stem of [PHOTO, SECOND, ...MARKED, THIRD, TANGLED]) {
    fs.copyFileSync(path.join(train, `${stem}.png`), path.join(photoDir, `${stem}.png`));
  }
  for (const stem of MARKED) fs.copyFileSync(path.join(train, `${stem}.pts`), path.join(photoDir, `${stem}.pts`));
  fs.copyFileSync(path.join(dataDir, 'imm', '09-1m.pts'), path.join(photoDir, `${TANGLED}.pts`));
  const truth = readPts(path.join(train, `${PHOTO}.pts`));

  let { server, url } = await startServer(photoDir);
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
    // A model of the two marked photos proposed the first photo's points; start from nothing.
    await expectCircles(page, truth.length, 'the first photo\'s proposal');
    let s0 = await state(page);
    if (!s0.proposal || s0.proposal.photos !== 2) throw new Error(`proposal: ${JSON.stringify(s0.proposal)}`);
    if (!(await page.locator('#proposal').textContent()).includes('Proposed by a model of 2 photos, fit residual')) {
      throw new Error(`proposal text: ${await page.locator('#proposal').textContent()}`);
    }
    await page.click('#btn-clear');
    await expectCircles(page, 0, 'after Clear all');
    await page.click('#btn-undo');
    await expectCircles(page, truth.length, 'after undoing Clear all');
    await page.click('#btn-clear');
    await expectCircles(page, 0, 'after Clear all again');

    // Image pixels <-> page pixels through the photo's on-screen box, as the page does.
    const box = await page.locator('#photo').boundingBox();
    const size = await page.evaluate(() => [document.getElementById('photo').naturalWidth,
      document.getElementById('photo').naturalHeight]);
    const toScreen = ([x, y]) => [box.x + (x * box.width) / size[0], box.y + (y * box.height) / size[1]];
    const toImage = ([sx, sy]) => [((sx - box.x) * size[0]) / box.width, ((sy - box.y) * size[1]) / box.height];

    // A click 2 screen pixels from a placed dot (on it) selects that dot and moves nothing;
    // Alt+click there places the next point (a landmark on top of another).
    const [cx0, cy0] = toScreen(truth[0]).map(Math.round);
    await page.mouse.click(cx0, cy0);
    await page.mouse.click(cx0 + 2, cy0);
    s0 = await state(page);
    const first = toImage([cx0, cy0]);
    if (s0.current !== 0 || s0.points[1] || Math.abs(s0.points[0][0] - first[0]) > 0.01) {
      throw new Error(`a click on a dot did not select it: current ${s0.current}, ${JSON.stringify(s0.points.slice(0, 2))}`);
    }
    await page.keyboard.press('.');
    await page.keyboard.down('Alt');
    await page.mouse.click(cx0 + 2, cy0);
    await page.keyboard.up('Alt');
    s0 = await state(page);
    if (!s0.points[1] || Math.abs(s0.points[0][0] - first[0]) > 0.01 ||
      Math.abs(s0.points[1][0] - (first[0] + (2 * size[0]) / box.width)) > 0.01) {
      throw new Error(`Alt+click on a dot did not place the next point: ${JSON.stringify(s0.points.slice(0, 2))}`);
    }
    await page.keyboard.press('Control+z');
    await page.keyboard.press('Control+z');
    await expectCircles(page, 0, 'after undoing the two clicks');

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

    await page.screenshot({ path: path.join(outDir, 'annotate-page.png') });
    await page.click('#btn-save');
    await page.waitForSelector(`body[data-saved="${PHOTO}.png"]`, { timeout: 20000 });
    await page.waitForSelector(`#images li[data-name="${PHOTO}.png"] .state.done`);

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
    console.log(`ok: proposal of a model of 2 photos shown, cleared (and undone); a click on a dot selected it, Alt+click placed the next point; ` +
      `${saved.length} points saved, worst difference to the clicks ${worst.toFixed(3)} px, ` +
      `dragged point moved ${movedBy.toFixed(1)} px; screenshot ${path.join(outDir, 'annotate-page.png')}`);

    const second = await correctProposal(page, photoDir);
    await correctSecondPhoto(page, photoDir, readPts(path.join(train, `${MARKED[1]}.pts`)), second);
    await checkDefects(page, photoDir);
    ({ server } = await serverStopsAndComesBack(page, photoDir, server, url));
    await warnsOnClose(page);
    if (pageErrors.length) throw new Error(`page errors: ${pageErrors.join('; ')}`);
  } finally {
    await context.close().catch(() => {});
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

// Save opened the next unmarked photo with a model of 3 photos' proposal: the point furthest
// from its true mark is dragged there, and the .pts must be the proposal with that one change.
async function correctProposal(page, photoDir) {
  await page.waitForSelector(`body[data-ready="${SECOND}.png"]`, { timeout: 30000 });
  await expectCircles(page, 58, 'the second photo\'s proposal');
  const s = await state(page);
  if (!s.proposal || s.proposal.photos !== 3) throw new Error(`second proposal: ${JSON.stringify(s.proposal)}`);
  const truth = readPts(path.join(dataDir, 'cootes', 'train', `${SECOND}.pts`));
  const dist = s.points.map((p, i) => Math.hypot(p[0] - truth[i][0], p[1] - truth[i][1]));
  const mean = dist.reduce((a, b) => a + b, 0) / dist.length;
  if (mean > 10) throw new Error(`the proposal is ${mean.toFixed(1)} px from the marks`);
  const worst = dist.indexOf(Math.max(...dist));
  const box = await page.locator('#photo').boundingBox();
  const scr = ([x, y]) => [box.x + (x * box.width) / 640, box.y + (y * box.height) / 480];
  const [fx, fy] = scr(s.points[worst]);
  const [tx, ty] = scr(truth[worst]);
  await page.mouse.move(fx, fy);
  await page.mouse.down();
  await page.mouse.move(tx, ty, { steps: 8 });
  await page.mouse.up();
  const expected = s.points.map((p) => p.slice());
  expected[worst] = [s.points[worst][0] + ((tx - fx) * 640) / box.width, s.points[worst][1] + ((ty - fy) * 480) / box.height];
  await page.screenshot({ path: path.join(outDir, 'annotate-proposal.png') });
  await page.keyboard.press('Control+s');
  await page.waitForSelector(`body[data-saved="${SECOND}.png"]`, { timeout: 20000 });
  const saved = readPts(path.join(photoDir, `${SECOND}.pts`));
  saved.forEach((p, i) => {
    const d = Math.max(Math.abs(p[0] - expected[i][0]), Math.abs(p[1] - expected[i][1]));
    if (d > 0.5) throw new Error(`${SECOND} point ${i}: saved ${p}, expected ${expected[i]}`);
  });
  console.log(`ok: ${SECOND} opened proposed by a model of 3 photos, ${mean.toFixed(2)} px from the marks; ` +
    `point ${worst} (${dist[worst].toFixed(1)} px off) dragged, saved`);
  return saved;
}

async function correctSecondPhoto(page, photoDir, first, second) {
  // Save opened the next photo that is not done.
  await page.waitForSelector(`body[data-ready="${THIRD}.png"]`, { timeout: 30000 });
  await expectCircles(page, 58, 'third photo, proposed');

  await page.keyboard.press('Shift+C');  // copy the previous photo's points (any case)
  await page.waitForFunction((x) => JSON.stringify(window.annotateState().points[5]) === JSON.stringify(x), first[5],
    { timeout: 15000 }).catch(() => {});
  let s = await state(page);
  if (s.points.some((p, i) => Math.abs(p[0] - first[i][0]) > 1e-6 || Math.abs(p[1] - first[i][1]) > 1e-6)) {
    throw new Error('the copied points differ from the previous photo\'s');
  }

  await page.keyboard.press('Delete');  // point 0
  await expectCircles(page, first.length - 1, 'after Delete');
  if (!(await page.locator('#btn-save').isDisabled())) throw new Error('Save is enabled with a point missing');
  const draft = path.join(photoDir, '.aam-annotate', `${THIRD}.png.json`);
  await page.waitForSelector(`#images li[data-name="${THIRD}.png"] .state.partial`, { timeout: 15000 });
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

  await page.keyboard.press('.');  // current: point 1
  await page.keyboard.press('Shift+ArrowRight');  // 10 pixels right
  s = await state(page);
  if (s.current !== 1 || Math.abs(s.points[1][0] - (first[1][0] + 10)) > 1e-6) {
    throw new Error(`. + Shift+ArrowRight: current ${s.current}, point 1 at ${s.points[1]}`);
  }

  // Box fit with a model: fitted from the box (Shift+B: any case); undo brings the points back.
  const before = s.points;
  const box = await page.locator('#photo').boundingBox();
  await page.keyboard.press('Shift+B');
  if (!(await page.locator('#btn-box.active').count())) throw new Error('Shift+B did not start the box');
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.7, box.y + box.height * 0.9, { steps: 6 });
  await page.mouse.up();
  await page.waitForFunction(() => window.annotateState().proposal?.start === 'box', null, { timeout: 15000 });
  s = await state(page);
  if (JSON.stringify(s.points) === JSON.stringify(before)) throw new Error('the box fit changed nothing');
  await page.screenshot({ path: path.join(outDir, 'annotate-box-fit.png') });
  await page.keyboard.press('Control+z');
  s = await state(page);
  if (JSON.stringify(s.points) !== JSON.stringify(before)) throw new Error('undo after the box fit did not restore');

  // A whole feature: Shift+drag on a dot of the image-right eye (18-25) moves all 8 by the same
  // amount, > enlarges it about its centre; undo twice restores.
  const eye = [18, 19, 20, 21, 22, 23, 24, 25];
  const eb = await page.locator('#photo').boundingBox();
  const [ex, ey] = [eb.x + (before[20][0] * eb.width) / 640, eb.y + (before[20][1] * eb.height) / 480];
  await page.keyboard.down('Shift');
  await page.mouse.move(ex, ey);
  await page.mouse.down();
  await page.mouse.move(ex + 12, ey - 6, { steps: 6 });
  await page.mouse.up();
  await page.keyboard.up('Shift');
  s = await state(page);
  const shift = [(12 * 640) / eb.width, (-6 * 480) / eb.height];
  for (const k of eye) {
    if (Math.abs(s.points[k][0] - before[k][0] - shift[0]) > 1e-6 || Math.abs(s.points[k][1] - before[k][1] - shift[1]) > 1e-6) {
      throw new Error(`Shift+drag: point ${k} at ${s.points[k]}, expected ${before[k]} + ${shift}`);
    }
  }
  if (Math.abs(s.points[10][0] - before[10][0]) > 1e-9) throw new Error('Shift+drag moved a point of another feature');
  const spread = (pts) => eye.reduce((a, k) => a + Math.abs(pts[k][0] - eye.reduce((m, j) => m + pts[j][0], 0) / 8), 0);
  await page.keyboard.press('>');
  const grown = await state(page);
  if (Math.abs(spread(grown.points) / spread(s.points) - 1.05) > 1e-3) throw new Error('> did not enlarge the eye by 5%');
  await page.keyboard.press('Control+z');
  await page.keyboard.press('Control+z');
  s = await state(page);
  if (JSON.stringify(s.points) !== JSON.stringify(before)) throw new Error('undo after the feature moves did not restore');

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
  await page.waitForSelector(`body[data-saved="${THIRD}.png"]`, { timeout: 20000 });
  await page.waitForSelector(`#images li[data-name="${THIRD}.png"] .state.done`);
  const saved = readPts(path.join(photoDir, `${THIRD}.pts`));
  const expected = before.map((p) => p.slice());
  expected[zoomed] = expectedZoomed;
  let worst = 0;
  saved.forEach((p, i) => {
    const d = Math.max(Math.abs(p[0] - expected[i][0]), Math.abs(p[1] - expected[i][1]));
    worst = Math.max(worst, d);
    if (d > 0.5) throw new Error(`${THIRD} point ${i}: saved ${p}, expected ${expected[i]}`);
  });
  if (fs.existsSync(draft)) throw new Error('the third photo\'s draft is still there after saving');
  console.log(`ok: ${THIRD} corrected (copy, delete/undo/redo, nudge, box fit + undo, feature move and scale + undo, ` +
    `zoomed drag), worst difference ${worst.toFixed(3)} px`);
}

// The tangled .pts: flagged in the list and on opening (Save moved there: it is not done);
// revert to saved; keyboard reach; dot names; 1024x600.
async function checkDefects(page, photoDir) {
  await page.waitForSelector(`body[data-ready="${TANGLED}.png"]`, { timeout: 20000 });
  const listed = await page.locator(`#images li[data-name="${TANGLED}.png"] .state`).textContent();
  if (listed !== 'check shape') throw new Error(`the tangled .pts is listed as "${listed}"`);
  const note = await page.locator('#status').textContent();
  if (!note.includes('does not look like a face')) throw new Error(`no warning on opening the tangled photo: ${note}`);

  // Revert to saved after a change: the saved points come back, the draft goes.
  const saved = (await state(page)).points;
  await page.keyboard.press('ArrowLeft');
  const draft = path.join(photoDir, '.aam-annotate', `${TANGLED}.png.json`);
  await page.waitForFunction(() => window.annotateState().edited);
  for (let i = 0; i < 50 && !fs.existsSync(draft); ++i) await page.waitForTimeout(100);
  if (!fs.existsSync(draft)) throw new Error('no draft after a change');
  const nudged = (await state(page)).points;
  await page.click('#btn-revert');
  await page.waitForFunction((p) => JSON.stringify(window.annotateState().points) === JSON.stringify(p), saved, { timeout: 10000 });
  if (fs.existsSync(draft)) throw new Error('Revert to saved left the draft');

  // Undo history is kept per photo while the page is open: away and back, undo the revert.
  await page.keyboard.press('[');
  await page.waitForSelector(`body[data-ready="${THIRD}.png"]`, { timeout: 20000 });
  await page.keyboard.press(']');
  await page.waitForSelector(`body[data-ready="${TANGLED}.png"]`, { timeout: 20000 });
  await page.keyboard.press('Control+z');
  if (JSON.stringify((await state(page)).points) !== JSON.stringify(nudged)) {
    throw new Error('undo after leaving the photo and coming back did not bring the change back');
  }
  await page.keyboard.press('Control+z');
  if (JSON.stringify((await state(page)).points) !== JSON.stringify(saved)) throw new Error('the second undo');

  // Dots name themselves on hover.
  const title = await page.locator('#overlay circle[data-index="10"] title').textContent();
  if (title !== '11: eye (image left) 1/8, outer corner') throw new Error(`dot title: ${title}`);

  // Tab reaches the buttons and the photo list; Enter on a photo opens it.
  await page.locator('body').focus();
  const reached = new Set();
  for (let i = 0; i < 40; ++i) {
    await page.keyboard.press('Tab');
    reached.add(await page.evaluate(() => document.activeElement.id || document.activeElement.dataset.name || ''));
  }
  for (const id of ['btn-fit', 'btn-save', 'btn-clear', 'btn-revert', `${PHOTO}.png`]) {
    if (!reached.has(id)) throw new Error(`Tab never reached ${id}: ${[...reached].join(', ')}`);
  }
  await page.locator(`#images li[data-name="${MARKED[0]}.png"]`).focus();
  await page.keyboard.press('Enter');
  await page.waitForSelector(`body[data-ready="${MARKED[0]}.png"]`, { timeout: 20000 });

  // 1024x600: every button and the key list can be reached, the photo list shows several rows
  // (annotate_issue22.test.mjs checks that they are in view without scrolling).
  await page.setViewportSize({ width: 1024, height: 600 });
  await page.waitForTimeout(200);
  for (const id of ['btn-save', 'btn-clear', 'btn-group-larger', 'images', 'btn-help']) {
    const el = page.locator(`#${id}`);
    await el.scrollIntoViewIfNeeded();
    const b = await el.boundingBox();
    if (!b || b.y < 0 || b.y + Math.min(b.height, 60) > 600) throw new Error(`#${id} cannot be brought into view at 1024x600`);
  }
  const rows = await page.evaluate(() => document.getElementById('images').clientHeight /
    document.querySelector('#images li').getBoundingClientRect().height);
  if (rows < 3) throw new Error(`the photo list shows ${rows.toFixed(1)} rows at 1024x600`);
  await page.screenshot({ path: path.join(outDir, 'annotate-1024x600.png') });
  await page.setViewportSize({ width: 1280, height: 800 });
  console.log('ok: implausible .pts flagged, revert to saved, undo kept per photo, dot names, Tab and Enter reach buttons and photos, ' +
    `1024x600 (photo list ${rows.toFixed(1)} rows)`);
}

// The server stops: the page says so plainly and keeps the change; when it is back the
// message goes and the draft arrives.
async function serverStopsAndComesBack(page, photoDir, server, url) {
  const port = Number(url.match(/:(\d+)\//)[1]);
  const exited = new Promise((resolve) => server.on('exit', resolve));
  server.kill('SIGTERM');
  await exited;
  await page.keyboard.press('ArrowUp');
  await page.waitForSelector('#server-down:not([hidden])', { timeout: 10000 });
  const text = await page.locator('#server-down').textContent();
  if (!text.includes('the annotator server is not running'.replace('the', 'The')) || !text.includes('aam annotate')) {
    throw new Error(`server-down message: ${text}`);
  }
  const next = await startServer(photoDir, port);
  await page.waitForSelector('#server-down', { state: 'hidden', timeout: 15000 });
  const draft = path.join(photoDir, '.aam-annotate', `${MARKED[0]}.png.json`);
  for (let i = 0; i < 50 && !fs.existsSync(draft); ++i) await page.waitForTimeout(100);
  if (!fs.existsSync(draft)) throw new Error('the change made while the server was down never arrived');
  console.log('ok: server stopped: plain message; started again: message gone, the change kept as a draft');
  return next;
}

// Closing the tab with changes not saved as .pts asks first.
async function warnsOnClose(page) {
  let asked = false;
  page.on('dialog', async (d) => {
    if (d.type() === 'beforeunload') asked = true;
    await d.dismiss();
  });
  await page.mouse.click(5, 5);  // a user gesture: browsers only ask after one
  await page.close({ runBeforeUnload: true });
  for (let i = 0; i < 50 && !asked; ++i) await new Promise((r) => setTimeout(r, 100));
  if (!asked) throw new Error('no warning on closing a tab with unsaved changes');
  console.log('ok: closing with unsaved changes asks first');
}

main().catch((e) => {
  console.error(`FAIL: ${e.message}`);
  process.exit(1);
});
