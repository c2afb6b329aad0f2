// aam annotate: mark and correct the landmarks of the photos the server lists.
// Points are kept in image pixels (origin top-left); a point not placed yet is null.
// Edits are kept as a draft on the server a moment after each change; Save writes the .pts.
'use strict';

const SVG = 'http://www.w3.org/2000/svg';
const DRAFT_DELAY_MS = 800;
const CLICK_SLOP_PX = 4;  // a press off the dots that moves less than this is a click, not a pan
const DOT_HIT_PX = 5;     // a press this close to a dot's centre (screen pixels) is on the dot

const $ = (id) => document.getElementById(id);

const app = {
  template: null,
  images: [],      // [{name, state, source}]
  index: -1,       // open photo in `images`
  width: 0, height: 0,
  points: [],      // [[x, y] | null], one per template point
  current: 0,      // the point the next click places (or moves)
  undo: [], redo: [],
  history: {},     // per photo while the page is open: {undo, redo}
  fixed: new Set(),  // points the person placed or moved on this photo: held by Fit
  dirty: false,    // changed since the last draft or save
  edited: false,   // changed since the photo was opened, saved or reverted
  model: null,     // /api/model
  proposal: null,  // the fit shown on this photo: {photos, source, residual, confidence, start}
  hasSaved: false, // the open photo has a saved .pts or .asf
  serverDown: false,
  pendingSave: null, // the photo whose Save failed while the server was down: retried when it is back
  versions: {},    // per photo: the version of its saved points and draft the page last read or wrote
  conflict: null,  // a photo whose write was refused as stale (changed in another tab): {name}
  boxMode: false,
  view: { s: 1, tx: 0, ty: 0 },
  draftTimer: null,
  gesture: null,   // the pointer gesture in progress
};

// ---- server ------------------------------------------------------------------------------

// Writes go one after another so that a draft can never land after the save it preceded.
let writeQueue = Promise.resolve();

async function request(method, url, body) {
  if (typeof url === 'function') url = url();
  if (typeof body === 'function') body = body();
  // keepalive: a draft sent as the page closes still arrives.
  const init = { method, headers: {}, keepalive: method !== 'GET' };
  // Every write is sent as JSON (the server refuses others), a DELETE without a body too.
  if (method !== 'GET') init.headers['Content-Type'] = 'application/json';
  if (body !== undefined) init.body = JSON.stringify(body);
  let res;
  try {
    res = await fetch(url, init);
  } catch (e) {
    serverDown();
    throw new Error('the annotator server is not running');
  }
  if (app.serverDown) serverBack();
  const data = await res.json().catch(() => ({}));
  if (!res.ok) {
    const error = new Error(data.error || `${method} ${url}: HTTP ${res.status}`);
    error.status = res.status;
    throw error;
  }
  return data;
}

// The server stopped: say so plainly, keep the page's state, and try again every 2 seconds.
const DOWN_TEXT = 'The annotator server is not running: your last change is kept in this page; ' +
  'start `aam annotate` again.';
function serverDown() {
  if (app.serverDown) return;
  app.serverDown = true;
  const banner = $('server-down');
  banner.textContent = DOWN_TEXT;
  banner.hidden = false;
  const retry = async () => {
    try {
      await fetch('/api/model', { cache: 'no-store' });
      serverBack();
    } catch {
      app.retryTimer = setTimeout(retry, 2000);
    }
  };
  app.retryTimer = setTimeout(retry, 2000);
}

function serverBack() {
  app.serverDown = false;
  clearTimeout(app.retryTimer);
  $('server-down').hidden = true;
  // A Save that failed while the server was down is made now (unless the photo changed since).
  if (app.pendingSave && app.index >= 0 && app.pendingSave === app.images[app.index].name) {
    save();
  } else if (app.dirty) {
    saveDraft();
  }
}

// `name`: the photo written; the answer's version of its points is kept before the next write
// in the queue is sent (which sends it back).
function queueWrite(method, url, body, name) {
  const result = writeQueue.then(() => request(method, url, body)).then((data) => {
    if (name && data.version) app.versions[name] = data.version;
    return data;
  });
  writeQueue = result.catch(() => {});
  return result;
}

const enc = encodeURIComponent;

// ---- state changes -----------------------------------------------------------------------

const clone = (pts) => pts.map((p) => (p ? [p[0], p[1]] : null));
const placedCount = () => app.points.filter((p) => p).length;
const clampX = (x) => Math.min(Math.max(x, 0), app.width);
const clampY = (y) => Math.min(Math.max(y, 0), app.height);

function remember() {
  app.undo.push(clone(app.points));
  if (app.undo.length > 500) app.undo.shift();
  app.redo = [];
}

