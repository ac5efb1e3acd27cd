// The web player in a real browser (Debian's headless Chromium, driven by playwright-core from
// web/node_modules): every conformance vector at every level of detail through `gv view` and the
// page, whose MD5s must equal the native model's (`gv decode --md5`); a corrupt stream, which must
// show its error and resume at the next I-frame as the native decoder does; a throttled stream,
// which must start playing at a coarse level before the whole file has arrived; and a rendered
// frame against a reference rendering of gv decode's glTF.
//
//   node web_test.mjs --gv build/host/gv --web web --vectors tests/vectors --work DIR
//        [--only NAME] [--parts conformance,local,corrupt,streaming,rendering,cowheavy] [--data ../shared/data]
//   node web_test.mjs --gv ... --web web --bench FILE.gv... [--repeat N]   (frames/s, docs/web.md)
//   node web_test.mjs --gv ... --web web --screenshot FILE.gv --frame K --out PNG
import {spawn, execFileSync} from 'node:child_process';
import {createRequire} from 'node:module';
import fs from 'node:fs';
import path from 'node:path';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : dflt;
};
const GV = opt('--gv');
const WEB = opt('--web');
const WORK = opt('--work', '/tmp/gv-web-test');
const CHROMIUM = opt('--chromium', '/usr/bin/chromium');
const {chromium} = createRequire(path.join(path.resolve(WEB), 'package.json'))('playwright-core');

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) ++failures;
}

// `gv view FILE` on a free port: resolves to {url, stop}.
function serve(file, extra = []) {
  return new Promise((resolve, reject) => {
    const p = spawn(GV, ['view', file, '--port', '0', '--seconds', '600', ...extra], {stdio: ['ignore', 'pipe', 'pipe']});
    let out = '', err = '';
    p.stdout.on('data', (d) => {
      out += d;
      const nl = out.indexOf('\n');
      if (nl >= 0) resolve({url: out.slice(0, nl), stop: () => p.kill('SIGTERM')});
    });
    p.stderr.on('data', (d) => { err += d; });
    p.on('exit', (code) => reject(new Error(`gv view ${file} exited with ${code}: ${err}`)));
  });
}

