// gv web player: loads a .gv (file picker, drop, or ?src=URL), feeds it to the decoding worker as
// it arrives, keeps a bounded window of decoded frames and draws them with three.js.
// Query parameters (docs/web.md): src, lod (auto or 0..L), frame (start paused at that display
// index), test (no controls; for screenshots), md5 (report every frame's MD5), bench (time the
// decoder), fps (override the stream's rate).
import * as THREE from 'three';
import {OrbitControls} from 'three/addons/controls/OrbitControls.js';
import {makeScene, frameBox, applyView, borderSamples, positions, normals} from './scene.js';

const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);
if (params.has('test')) document.body.classList.add('test');

const kCacheBytes = 256 << 20;  // decoded frames held (docs/web.md: limits)
const kTypes = ['I', 'P', 'B'];

// What a test reads (tests/web/web_test.mjs): every frame as it arrived, the errors, and state.
const report = {frames: [], errors: [], sequences: [], ended: false, shown: -1, drawn: 0, fatal: null,
                firstFrameBytes: -1, loadedBytes: 0, totalBytes: -1, loaded: false, bench: null};
window.gvReport = report;

const view = makeScene($('view'));
const controls = new OrbitControls(view.camera, view.renderer.domElement);
let viewSet = false;
let dirty = true;  // something changed since the last draw (a frame, the camera, the window)
controls.addEventListener('change', () => { dirty = true; });
window.addEventListener('resize', () => { dirty = true; });

// The stream and the decoder's state.
let worker = null;
let epoch = 0;
let seq = null;         // the current sequence message
let wantLod = 'auto';   // the user's choice
let lod = 0;            // what the worker decodes now
let loaded = false;     // every byte has arrived
let ended = false;      // the worker reached the end at this epoch
let frames = new Map(); // display -> frame message, for the current epoch's level of detail
let cacheBytes = 0;
let outstanding = 0;    // credit given to the worker and not used yet
let epochFrom = 0;      // the display index the current epoch's decoding started at
let received = new Set(); // displays the current epoch delivered (held, or evicted since)
let count = 0;          // frames in the sequence, as far as known

// Playback.
let playing = !params.has('frame') && !params.has('md5');
let t = params.has('frame') ? Number(params.get('frame')) : 0;
let clock = 0;
let shownKey = '';
let md5 = null;
let mesh = null, meshM = 0, meshIndex = null, meshBorder = null;
const indices = new Map();  // grid side -> its triangles (§14), as the worker sent them
let renders = 0, renderT0 = performance.now(), renderFps = 0;
let decodeMs = 0, decodeN = 0;

function status(text) { $('load').textContent = text; }
function fail(text) {
  report.fatal = text;
  $('errors').textContent = text;
}

function credit() {
  if (!seq) return 8;
  const per = 6 * Math.pow(((seq.grid - 1) >> lod) + 1, 2);
  const room = Math.max(4, Math.floor(kCacheBytes / per)) - frames.size - outstanding;
  return Math.max(0, room);
}
function grant() {
  const n = credit();
  if (n > 0 && worker) {
    outstanding += n;
    worker.postMessage({type: 'credit', n});
  }
}

function coarse() { return seq ? seq.levels : 0; }
function lodFor(choice) {
  if (choice === 'auto') return loaded ? 0 : coarse();
  return Math.min(Number(choice), seq ? seq.levels : Number(choice));
}

// Restarts decoding at display index `d` and level of detail `l`; frames held stay until the
// new ones replace them (so the picture never goes blank).
function restart(d, l) {
  ++epoch;
  lod = l;
  ended = false;
  frames = new Map();
  cacheBytes = 0;
  outstanding = 8;
  epochFrom = d;  // until the worker says from which I-frame it restarted
  received = new Set();
  worker.postMessage({type: 'seek', epoch, lod: l, display: d, credit: 8});
}