function changed() {
  app.dirty = true;
  app.edited = true;
  app.pendingSave = null;  // changed after a failed Save: the next Save is the person's
  clearTimeout(app.draftTimer);
  app.draftTimer = setTimeout(saveDraft, DRAFT_DELAY_MS);
  render();
}

function nextUnplaced(from) {
  const n = app.points.length;
  for (let k = 1; k <= n; ++k) {
    const i = (from + k) % n;
    if (!app.points[i]) return i;
  }
  return from;
}

// Where to start on a shape: its first unplaced point, or the first point when all are placed.
function firstCurrent() {
  const i = app.points.findIndex((p) => !p);
  return i >= 0 ? i : 0;
}

function placeCurrent(x, y) {
  remember();
  app.points[app.current] = [clampX(x), clampY(y)];
  app.fixed.add(app.current);
  app.current = nextUnplaced(app.current);
  changed();
}

// The group (feature) a point belongs to: its points, or just the point when it has none.
function groupOf(i) {
  const g = app.template.groups.find((group) => group.points.includes(i));
  return g ? g.points : [i];
}

// Moves a whole group by (dx, dy) image pixels from where it was (`from`: a copy of the points).
function moveGroup(ids, from, dx, dy) {
  for (const k of ids) if (from[k]) app.points[k] = [clampX(from[k][0] + dx), clampY(from[k][1] + dy)];
  render();
}

// Scales the current point's group about its centre.
function scaleGroup(factor) {
  const ids = groupOf(app.current).filter((k) => app.points[k]);
  if (!ids.length) return;
  remember();
  const cx = ids.reduce((s, k) => s + app.points[k][0], 0) / ids.length;
  const cy = ids.reduce((s, k) => s + app.points[k][1], 0) / ids.length;
  for (const k of ids) {
    const [x, y] = app.points[k];
    app.points[k] = [clampX(cx + (x - cx) * factor), clampY(cy + (y - cy) * factor)];
  }
  changed();
}

function clearAll() {
  if (!placedCount()) return;
  remember();
  app.points = app.points.map(() => null);
  app.fixed.clear();
  app.current = 0;
  app.proposal = null;
  changed();
  status('Cleared every point (Undo brings them back).');
}

// Revert to saved: the draft is dropped and the saved points (or none) come back; undoable.
async function revertToSaved() {
  if (app.index < 0) return;
  const name = app.images[app.index].name;
  clearTimeout(app.draftTimer);
  await writeQueue;
  let data;
  try {
    data = await queueWrite('DELETE', () => `/api/draft/${enc(name)}?version=${enc(app.versions[name] || '')}`, undefined, name);
  } catch (e) {
    if (e.status === 409) return showConflict(name);
    throw e;
  }
  remember();
  app.points = data.points;
  app.fixed.clear();
  app.current = firstCurrent();
  app.dirty = false;
  app.edited = false;
  app.proposal = null;
  setState(name, data.state, data.source);
  render();
  status(data.source ? `Back to the saved ${data.source} file.` : 'Back to no points (nothing was saved).');
}

function movePoint(i, x, y) {
  app.points[i] = [clampX(x), clampY(y)];
  render();
}

function deleteCurrent() {
  if (!app.points[app.current]) return;
  remember();
  app.points[app.current] = null;
  changed();
}

function step(stack, other) {
  if (!stack.length) return;
  other.push(clone(app.points));
  app.points = stack.pop();
  // The next click places the first point the undo (or redo) left unplaced.
  if (app.points.some((p) => !p)) app.current = firstCurrent();
  changed();
}

function selectPoint(i) {
  const n = app.points.length;
  app.current = ((i % n) + n) % n;
  render();
}

function nudge(dx, dy) {
  const p = app.points[app.current];
  if (!p) return;
  remember();
  app.fixed.add(app.current);
  app.points[app.current] = [clampX(p[0] + dx), clampY(p[1] + dy)];
  changed();
}

// The template's mean shape (unit box) stretched over a box in image pixels.
function fitToBox(x0, y0, x1, y1) {
  const mean = app.template.mean_shape;
  if (!mean) return;
  const [left, right] = [Math.min(x0, x1), Math.max(x0, x1)];
  const [top, bottom] = [Math.min(y0, y1), Math.max(y0, y1)];
  if (right - left < 5 || bottom - top < 5) return status('The box is too small: drag around the whole face.', true);
  if (app.model && app.model.has_model && right - left >= 8 && bottom - top >= 8) {
    return propose({ start: 'box', box: [left, top, right - left, bottom - top] });
  }
  remember();
  app.points = mean.map(([u, v]) => [clampX(left + u * (right - left)), clampY(top + v * (bottom - top))]);
  app.current = 0;
  changed();
  status(`Started from the ${app.template.start_shape_source} mean shape: drag the points into place.`);
}