// The native model's MD5s: "display md5" lines in decode order, as the vectors' .md5 files.
function nativeMd5(file, lod) {
  let out;
  try {
    out = execFileSync(GV, ['decode', file, '--md5', '--lod', String(lod), '-q'], {encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe']});
  } catch (e) {
    out = e.stdout;  // a damaged stream exits 1 and still lists the frames it decoded
  }
  return out.split('\n').filter((l) => /^\d+ [0-9a-f]{32}$/.test(l));
}

function levelsOf(file) {
  const info = JSON.parse(execFileSync(GV, ['info', file, '--json'], {encoding: 'utf8'}));
  return info.sequences[0].levels;
}

async function waitFor(page, fn, what, ms = 60000, arg = null) {
  try {
    await page.waitForFunction(fn, arg, {timeout: ms, polling: 50});
  } catch (e) {
    const r = await page.evaluate(() => JSON.stringify({...window.gvReport, frames: window.gvReport.frames.length}));
    throw new Error(`${what}: not within ${ms} ms (page state ${r})`);
  }
}

async function pageMd5(browser, url) {
  const page = await browser.newPage();
  const logs = [];
  page.on('console', (m) => logs.push(m.text()));
  page.on('pageerror', (e) => logs.push('page error: ' + e.message));
  await page.goto(url);
  await waitFor(page, () => window.gvReport.ended || window.gvReport.fatal, url);
  const r = await page.evaluate(() => window.gvReport);
  const shownErrors = await page.evaluate(() => document.getElementById('errors').textContent);
  await page.close();
  if (r.fatal) throw new Error(`${url}: ${r.fatal}\n${logs.join('\n')}`);
  return {lines: r.frames.map((f) => `${f.display} ${f.md5}`), errors: r.errors, shownErrors, report: r};
}

const launch = () => chromium.launch({executablePath: CHROMIUM, headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist']});

// The canvas as RGBA bytes (the WebGL canvas keeps its drawing buffer).
async function pixels(page) {
  return page.evaluate(() => {
    const src = document.querySelector('canvas');
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    return {w: c.width, h: c.height, data: Array.from(g.getImageData(0, 0, c.width, c.height).data)};
  });
}

async function conformance(browser) {
  const dir = opt('--vectors');
  const only = opt('--only', '');
  for (const f of fs.readdirSync(dir).filter((f) => f.endsWith('.gv') && f.includes(only)).sort()) {
    const file = path.join(dir, f);
    const {url, stop} = await serve(file);
    try {
      for (let lod = 0; lod <= levelsOf(file); ++lod) {
        const want = nativeMd5(file, lod);
        const got = await pageMd5(browser, `${url}&md5=1&test=1&lod=${lod}`);
        const same = want.length > 0 && got.lines.join('\n') === want.join('\n') && got.errors.length === 0;
        check(same, `${f} lod ${lod}: ${got.lines.length} frames, the browser's MD5s ${same ? 'equal' : 'differ from'} the native model's (${want.length})`);
        if (!same) console.log(`  native:  ${want.join(' | ')}\n  browser: ${got.lines.join(' | ')}`);
      }
    } finally {
      stop();
    }
  }
}

// A file opened from the page's picker and one dropped on it (no src): the native MD5s.
async function local(browser) {
  const file = path.join(opt('--vectors'), 'b_tube33_localblend_dd97.gv');
  const want = nativeMd5(file, 0);
  const {url, stop} = await serve(file);
  const base = url.slice(0, url.indexOf('/?'));
  try {
    const page = await browser.newPage();
    await page.goto(`${base}/?md5=1&lod=0`);
    await page.setInputFiles('#file', file);
    await waitFor(page, () => window.gvReport.ended || window.gvReport.fatal, 'picked file');
    let lines = await page.evaluate(() => window.gvReport.frames.map((f) => `${f.display} ${f.md5}`));
    check(lines.join('\n') === want.join('\n'), `a file from the picker: ${lines.length} frames with the native MD5s (${want.length})`);
    const bytes = Array.from(fs.readFileSync(file));
    await page.evaluate((b) => {
      const dt = new DataTransfer();
      dt.items.add(new File([new Uint8Array(b)], 'dropped.gv'));
      window.dispatchEvent(new DragEvent('drop', {dataTransfer: dt, cancelable: true}));
    }, bytes);
    await waitFor(page, () => document.getElementById('name').textContent === 'dropped.gv' && (window.gvReport.ended || window.gvReport.fatal), 'dropped file');
    lines = await page.evaluate(() => window.gvReport.frames.map((f) => `${f.display} ${f.md5}`));
    check(lines.join('\n') === want.join('\n'), `a file dropped on the page: ${lines.length} frames with the native MD5s (${want.length})`);
    await page.close();
  } finally {
    stop();
  }
}

// One byte of a frame packet's payload flipped: the CRC fails, the page says so and resumes at the
// next I-frame, with the native decoder's frames.
async function corrupt(browser) {
  const src = path.join(opt('--vectors'), 'gop_ball65_global_dd137.gv');
  const bytes = fs.readFileSync(src);
  const out = path.join(WORK, 'corrupt.gv');
  // The fourth packet (after the header and frames 0 and 2: the B-frame of display 1), its middle
  // byte: the native decoder loses it and the three frames before the I-frame of display 6.
  let at = 0;
  const packets = [];
  for (let k = 0; k < bytes.length - 4; ++k)
    if (bytes.toString('latin1', k, k + 4) === 'GVPK') packets.push(k);
  at = Math.floor((packets[3] + packets[4]) / 2);
  bytes[at] ^= 0x5a;
  fs.writeFileSync(out, bytes);
  const want = nativeMd5(out, 0);
  const {url, stop} = await serve(out);
  try {
    const got = await pageMd5(browser, `${url}&md5=1&lod=0`);
    check(got.lines.join('\n') === want.join('\n') && want.length > 0 && want.length < 12,
          `corrupt stream (byte ${at} flipped): the browser decodes the native model's ${want.length} frames of 12`);
    check(got.errors.length >= 1 && /crc/i.test(got.errors[0].text),
          `corrupt stream: the page reports "${got.errors.length ? got.errors[0].text : 'nothing'}"`);
    check(/resumes at the next I-frame/.test(got.shownErrors), `corrupt stream: the page shows "${got.shownErrors.split('\n')[0]}"`);
    const after = got.report.frames.filter((fr) => fr.display >= 6);
    check(after.length === 6 && after[0].type === 'I', `corrupt stream: decoding resumed at the I-frame of display 6 (${after.length} frames from there)`);
  } finally {
    stop();
  }
}

// At 1500 bytes/s the 6.6 KB stream takes about 4 s: the first frame must be drawn before the last
// byte arrives, at the coarsest level, and the page must move to level 0 once the file is there.
async function streaming(browser) {
  const file = path.join(opt('--vectors'), 'gop_ball65_global_dd137.gv');
  const levels = levelsOf(file);
  const {url, stop} = await serve(file, ['--throttle', '1500']);
  try {
    const page = await browser.newPage();
    await page.goto(url + '&test=1');
    await waitFor(page, () => window.gvReport.shown >= 0, 'first frame', 30000);
    const early = await page.evaluate(() => ({...window.gvReport, frames: null}));
    check(!early.loaded && early.firstFrameBytes > 0 && early.firstFrameBytes < early.totalBytes && early.shownLod === levels,
          `throttled stream: the first frame was drawn after ${early.firstFrameBytes} of ${early.totalBytes} bytes, at level ${early.shownLod} (coarsest ${levels})`);
    await waitFor(page, () => window.gvReport.loaded && window.gvReport.shownLod === 0, 'level 0 after loading', 30000);
    check(true, 'throttled stream: level 0 once the whole file arrived');
    // The level of detail changed while playing, as the menu does.
    await page.evaluate(() => {
      const sel = document.getElementById('lod');
      sel.value = '2';
      sel.dispatchEvent(new Event('change'));
    });
    await waitFor(page, () => window.gvReport.shownLod === 2 && window.gvReport.shownGrid === 17, 'level 2 after the switch', 30000);
    const d0 = await page.evaluate(() => window.gvReport.drawn);
    await waitFor(page, (d) => window.gvReport.drawn >= d + 5, 'playing on at level 2', 30000, d0);
    check(true, 'level of detail switched to 2 while playing: 17² frames drawn, playback goes on');
    await page.close();
  } finally {
    stop();
  }
}

// Frame 5 of the 65² vector drawn by the player, against gv decode's glTF of the same stream
// (--normals --weld) drawn by reference.html with the same camera: the pixel difference must stay
// within the tolerance, and a screenshot of the player goes to WORK.
async function rendering(browser) {
  const file = path.join(opt('--vectors'), 'gop_ball65_global_dd137.gv');
  const gltf = path.join(WORK, 'reference.gltf');
  execFileSync(GV, ['decode', file, '-o', gltf, '--normals', '--weld', '-q', '--overwrite']);
  const frame = 5;
  const {url, stop} = await serve(file);
  try {
    const page = await browser.newPage({viewport: {width: 640, height: 480}});
    await page.goto(`${url}&test=1&lod=0&frame=${frame}`);
    await waitFor(page, (k) => window.gvReport.shown === 5 && window.gvReport.shownLod === 0, 'frame shown');
    await page.waitForTimeout(200);
    const front = await page.evaluate(() => window.gvView);
    const seams = await page.evaluate(() => window.gvSeams());
    check(seams.groups > 0 && seams.worstNormalDifference < 1e-6,
          `rendering: the ${seams.groups} groups of border vertices at one position (the cut's copies) share one normal (largest difference ${seams.worstNormalDifference})`);
    // The front view and the view from the opposite side, so the whole surface is compared.
    const back = {...front, position: front.position.map((p, i) => 2 * front.target[i] - p)};
    const base = url.slice(0, url.indexOf('/?'));
    const ref = await browser.newPage({viewport: {width: 640, height: 480}});
    await ref.route('**/ref/**', (r) => r.fulfill({path: path.join(WORK, r.request().url().split('/ref/')[1])}));
    for (const [side, view] of [['front', front], ['back', back]]) {
      await page.evaluate((v) => window.gvSetView(v), view);
      const a = await pixels(page);
      await page.screenshot({path: path.join(WORK, `player-${side}.png`)});
      await ref.goto(`${base}/reference.html?gltf=ref/reference.gltf&frame=${frame}&view=${encodeURIComponent(JSON.stringify(view))}`);
      await waitFor(ref, () => window.gvReady || window.gvError, 'reference drawn');
      const err = await ref.evaluate(() => window.gvError);
      if (err) throw new Error('reference.html: ' + err);
      const b = await pixels(ref);
      await ref.screenshot({path: path.join(WORK, `reference-${side}.png`)});
      let differ = 0, covered = 0, maxd = 0, some = 0;
      const bg = [b.data[0], b.data[1], b.data[2]];
      for (let i = 0; i < a.data.length; i += 4) {
        const d = Math.max(Math.abs(a.data[i] - b.data[i]), Math.abs(a.data[i + 1] - b.data[i + 1]), Math.abs(a.data[i + 2] - b.data[i + 2]));
        if (d > 16) ++differ;
        if (d > 2) ++some;
        maxd = Math.max(maxd, d);
        if (Math.abs(b.data[i] - bg[0]) + Math.abs(b.data[i + 1] - bg[1]) + Math.abs(b.data[i + 2] - bg[2]) > 8) ++covered;
      }
      const px = a.data.length / 4;
      check(covered > 0.05 * px, `rendering (${side}): the reference covers ${(100 * covered / px).toFixed(1)} % of the view`);
      check(differ / px <= 0.005, `rendering (${side}): ${(100 * differ / px).toFixed(3)} % of pixels differ by more than 16 levels ` +
            `from the reference (tolerance 0.5 %; ${some} by more than 2, at most ${maxd})`);
    }
    await page.close();
    await ref.close();
  } finally {
    stop();
  }
}

// The first 40 frames of cowheavy (../shared/data) encoded at 257² with B-frames: the page's MD5s
// equal the native model's, and the page plays it: at least 30 different frames drawn in turn.
async function cowheavy(browser) {
  const data = opt('--data', '');
  const dir = path.join(data, 'cowheavy');
  if (!data || !fs.existsSync(dir)) {
    console.log(`skip cowheavy: ${dir} not found (the shared sequences are beside the checkout in CI)`);
    return;
  }
  const list = Array.from({length: 40}, (_, k) => path.join(dir, `${k + 1}.obj`)).join(',');
  const file = path.join(WORK, 'cowheavy_257.gv');
  execFileSync(GV, ['encode', list, '-o', file, '--size', '257', '--bpv', '4', '--bframes', '1', '-q', '--overwrite'],
               {stdio: ['ignore', 'pipe', 'pipe']});
  const want = nativeMd5(file, 0);
  const {url, stop} = await serve(file);
  try {
    const got = await pageMd5(browser, `${url}&md5=1&test=1&lod=0`);
    check(got.lines.join('\n') === want.join('\n') && want.length === 40,
          `cowheavy 257²: the browser's MD5s of ${got.lines.length} frames equal the native model's (${want.length})`);
    const page = await browser.newPage();
    await page.goto(`${url}&test=1`);
    await waitFor(page, () => window.gvReport.drawn >= 30, 'cowheavy playing', 120000);
    const r = await page.evaluate(() => ({drawn: window.gvReport.drawn, lod: window.gvReport.shownLod, errors: window.gvReport.errors.length}));
    check(r.errors === 0 && r.lod === 0, `cowheavy 257²: the page plays it (${r.drawn} frames drawn at level ${r.lod}, no errors)`);
    await page.close();
  } finally {
    stop();
  }
}

// frames/s of the WebAssembly decoder (decoding only, in the worker) per file and level 0.
async function bench(browser, files) {
  const repeat = Number(opt('--repeat', '3'));
  for (const file of files) {
    const {url, stop} = await serve(file);
    try {
      const page = await browser.newPage();
      await page.goto(`${url}&test=1&lod=0&bench=${repeat}`);
      await waitFor(page, () => window.gvReport.bench, 'bench', 600000);
      const b = await page.evaluate(() => window.gvReport.bench);
      console.log(`${path.basename(file)}: WebAssembly in Chromium ${b.fps.toFixed(1)} frames/s (${b.frames} frames in ${b.ms.toFixed(0)} ms)`);
      await page.close();
    } finally {
      stop();
    }
  }
}

// The player with its controls, paused at --frame of FILE, to --out PNG (docs/web-player.png).
async function screenshot(browser, file) {
  const frame = Number(opt('--frame', '0'));
  const {url, stop} = await serve(file);
  try {
    const page = await browser.newPage({viewport: {width: 1280, height: 720}});
    await page.goto(`${url}&lod=0&frame=${frame}`);
    await waitFor(page, (k) => window.gvReport.shown === k && window.gvReport.shownLod === 0, 'frame shown', 120000, frame);
    await page.waitForTimeout(1500);  // the frames/s readouts fill in once a second
    await page.screenshot({path: opt('--out')});
    console.log(`${opt('--out')}: frame ${frame} of ${path.basename(file)}`);
    await page.close();
  } finally {
    stop();
  }
}

fs.mkdirSync(WORK, {recursive: true});
const browser = await launch();
try {
  const benchAt = args.indexOf('--bench');
  if (opt('--screenshot')) {
    await screenshot(browser, opt('--screenshot'));
  } else if (benchAt >= 0) {
    await bench(browser, args.slice(benchAt + 1).filter((a) => a.endsWith('.gv')));
  } else {
    const parts = opt('--parts', 'conformance,local,corrupt,streaming,rendering,cowheavy').split(',');
    if (parts.includes('conformance')) await conformance(browser);
    if (parts.includes('local')) await local(browser);
    if (parts.includes('corrupt')) await corrupt(browser);
    if (parts.includes('streaming')) await streaming(browser);
    if (parts.includes('rendering')) await rendering(browser);
    if (parts.includes('cowheavy')) await cowheavy(browser);
  }
} catch (e) {
  console.log('FAIL ' + e.message);
  ++failures;
} finally {
  await browser.close();
}
console.log(failures ? `${failures} check(s) failed` : 'every check passed');
process.exit(failures ? 1 : 0);