function onFrame(f) {
  if (f.epoch !== epoch) return;
  --outstanding;
  decodeMs += f.ms;
  ++decodeN;
  if (md5) {
    report.frames.push({display: f.display, type: kTypes[f.ftype], lod, md5: md5(f.samples)});
  }
  if (report.firstFrameBytes < 0) report.firstFrameBytes = report.loadedBytes;
  received.add(f.display);
  count = Math.max(count, f.display + 1);
  frames.set(f.display, f);
  cacheBytes += f.samples.byteLength;
  // Frames behind the playhead go first, then the farthest ahead.
  while (frames.size > 4 && cacheBytes > kCacheBytes) {
    let worst = -1, worstD = -1;
    for (const d of frames.keys()) {
      const dist = d < t ? 1e9 + (t - d) : d - t;
      if (dist > worstD) { worstD = dist; worst = d; }
    }
    cacheBytes -= frames.get(worst).samples.byteLength;
    frames.delete(worst);
  }
  grant();
}

function onMessage(ev) {
  const msg = ev.data;
  switch (msg.type) {
    case 'ready':
      break;
    case 'sequence':
      seq = msg;
      report.sequences.push({grid: msg.grid, levels: msg.levels, lod: msg.lod, fps: msg.fps, frames: msg.frames});
      count = Math.max(count, msg.frames);
      fillLodMenu();
      // The level of detail the user asked for, now that the levels are known.
      if (msg.epoch === epoch && msg.lod !== lodFor(wantLod) && !md5) restart(Math.floor(t), lodFor(wantLod));
      break;
    case 'frame':
      onFrame(msg);
      break;
    case 'index':
      indices.set(msg.m, msg.index);
      break;
    case 'error':
      if (msg.epoch !== epoch) break;
      report.errors.push({offset: msg.offset, skipped: msg.skipped, text: msg.text});
      showErrors();
      break;
    case 'end':
      if (msg.epoch === epoch) {
        ended = true;
        report.ended = true;
        if (count === 0 && report.errors.length)
          fail(`${$('name').textContent}: no frame decoded; is it a gv stream? (byte ${report.errors[0].offset}: ${report.errors[0].text})`);
      }
      break;
    case 'need':
      break;
    case 'seeked':
      if (msg.epoch === epoch) epochFrom = Math.max(0, msg.from);
      break;
    case 'bench':
      report.bench = msg;
      status(`decoder: ${msg.fps.toFixed(1)} frames/s at lod ${msg.lod} (${msg.frames} frames in ${msg.ms.toFixed(0)} ms)`);
      break;
    case 'fatal':
      fail(msg.text);
      break;
  }
}

function showErrors() {
  const lines = [];
  const errs = report.errors;
  const first = Math.max(0, errs.length - 5);
  for (let k = first; k < errs.length; ++k) {
    const e = errs[k];
    lines.push(e.skipped ? `frame at byte ${e.offset} skipped until the next I-frame`
                         : `packet at byte ${e.offset}: ${e.text}; decoding resumes at the next I-frame`);
  }
  if (first > 0) lines.unshift(`${errs.length} errors; the last ${lines.length}:`);
  $('errors').textContent = lines.join('\n');
}

function fillLodMenu() {
  const sel = $('lod');
  if (sel.options.length === seq.levels + 2) return;
  sel.length = 1;
  for (let l = 0; l <= seq.levels; ++l) {
    const o = document.createElement('option');
    o.value = String(l);
    o.textContent = `${l} (${((seq.grid - 1) >> l) + 1}²)`;
    sel.appendChild(o);
  }
  sel.value = String(wantLod);
}

// Feeds the stream to the worker as it arrives (a ReadableStream of Uint8Array chunks).
async function feed(stream, total, name) {
  $('name').textContent = name;
  report.totalBytes = total;
  const reader = stream.getReader();
  for (;;) {
    const {done, value} = await reader.read();
    if (done) break;
    report.loadedBytes += value.byteLength;
    const copy = value.slice().buffer;
    worker.postMessage({type: 'bytes', data: copy}, [copy]);
    status(total > 0 ? `loading ${(100 * report.loadedBytes / total).toFixed(0)} %` : `loading ${report.loadedBytes} bytes`);
  }
  worker.postMessage({type: 'finish'});
  loaded = true;
  report.loaded = true;
  status(`${report.loadedBytes} bytes`);
  if (params.has('bench')) {
    worker.postMessage({type: 'bench', lod: lodFor(wantLod), repeat: Number(params.get('bench')) || 3});
  } else if (wantLod === 'auto' && lod !== 0 && !md5) {
    restart(Math.floor(t), 0);  // the whole file is here: the finest level from where it plays
  }
}