async function copyPrevious() {
  if (app.index <= 0) return status('There is no previous photo.', true);
  const prev = app.images[app.index - 1].name;
  const data = await request('GET', `/api/points/${enc(prev)}`);
  if (!data.points.some((p) => p)) return status(`${prev} has no points to copy.`, true);
  remember();
  app.points = data.points.map((p) => (p ? [clampX(p[0]), clampY(p[1])] : null));
  app.current = firstCurrent();
  changed();
  status(`Copied the points of ${prev}.`);
}

// ---- proposals ---------------------------------------------------------------------------

// Asks the server to fit the model; the result replaces the points (undoable). `quiet`: the
// photo has just opened, so the untouched proposal is not kept as a draft.
async function propose(body, quiet = false) {
  const name = app.images[app.index].name;
  status(app.model && app.model.generic && !app.model.has_model ? "Finding the face with dlib's generic landmarks..."
    : 'Fitting the model...');
  const data = await request('POST', `/api/fit/${enc(name)}`, body);
  if (app.images[app.index].name !== name) return;
  // An opening proposal is where the photo starts, not a change: nothing to undo yet, and
  // undoing a later change comes back to it.
  if (!quiet) remember();
  app.points = data.points.map((p, i) => (app.fixed.has(i) && body.fixed ? app.points[i] : p));
  app.current = 0;
  app.proposal = { photos: data.model.photos, source: data.model.source, residual: data.residual,
    confidence: data.confidence, start: data.start, generic: Boolean(data.generic) };
  if (quiet) {
    render();  // untouched: no draft until the person changes something
  } else {
    changed();
  }
  // The generic landmarks (no model of this person yet): not a fit, so no residual to judge by.
  if (data.generic) return status(`${proposalText()}: check each point.`);
  // An uncertain fit may have missed the face (a head turned as in no marked photo): say what
  // starts it again from the person's side.
  status(data.confidence === 'good' ? `${proposalText()}: drag what is off, or fix a few points and press Fit again.`
    : `${proposalText()}: check it. If it missed the face, press B and drag a box around the face, or drag a ` +
      'few points onto their places and press Fit.');
}

function proposalText() {
  const p = app.proposal;
  if (!p) return '';
  if (p.generic) return "Proposed by dlib's generic landmarks";
  const by = p.photos ? `a model of ${p.photos} photos` : p.source;
  return `Proposed by ${by}, fit residual ${p.residual.toFixed(3)} (${p.confidence})`;
}

// Fit: from the points as they are, holding the ones the person placed or moved; with no
// points, the way a photo opens (from the previous marked photo, else automatically).
function fitNow() {
  if (!app.model || !app.model.has_model) {
    return status(app.model && app.model.bootstrap ? `No model yet: one is trained once ${app.model.bootstrap} photos ` +
      `are marked (${app.model.marked} so far).` : 'No model to fit.', true);
  }
  const placed = placedCount();
  const fixed = [...app.fixed].filter((i) => app.points[i]);
  if (placed >= 3 && (placed === app.points.length || fixed.length >= 3)) {
    return propose({ start: 'points', points: app.points, fixed });
  }
  return propose({});
}

async function refreshModel() {
  try {
    app.model = await request('GET', '/api/model');
  } catch {
    return;
  }
  renderModel();
  if (app.model.training) setTimeout(refreshModel, 500);
}

function renderModel() {
  const m = app.model;
  let text = 'No model: marking by hand.';
  if (m && m.has_model) text = `Model: ${m.source}${m.training ? ' (retraining...)' : ''}.`;
  else if (m && m.bootstrap) text = `A model is trained once ${m.bootstrap} photos are marked (${m.marked} so far)` +
    `${m.training ? ': training...' : '.'}` + (m.generic ? " Until then dlib's generic landmarks propose the points." : '');
  if (m && m.error) text += ` Training failed: ${m.error}`;
  $('model-status').textContent = text;
  $('proposal').textContent = proposalText();
  $('proposal').className = app.proposal ? app.proposal.confidence : '';
  $('btn-fit').disabled = !(m && m.has_model);
}

// ---- saving ------------------------------------------------------------------------------

// A write's body with the version of the photo's points the page last saw, read as the write
// is sent (an earlier write in the queue may have changed it).
const versioned = (name, points) => () => ({ points, version: app.versions[name] });

function saveDraft() {
  clearTimeout(app.draftTimer);
  if (!app.dirty || app.index < 0 || app.conflict) return Promise.resolve();
  const name = app.images[app.index].name;
  app.dirty = false;
  return queueWrite('PUT', `/api/draft/${enc(name)}`, versioned(name, clone(app.points)), name)
    .then((data) => {
      setState(name, data.state, data.state === 'partial' ? 'draft' : app.images[app.index]?.source);
    })
    .catch((e) => {
      app.dirty = true;
      if (e.status === 409) showConflict(name);
      else status(`Draft not kept: ${e.message}`, true);
    });
}

