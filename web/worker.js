// gv web player: the decoding worker. It runs the model compiled to WebAssembly (gv_web.js,
// web/decoder.hpp's C interface) so that decoding never stalls rendering. The page's messages
// and this worker's replies are listed in docs/web.md ("Worker protocol").
'use strict';
importScripts('gv_web.js');

const kMaxBytes = 1 << 30;  // the stream the worker keeps (docs/web.md: limits)
const kMaxGrid = 1025;      // the grid side it accepts, as gv decode's default --max-grid
const kSlice = 8;           // events per turn, so that messages from the page get through

let M = null;        // the WebAssembly module
let dec = 0;         // its GvwDecoder*
let credit = 0;      // frames the page will take before it asks for more
let epoch = 0;       // bumped by every seek: frames of an earlier epoch are stale
let ended = false, waiting = false, scheduled = false;
let indexM = 0;      // the grid whose triangles the page has
const early = [];    // messages that arrived before the module was ready

function append(buf) {
  const bytes = new Uint8Array(buf);
  const p = M._gvw_reserve(dec, bytes.length);
  if (!p) {
    postMessage({type: 'fatal', text: M.UTF8ToString(M._gvw_last_error(dec))});
    return;
  }
  M.HEAPU8.set(bytes, p);  // HEAPU8 after reserve: the memory may have grown
  M._gvw_commit(dec, bytes.length);
  waiting = false;
}

function sequenceInfo() {
  const origin = [], step = [];
  for (let c = 0; c < 3; ++c) {
    origin.push(M._gvw_seq_origin(dec, c));
    step.push(M._gvw_seq_step(dec, c));
  }
  return {type: 'sequence', epoch, grid: M._gvw_seq_grid(dec), levels: M._gvw_seq_levels(dec),
          lod: M._gvw_seq_lod(dec), fps: M._gvw_seq_fps(dec), frames: M._gvw_seq_frames(dec), origin, step};
}

function frameInfo(ms) {
  const m = M._gvw_frame_size(dec);
  const p = M._gvw_frame_samples(dec) >> 1;
  const samples = M.HEAP16.slice(p, p + 3 * m * m);
  return {type: 'frame', epoch, display: M._gvw_frame_display(dec), ftype: M._gvw_frame_type(dec), m,
          offset: M._gvw_frame_offset(dec), bytes: M._gvw_frame_bytes(dec),
          sequence: M._gvw_frame_sequence(dec), ms, samples};
}

// Decodes while the page has credit, a few events per turn.
function pump() {
  scheduled = false;
  if (!dec) return;
  for (let k = 0; k < kSlice && credit > 0 && !ended && !waiting; ++k) {
    const t0 = performance.now();
    const e = M._gvw_next(dec);
    const ms = performance.now() - t0;
    if (e === 0) {  // need more bytes
      waiting = true;
      postMessage({type: 'need', epoch, bytes: M._gvw_bytes(dec)});
    } else if (e === 1) {
      const f = frameInfo(ms);
      if (f.m !== indexM) {  // the grid's triangles (§14), from the model, once per grid side
        const p = M._gvw_grid_index(dec, f.m) >> 2;
        const index = M.HEAPU32.slice(p, p + 6 * (f.m - 1) * (f.m - 1));
        postMessage({type: 'index', m: f.m, index}, [index.buffer]);
        indexM = f.m;
      }
      --credit;
      postMessage(f, [f.samples.buffer]);
    } else if (e === 2) {
      postMessage({type: 'error', epoch, offset: M._gvw_error_offset(dec), skipped: !!M._gvw_error_skipped(dec),
                   text: M.UTF8ToString(M._gvw_error_text(dec))});
    } else if (e === 3) {
      postMessage(sequenceInfo());
    } else {
      ended = true;
      postMessage({type: 'end', epoch});
    }
  }
  schedule();
}

function schedule() {
  if (!scheduled && credit > 0 && !ended && !waiting) {
    scheduled = true;
    setTimeout(pump, 0);
  }
}

// Decodes the whole stream kept so far `repeat` times at level of detail `lod`, posting
// nothing per frame: the decoder's own frames/s (docs/web.md, "Measuring").
function bench(lod, repeat) {
  let frames = 0;
  const t0 = performance.now();
  for (let r = 0; r < repeat; ++r) {
    M._gvw_seek(dec, lod, 0);
    for (;;) {
      const e = M._gvw_next(dec);
      if (e === 1) ++frames;
      else if (e === 0 || e === 4) break;
    }
  }
  const ms = performance.now() - t0;
  ended = false;
  waiting = false;
  ++epoch;
  M._gvw_seek(dec, lod, 0);
  postMessage({type: 'bench', lod, repeat, frames, ms, fps: frames / (ms / 1000)});
}

function handle(msg) {
  switch (msg.type) {
    case 'open':
      if (dec) M._gvw_destroy(dec);
      dec = M._gvw_create(msg.lod, kMaxBytes, kMaxGrid);
      indexM = 0;
      epoch = msg.epoch;
      credit = 0;
      ended = waiting = false;
      break;
    case 'bytes':
      append(msg.data);
      break;
    case 'finish':
      M._gvw_finish(dec);
      waiting = false;
      break;
    case 'credit':
      credit += msg.n;
      break;
    case 'seek': {
      epoch = msg.epoch;
      const from = M._gvw_seek(dec, msg.lod, msg.display);
      credit = msg.credit;
      ended = waiting = false;
      postMessage({type: 'seeked', epoch, from, lod: msg.lod, display: msg.display});
      break;
    }
    case 'bench':
      bench(msg.lod, msg.repeat);
      break;
  }
  schedule();
}

onmessage = (ev) => {
  if (!M) early.push(ev.data);
  else handle(ev.data);
};

createGvDecoder().then((module) => {
  M = module;
  postMessage({type: 'ready'});
  while (early.length) handle(early.shift());
}).catch((err) => postMessage({type: 'fatal', text: 'the WebAssembly decoder did not load: ' + err}));