function open(stream, total, name) {
  if (worker) worker.terminate();
  worker = new Worker('worker.js');
  worker.onmessage = onMessage;
  worker.onerror = (e) => fail('the decoding worker failed: ' + e.message);
  Object.assign(report, {frames: [], errors: [], sequences: [], ended: false, loadedBytes: 0, firstFrameBytes: -1, loaded: false});
  ++epoch;
  seq = null;
  loaded = ended = false;
  frames = new Map();
  cacheBytes = 0;
  count = 0;
  epochFrom = 0;
  received = new Set();
  viewSet = false;
  // Before the header arrives the levels are unknown: level 0 until it is there, then the level
  // asked for (the sequence message restarts there). Recording MD5s decodes at the one asked for.
  lod = md5 && wantLod !== 'auto' ? Number(wantLod) : 0;
  worker.postMessage({type: 'open', lod, epoch});
  outstanding = md5 ? 1 << 30 : 8;
  worker.postMessage({type: 'credit', n: outstanding});
  $('errors').textContent = '';
  feed(stream, total, name).catch((e) => fail(`${name}: ${e.message}`));
}

async function openUrl(url) {
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${url}: HTTP ${res.status}`);
  const len = Number(res.headers.get('content-length') || -1);
  open(res.body, len, url.split('/').pop());
}

function frameAt(d) { return frames.get(d) || null; }

// Why frame d is not held: 'restart' (before where this epoch's decoding began, or evicted), 'absent'
// (the decoder went past it without producing it: a damaged stream), or 'wait' (not decoded yet).
function missing(d) {
  if (d < epochFrom || received.has(d)) return 'restart';
  return ended ? 'absent' : 'wait';
}

function draw(f) {
  const m = f.m;
  if (!mesh || meshM !== m) {
    if (mesh) { view.scene.remove(mesh); mesh.geometry.dispose(); }
    const g = new THREE.BufferGeometry();
    meshIndex = indices.get(m);
    meshBorder = borderSamples(m);
    g.setIndex(new THREE.BufferAttribute(meshIndex, 1));
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3 * m * m), 3));
    g.setAttribute('normal', new THREE.BufferAttribute(new Float32Array(3 * m * m), 3));
    mesh = new THREE.Mesh(g, view.material);
    view.scene.add(mesh);
    meshM = m;
  }
  const g = mesh.geometry;
  const pos = g.attributes.position.array;
  positions(f.samples, m, seq.origin, seq.step, pos);
  normals(pos, meshIndex, f.samples, m, meshBorder, g.attributes.normal.array);
  g.attributes.position.needsUpdate = true;
  g.attributes.normal.needsUpdate = true;
  g.computeBoundingSphere();
  dirty = true;
  if (!viewSet) {
    g.computeBoundingBox();
    const b = g.boundingBox;
    window.gvView = frameBox(b.min.toArray(), b.max.toArray());
    applyView(view.camera, window.gvView, controls);
    viewSet = true;
  }
  $('type').textContent = `${kTypes[f.ftype]}-frame`;
  $('bits').textContent = `${(f.bytes * 8 / 1000).toFixed(1)} kbit`;
  $('grid').textContent = `${m}² (lod ${Math.round(Math.log2((seq.grid - 1) / (m - 1)))})`;
}

// For the browser test: the seams of the frame drawn. Border vertices at one position (the cut's
// copies) must share their normal; returns how many such groups there are and the largest normal
// difference within one.
window.gvSeams = () => {
  const pos = mesh.geometry.attributes.position.array, nrm = mesh.geometry.attributes.normal.array;
  const groups = new Map();
  for (const i of meshBorder) {
    const key = `${pos[3 * i]},${pos[3 * i + 1]},${pos[3 * i + 2]}`;
    if (groups.has(key)) groups.get(key).push(i); else groups.set(key, [i]);
  }
  let shared = 0, worst = 0;
  for (const g of groups.values()) {
    if (g.length < 2) continue;
    ++shared;
    for (const i of g)
      for (let c = 0; c < 3; ++c) worst = Math.max(worst, Math.abs(nrm[3 * i + c] - nrm[3 * g[0] + c]));
  }
  return {border: meshBorder.length, groups: shared, worstNormalDifference: worst};
};
// For the browser test: draw from another camera view (frameBox's form).
window.gvSetView = (v) => {
  applyView(view.camera, v, controls);
  view.renderer.render(view.scene, view.camera);
};

function tick(now) {
  requestAnimationFrame(tick);
  const dt = Math.min(0.25, (now - clock) / 1000);
  clock = now;
  const fps = Number(params.get('fps')) || (seq && seq.fps) || 30;
  const d = Math.floor(t);
  const f = frameAt(d);
  if (playing && f) {
    t += dt * fps;
    if (count > 0 && t >= count) {
      if ($('loop').checked) {
        t = 0;
        if (missing(0) === 'restart') restart(0, lod);
      } else {
        t = count - 1;
        setPlaying(false);
      }
    }
  } else if (playing && !f && seq) {
    const want = missing(d);
    if (want === 'absent') t = Math.floor(t) + 1;  // lost to damage: play on past it
    else if (want === 'restart' && !md5) restart(d, lod);
  }
  const show = frameAt(Math.floor(t)) || f;
  if (show) {
    const key = `${epoch}:${show.display}`;
    if (key !== shownKey) {
      draw(show);
      shownKey = key;
      report.shown = show.display;
      report.shownLod = lod;
      report.shownGrid = show.m;
      ++report.drawn;
    }
  } else if (!playing && seq && missing(Math.floor(t)) === 'restart' && !md5) {
    restart(Math.floor(t), lod);
  }
  controls.update();
  if (dirty) {
    view.renderer.render(view.scene, view.camera);
    dirty = false;
    ++renders;
  }
  if (now - renderT0 > 1000) {
    renderFps = renders * 1000 / (now - renderT0);
    renders = 0;
    renderT0 = now;
    $('rfps').textContent = `draw ${renderFps.toFixed(0)} frames/s`;
    if (decodeN) $('dfps').textContent = `decode ${(decodeN * 1000 / decodeMs).toFixed(0)} frames/s`;
    $('buffer').textContent = `${frames.size} held`;
  }
  $('scrub').max = String(Math.max(0, count - 1));
  $('scrub').value = String(Math.floor(t));
  $('frame').textContent = `${Math.floor(t)} / ${count ? count - 1 : '–'}`;
}

function setPlaying(p) {
  playing = p;
  $('play').textContent = p ? 'Pause' : 'Play';
}
function stepBy(k) {
  setPlaying(false);
  t = Math.max(0, Math.min(Math.max(0, count - 1), Math.floor(t) + k));
  if (missing(t) === 'restart' && seq) restart(t, lod);
}

$('play').onclick = () => setPlaying(!playing);
$('step').onclick = () => stepBy(1);
$('back').onclick = () => stepBy(-1);
$('scrub').oninput = () => {
  t = Number($('scrub').value);
  if (missing(t) === 'restart' && seq) restart(t, lod);
};
$('lod').onchange = () => {
  wantLod = $('lod').value;
  const l = lodFor(wantLod);
  if (seq && l !== lod) restart(Math.floor(t), l);
};
$('file').onchange = () => {
  const file = $('file').files[0];
  if (file) open(file.stream(), file.size, file.name);
};
window.addEventListener('keydown', (e) => {
  if (e.key === ' ') { setPlaying(!playing); e.preventDefault(); }
  if (e.key === 'ArrowRight') stepBy(1);
  if (e.key === 'ArrowLeft') stepBy(-1);
});
window.addEventListener('dragover', (e) => { e.preventDefault(); $('drop').hidden = false; });
window.addEventListener('dragleave', () => { $('drop').hidden = true; });
window.addEventListener('drop', (e) => {
  e.preventDefault();
  $('drop').hidden = true;
  const file = e.dataTransfer.files[0];
  if (file) open(file.stream(), file.size, file.name);
});

async function start() {
  if (params.has('lod')) wantLod = params.get('lod');
  if (params.has('md5')) {
    await new Promise((resolve, reject) => {
      const s = document.createElement('script');
      s.src = 'vendor/spark-md5.min.js';
      s.onload = resolve;
      s.onerror = () => reject(new Error('vendor/spark-md5.min.js did not load'));
      document.head.appendChild(s);
    });
    md5 = (samples) => window.SparkMD5.ArrayBuffer.hash(samples.buffer.slice(samples.byteOffset, samples.byteOffset + samples.byteLength));
  }
  setPlaying(playing);
  requestAnimationFrame(tick);
  const src = params.get('src');
  if (src) await openUrl(src);
}
start().catch((e) => fail(e.message));