// Another tab or program changed the photo's points since this page read them: nothing is
// overwritten; the page says so and offers to reload them (Undo then still has this page's).
function showConflict(name) {
  app.conflict = { name };
  $('conflict-text').textContent = `${name} was changed in another tab or program since this page read it. ` +
    'Your change is not saved, so as not to overwrite that one.';
  $('conflict').hidden = false;
  status(`Not saved: ${name} was changed elsewhere. Reload it to see that change.`, true);
}

async function reloadConflicted() {
  const name = app.conflict && app.conflict.name;
  app.conflict = null;
  $('conflict').hidden = true;
  const index = app.images.findIndex((i) => i.name === name);
  if (index < 0) return;
  if (index === app.index) Object.assign(app, { dirty: false, edited: false, pendingSave: null });
  await openImage(index);
}

async function save() {
  if (app.index < 0) return;
  const name = app.images[app.index].name;
  if (placedCount() !== app.points.length) {
    return status(`Place all ${app.points.length} points before saving (${placedCount()} so far).`, true);
  }
  if (app.conflict) return showConflict(app.conflict.name);
  clearTimeout(app.draftTimer);
  app.dirty = false;
  try {
    const data = await queueWrite('PUT', `/api/points/${enc(name)}`, versioned(name, clone(app.points)), name);
    app.pendingSave = null;
    app.edited = false;
    setState(name, data.state, 'pts');
    const saved = `Saved ${name.replace(/\.[^.]+$/, '')}.pts` +
      (data.state === 'implausible' ? ': these points do not look like a face of the template; check their order.' : '.');
    document.body.dataset.saved = name;
    await refreshModel();
    // On to the next photo that is not done (after this one, then from the top).
    const n = app.images.length;
    for (let k = 1; k < n; ++k) {
      const i = (app.index + k) % n;
      if (app.images[i].state !== 'done') {
        await openImage(i);
        status(`${saved} ${$('status').textContent}`);
        return;
      }
    }
    status(`${saved} Every photo is done.`);
  } catch (e) {
    app.dirty = true;
    if (e.status === 409) return showConflict(name);
    if (app.serverDown) {
      // Kept, and made as soon as the server answers again (serverBack).
      app.pendingSave = name;
      $('server-down').textContent = `${DOWN_TEXT} Your Save of ${name} is made as soon as it is back.`;
      return status(`Not saved yet: the server is not running. ${name} is saved as soon as it is back.`, true);
    }
    status(`Not saved: ${e.message}`, true);
  }
}

function setState(name, state, source) {
  const info = app.images.find((i) => i.name === name);
  if (info) Object.assign(info, { state, source });
  renderList();
}

// ---- photos ------------------------------------------------------------------------------

async function openImage(index) {
  if (index < 0 || index >= app.images.length) return;
  await saveDraft();
  if (app.index >= 0) app.history[app.images[app.index].name] = { undo: app.undo, redo: app.redo };
  const name = app.images[index].name;
  delete document.body.dataset.ready;
  const data = await request('GET', `/api/points/${enc(name)}`);
  const photo = $('photo');
  await new Promise((resolve, reject) => {
    photo.onload = resolve;
    photo.onerror = () => reject(new Error(`cannot show ${name}`));
    photo.src = `/api/images/${enc(name)}`;
  });
  const kept = app.history[name] || { undo: [], redo: [] };
  Object.assign(app, { index, width: data.width, height: data.height, undo: kept.undo, redo: kept.redo, dirty: false,
    edited: data.source === 'draft', proposal: null, fixed: new Set(), lastClick: null });
  app.versions[name] = data.version;
  app.points = data.points;
  app.current = firstCurrent();
  photo.width = app.width;
  photo.height = app.height;
  const overlay = $('overlay');
  overlay.setAttribute('width', app.width);
  overlay.setAttribute('height', app.height);
  overlay.setAttribute('viewBox', `0 0 ${app.width} ${app.height}`);
  fitView();
  renderList();
  const from = { draft: 'the unsaved draft', pts: 'its .pts file', asf: 'its .asf file' }[data.source];
  const start = `Click on the photo to place the points one after another, starting with 1: ${app.template.points[0]} ` +
    '(red in the diagram). Press ? for the keys.';
  status((from ? `${name}: points from ${from}.` : `${name}: no points yet. ${start}`) + (data.note ? ` ${data.note}` : ''),
    Boolean(data.note));
  app.hasSaved = data.has_saved;
  // An unmarked photo opens with the model's proposal, or before the person's model exists
  // (ibug68) with the generic landmarks'; where they find no face, the clicks as without.
  const proposeOpening = () => propose({}, true).catch((e) => status(app.model.generic && !app.model.has_model
    ? `${name}: no points yet (${e.message}). ${start}` : `No proposal: ${e.message}`, !app.model.generic));
  if (!data.source && app.model && app.model.has_model && !app.model.training) {
    await proposeOpening();
  } else if (!data.source && app.model && app.model.training) {
    await waitForModel();
    if (app.index === index && !placedCount() && (app.model.has_model || app.model.generic)) await proposeOpening();
  } else if (!data.source && app.model && app.model.generic) {
    await proposeOpening();
  }
  renderModel();
  document.body.dataset.ready = name;
}

