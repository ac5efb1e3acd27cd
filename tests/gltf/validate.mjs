// Validates glTF 2.0 files with the Khronos glTF validator and prints, per file, the counts of
// errors, warnings, infos and hints, every error and warning, and how long each animation lasts
// (the largest time of its samplers' inputs, from the accessors' max). Exit status 1 if any file
// has an error or a warning, 2 if one cannot be read.
//   node validate.mjs FILE.gltf|FILE.glb ...
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

function gltfJson(bytes, file) {
  if (file.endsWith('.glb')) {
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    const length = view.getUint32(12, true);  // the first chunk is the JSON
    return JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length)));
  }
  return JSON.parse(new TextDecoder().decode(bytes));
}

let failed = false;
for (const file of process.argv.slice(2)) {
  let bytes;
  try {
    bytes = new Uint8Array(fs.readFileSync(file));
  } catch (e) {
    console.error(`${file}: cannot read: ${e.message}`);
    process.exit(2);
  }
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
  const i = report.issues;
  const doc = gltfJson(bytes, file);
  const clips = (doc.animations || []).map((a, k) => {
    let end = 0;
    for (const s of a.samplers) end = Math.max(end, doc.accessors[s.input].max[0]);
    return `animation ${k} lasts ${end.toFixed(6)} s`;
  });
  console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints` +
              (clips.length ? `; ${clips.join(', ')}` : ''));
  for (const m of i.messages) {
    const level = ['error', 'warning', 'info', 'hint'][m.severity];
    if (m.severity <= 2) console.log(`  ${level} ${m.code} at ${m.pointer || '-'}: ${m.message}`);
  }
  if (i.numErrors > 0 || i.numWarnings > 0) failed = true;
}
process.exit(failed ? 1 : 0);