// Waits (at most 20 s) for a training under way, so a photo opened just after a save gets the
// model that includes it.
async function waitForModel() {
  for (let i = 0; i < 80 && app.model && app.model.training; ++i) {
    await new Promise((r) => setTimeout(r, 250));
    app.model = await request('GET', '/api/model').catch(() => app.model);
  }
}

async function loadImages() {
  app.images = await request('GET', '/api/images');
  renderList();
  if (!app.images.length) return status('No photos in this folder.', true);
  const firstOpen = app.images.findIndex((i) => i.state !== 'done');
  await openImage(firstOpen >= 0 ? firstOpen : 0);
}

// ---- view: zoom and pan ------------------------------------------------------------------

function applyView() {
  const { s, tx, ty } = app.view;
  $('canvas').style.transform = `translate(${tx}px, ${ty}px) scale(${s})`;
  render();
}

function fitView() {
  const stage = $('stage').getBoundingClientRect();
  const s = Math.min(stage.width / app.width, (stage.height - 30) / app.height) * 0.96;
  app.view = { s, tx: (stage.width - app.width * s) / 2, ty: (stage.height - 30 - app.height * s) / 2 };
  applyView();
}

function zoomAt(factor, clientX, clientY) {
  const stage = $('stage').getBoundingClientRect();
  const cx = clientX === undefined ? stage.width / 2 : clientX - stage.left;
  const cy = clientY === undefined ? stage.height / 2 : clientY - stage.top;
  const v = app.view;
  const s = Math.min(Math.max(v.s * factor, 0.05), 40);
  app.view = { s, tx: cx - ((cx - v.tx) * s) / v.s, ty: cy - ((cy - v.ty) * s) / v.s };
  applyView();
}

// Client (page) coordinates to image pixels, through the photo's on-screen box.
function toImage(clientX, clientY) {
  const r = $('photo').getBoundingClientRect();
  return [((clientX - r.left) * app.width) / r.width, ((clientY - r.top) * app.height) / r.height];
}

// ---- pointer gestures --------------------------------------------------------------------

// The placed dots within DOT_HIT_PX screen pixels of a pointer, by index (several when
// landmarks coincide, as the inner lips of a closed mouth do).
function dotsAt(clientX, clientY) {
  const r = $('photo').getBoundingClientRect();
  const perPixel = r.width / app.width;  // screen pixels per image pixel
  const [x, y] = toImage(clientX, clientY);
  const under = [];
  app.points.forEach((p, i) => {
    if (p && Math.hypot(p[0] - x, p[1] - y) * perPixel <= DOT_HIT_PX) under.push(i);
  });
  return under;
}

// Which of the dots under a press it takes: the current point when it is one of them (so a
// point picked by clicking again is the one dragged next), else the nearest.
function pickDot(under, clientX, clientY) {
  if (under.includes(app.current)) return app.current;
  const [x, y] = toImage(clientX, clientY);
  const off = (i) => Math.hypot(app.points[i][0] - x, app.points[i][1] - y);
  return under.reduce((best, i) => (off(i) < off(best) ? i : best));
}

function onPointerDown(e) {
  if (app.index < 0 || e.button > 1) return;
  // The boxes over the photo (help, a conflict's Reload) take their own clicks.
  if (e.target.closest && e.target.closest('#help, #conflict')) return;
  // No text selection or native drag may start: the browser would cancel the pointer stream.
  e.preventDefault();
  const stage = $('stage');
  stage.setPointerCapture(e.pointerId);
  // Alt+click places the current point even on a dot (a landmark on top of another).
  const under = e.button === 0 && !app.boxMode && !e.altKey ? dotsAt(e.clientX, e.clientY) : [];
  if (under.length) {
    // A press on a dot takes that dot at once: however small the drag, it moves that dot and
    // no other (it used to count as a click below 4 pixels and move the current point there).
    const i = pickDot(under, e.clientX, e.clientY);
    app.gesture = { kind: 'grab', i, under, wasCurrent: i === app.current, x: e.clientX, y: e.clientY,
      start: app.points[i].slice(), before: clone(app.points), group: e.shiftKey ? groupOf(i) : null };
    app.current = i;
    render();
  } else if (app.boxMode && e.button === 0) {
    const [x, y] = toImage(e.clientX, e.clientY);
    app.gesture = { kind: 'box', x0: x, y0: y, x1: x, y1: y };
  } else {
    app.gesture = { kind: 'press', x: e.clientX, y: e.clientY, tx: app.view.tx, ty: app.view.ty, moved: false };
  }
}

function onPointerMove(e) {
  const g = app.gesture;
  if (!g) return;
  if (g.kind === 'grab') {
    const r = $('photo').getBoundingClientRect();
    const dx = ((e.clientX - g.x) * app.width) / r.width, dy = ((e.clientY - g.y) * app.height) / r.height;
    if (g.group) moveGroup(g.group, g.before, dx, dy);
    else movePoint(g.i, g.start[0] + dx, g.start[1] + dy);
  } else if (g.kind === 'box') {
    [g.x1, g.y1] = toImage(e.clientX, e.clientY);
    render();
  } else if (g.moved || Math.hypot(e.clientX - g.x, e.clientY - g.y) > CLICK_SLOP_PX) {
    g.moved = true;
    $('stage').classList.add('panning');
    app.view.tx = g.tx + e.clientX - g.x;
    app.view.ty = g.ty + e.clientY - g.y;
    applyView();
  }
}

// A click on a dot selects it; a click again on the current one selects the next dot under the
// pointer, so coincident points can all be reached on the photo.
function clickedDot(g) {
  if (g.wasCurrent && g.under.length > 1) app.current = g.under[(g.under.indexOf(g.i) + 1) % g.under.length];
  render();
  const n = app.current + 1;
  const others = g.under.length > 1 ? ` (${g.under.length} points here: click again for the next)` : '';
  status(`Point ${n}: ${app.template.points[app.current]} selected${others}. Drag it, or move it with the arrows.`);
}

function onPointerUp(e) {
  const g = app.gesture;
  app.gesture = null;
  $('stage').classList.remove('panning');
  if (!g) return;
  if (g.kind === 'grab') {
    const p = app.points[g.i];
    if (p[0] !== g.start[0] || p[1] !== g.start[1]) {
      app.undo.push(g.before);
      app.redo = [];
      for (const k of g.group || [g.i]) app.fixed.add(k);
      changed();
    } else {
      clickedDot(g);
    }
  } else if (g.kind === 'box') {
    setBoxMode(false);
    fitToBox(g.x0, g.y0, g.x1, g.y1);
    render();
  } else if (!g.moved && e.button === 0) {
    const [x, y] = toImage(e.clientX, e.clientY);
    if (x < 0 || y < 0 || x > app.width || y > app.height) return status('Click inside the photo to place a point.', true);
    placeCurrent(x, y);
  }
}

function setBoxMode(on) {
  app.boxMode = on && Boolean(app.template.mean_shape);
  $('btn-box').classList.toggle('active', app.boxMode);
  if (app.boxMode) status('Drag a box from the top of the eyebrows to the chin, ear to ear.');
}

// ---- keys --------------------------------------------------------------------------------

function toggleHelp(show = $('help').hidden) {
  $('help').hidden = !show;
}

function onKey(e) {
  if (e.key === '?' || (e.key === 'Escape' && !$('help').hidden)) {
    e.preventDefault();
    return toggleHelp(e.key === '?' ? undefined : false);
  }
  if (app.index < 0) return;
  // Keys typed into the photo list or a button are theirs (Enter, Space).
  if ((e.key === 'Enter' || e.key === ' ') && e.target !== document.body) return;
  const ctrl = e.ctrlKey || e.metaKey;
  // Letters whatever Shift or Caps Lock do to them.
  const k = e.key.length === 1 && /[a-z]/i.test(e.key) ? e.key.toLowerCase() : e.key;
  const big = e.shiftKey ? 10 : 1;
  const actions = {
    '.': () => selectPoint(app.current + 1),
    ',': () => selectPoint(app.current - 1),
    Delete: deleteCurrent,
    Backspace: deleteCurrent,
    ']': () => openImage(app.index + 1),
    '[': () => openImage(app.index - 1),
    PageDown: () => openImage(app.index + 1),
    PageUp: () => openImage(app.index - 1),
    ArrowLeft: () => nudge(-big, 0),
    ArrowRight: () => nudge(big, 0),
    ArrowUp: () => nudge(0, -big),
    ArrowDown: () => nudge(0, big),
    '+': () => zoomAt(1.25),
    '=': () => zoomAt(1.25),
    '-': () => zoomAt(0.8),
    '0': fitView,
    b: () => setBoxMode(!app.boxMode),
    c: copyPrevious,
    f: fitNow,
    '<': () => scaleGroup(1 / 1.05),
    '>': () => scaleGroup(1.05),
    Escape: () => setBoxMode(false),
  };
  let action = actions[k];
  if (e.altKey) action = undefined;
  if (ctrl) {
    const key = k.toLowerCase();
    action = { z: () => (e.shiftKey ? step(app.redo, app.undo) : step(app.undo, app.redo)),
      y: () => step(app.redo, app.undo), s: save }[key];
  }
  if (!action) return;
  e.preventDefault();
  Promise.resolve(action()).catch((err) => status(err.message, true));
}

// ---- drawing -----------------------------------------------------------------------------

function el(name, attrs, parent) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

// Mesh triangles, group outlines and extra lines over `pts`, skipping what is not placed.
function drawStructure(svg, pts, width) {
  const t = app.template;
  const path = (ids, closed) => {
    const seg = [];
    for (let k = 0; k + 1 < ids.length + (closed ? 1 : 0); ++k) {
      const a = pts[ids[k]], b = pts[ids[(k + 1) % ids.length]];
      if (a && b) seg.push(`M${a[0]} ${a[1]}L${b[0]} ${b[1]}`);
    }
    return seg.join('');
  };
  const mesh = t.triangles.map((tri) => path(tri, true)).join('');
  if (mesh) el('path', { d: mesh, class: 'mesh', 'stroke-width': width * 0.6 }, svg);
  const outline = t.groups.map((g) => path(g.points, g.closed)).join('') +
    t.lines.map((l) => path(l, false)).join('');
  if (outline) el('path', { d: outline, class: 'outline', 'stroke-width': width }, svg);
}

function renderOverlay() {
  const svg = $('overlay');
  svg.replaceChildren();
  const unit = 1 / app.view.s;  // one screen pixel in image pixels
  drawStructure(svg, app.points, 1.2 * unit);
  // The current point is drawn last, so that it is the one seen where dots coincide, and
  // labelled with its number.
  const order = app.points.map((_, i) => i).filter((i) => i !== app.current).concat([app.current]);
  for (const i of order) {
    const p = app.points[i];
    if (!p) continue;
    const c = el('circle', { cx: p[0], cy: p[1], r: (i === app.current ? 5 : 4) * unit, 'stroke-width': unit,
      class: i === app.current ? 'current' : '', 'data-index': i }, svg);
    el('title', {}, c).textContent = pointLabel(i);
  }
  const cur = app.points[app.current];
  if (cur) {
    el('text', { x: cur[0] + 7 * unit, y: cur[1] - 6 * unit, 'font-size': 13 * unit, 'stroke-width': 3 * unit,
      class: 'current-label' }, svg).textContent = String(app.current + 1);
  }
  const g = app.gesture;
  if (g && g.kind === 'box') {
    el('rect', { x: Math.min(g.x0, g.x1), y: Math.min(g.y0, g.y1), width: Math.abs(g.x1 - g.x0),
      height: Math.abs(g.y1 - g.y0), class: 'box', 'stroke-width': 1.5 * unit }, svg);
  }
}

// Points are numbered from 1 on the page, as in the iBUG charts: point k is the k-th line of the
// .pts file (the server's API counts from 0).
const pointLabel = (i) => `${i + 1}: ${app.template.points[i]}`;

// The template's mean shape in a 200x200 box (or points on a circle when it has none).
function diagramShape() {
  const t = app.template;
  const n = t.points.length;
  if (!t.mean_shape) return t.points.map((_, i) => [100 + 95 * Math.sin((2 * Math.PI * i) / n), 100 - 95 * Math.cos((2 * Math.PI * i) / n)]);
  return t.mean_shape.map(([u, v]) => [u * 200, v * 200]);
}

function renderDiagram() {
  const svg = $('diagram');
  svg.replaceChildren();
  const shape = diagramShape();
  drawStructure(svg, shape, 1);
  shape.forEach((p, i) => {
    const c = el('circle', { cx: p[0], cy: p[1], r: i === app.current ? 4.5 : 2.6, 'data-point': i,
      class: [app.points[i] ? 'placed' : '', i === app.current ? 'current' : ''].join(' ') }, svg);
    el('title', {}, c).textContent = pointLabel(i);
  });
  const done = placedCount();
  const n = app.points.length;
  const verb = app.points[app.current] ? 'Current' : 'Next';
  $('next-point').innerHTML = '';
  const b = document.createElement('b');
  b.textContent = `${verb}: ${app.current + 1}/${n} ${app.template.points[app.current]}`;
  $('next-point').append(b, document.createElement('br'), `${done} of ${n} placed`);
}

function renderList() {
  const ol = $('images');
  ol.replaceChildren();
  app.images.forEach((info, i) => {
    const li = document.createElement('li');
    li.className = i === app.index ? 'open' : '';
    li.dataset.name = info.name;
    const name = document.createElement('span');
    name.textContent = info.name;
    const state = document.createElement('span');
    state.className = `state ${info.state}`;
    state.textContent = { none: 'no points', partial: 'partly marked', done: 'done',
      implausible: 'check shape' }[info.state];
    if (info.state === 'implausible') li.title = 'The points do not look like a face of the template (another scheme\'s order?)';
    li.append(name, state);
    li.tabIndex = 0;
    li.setAttribute('role', 'button');
    const open = () => openImage(i).catch((e) => status(e.message, true));
    li.addEventListener('click', open);
    li.addEventListener('keydown', (e) => {
      if (e.key === 'Enter' || e.key === ' ') {
        e.preventDefault();
        open();
      }
    });
    ol.appendChild(li);
  });
  const done = app.images.filter((i) => i.state === 'done').length;
  $('images-summary').textContent = `${done} of ${app.images.length} done`;
}

function render() {
  if (app.index < 0) return;
  renderOverlay();
  renderDiagram();
  $('btn-save').disabled = placedCount() !== app.points.length;
  $('btn-undo').disabled = !app.undo.length;
  $('btn-redo').disabled = !app.redo.length;
  $('btn-delete').disabled = !app.points[app.current];
  $('btn-copy').disabled = app.index <= 0;
  $('btn-box').disabled = !app.template.mean_shape;
  $('btn-clear').disabled = !placedCount();
  $('btn-revert').disabled = !(app.hasSaved || app.edited);
  $('proposal').textContent = proposalText();
}

function status(text, isError = false) {
  const s = $('status');
  s.textContent = text;
  s.classList.toggle('error', isError);
}

// ---- start -------------------------------------------------------------------------------

function wire() {
  const stage = $('stage');
  stage.addEventListener('pointerdown', onPointerDown);
  stage.addEventListener('pointermove', onPointerMove);
  stage.addEventListener('pointerup', onPointerUp);
  stage.addEventListener('pointercancel', () => { app.gesture = null; });
  // Zoom by how far the wheel turned: browsers split one notch into several smooth events.
  stage.addEventListener('wheel', (e) => {
    e.preventDefault();
    const pixels = e.deltaY * (e.deltaMode === 1 ? 16 : e.deltaMode === 2 ? 400 : 1);
    zoomAt(Math.exp(-pixels * 0.0014), e.clientX, e.clientY);
  }, { passive: false });
  document.addEventListener('keydown', onKey);
  $('diagram').addEventListener('click', (e) => {
    if (e.target.dataset.point !== undefined) selectPoint(Number(e.target.dataset.point));
  });
  const on = (id, f) => $(id).addEventListener('click', () => Promise.resolve(f()).catch((e) => status(e.message, true)));
  on('btn-box', () => setBoxMode(!app.boxMode));
  on('btn-copy', copyPrevious);
  on('btn-undo', () => step(app.undo, app.redo));
  on('btn-redo', () => step(app.redo, app.undo));
  on('btn-delete', deleteCurrent);
  on('btn-zoom-in', () => zoomAt(1.25));
  on('btn-zoom-out', () => zoomAt(0.8));
  on('btn-zoom-fit', fitView);
  on('btn-save', save);
  on('btn-fit', fitNow);
  on('btn-clear', clearAll);
  on('btn-revert', revertToSaved);
  on('btn-group-smaller', () => scaleGroup(1 / 1.05));
  on('btn-group-larger', () => scaleGroup(1.05));
  on('btn-help', () => toggleHelp());
  on('btn-reload', reloadConflicted);
  window.addEventListener('resize', () => app.index >= 0 && fitView());
  window.addEventListener('beforeunload', (e) => {
    saveDraft();
    // The browser asks before closing a tab whose photo has changes not saved as .pts.
    if (app.edited || app.dirty) {
      e.preventDefault();
      e.returnValue = '';
    }
  });
}

async function start() {
  wire();
  app.template = await request('GET', '/api/template');
  $('template-name').textContent = `template ${app.template.name}: points 1-${app.template.points.length} ` +
    '(.pts order)' + (app.template.mean_shape ? `, start shape from the ${app.template.start_shape_source}` : '');
  await refreshModel();
  await loadImages();
}

// For tests and the console: a copy of the points and the current point.
window.annotateState = () => ({ name: app.images[app.index]?.name, points: clone(app.points), current: app.current,
  scale: app.view.s, proposal: app.proposal, edited: app.edited, serverDown: app.serverDown,
  pendingSave: app.pendingSave, conflict: app.conflict });

start().catch((e) => status(e.message, true));
