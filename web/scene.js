// gv web player: the scene both pages draw in (the player, and reference.html which draws gv
// decode's glTF for the browser test), and a frame's positions (§4.3) and normals. The grid's
// triangles (§14) come from the model, through the worker.
import * as THREE from 'three';

// Renderer, camera, lights and the one material, in `container`. preserveDrawingBuffer lets the
// test read the canvas back.
export function makeScene(container) {
  const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(1);
  renderer.setSize(container.clientWidth, container.clientHeight);
  container.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x2a2d31);
  const camera = new THREE.PerspectiveCamera(35, container.clientWidth / container.clientHeight, 0.01, 100);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404850, 0.8));
  const key = new THREE.DirectionalLight(0xffffff, 2.4);
  key.position.set(1, 2, 3);
  key.target.position.set(0, 0, -1);
  camera.add(key, key.target);  // the key light follows the camera, so the side in view is lit
  scene.add(camera);
  const material = new THREE.MeshStandardMaterial({color: 0xc8b89a, roughness: 0.65, metalness: 0.0,
                                                   side: THREE.DoubleSide});
  window.addEventListener('resize', () => {
    renderer.setSize(container.clientWidth, container.clientHeight);
    camera.aspect = container.clientWidth / container.clientHeight;
    camera.updateProjectionMatrix();
  });
  return {renderer, scene, camera, material};
}

// A camera view that frames the box [min, max]: {position, target, near, far}.
export function frameBox(min, max) {
  const c = min.map((v, i) => (v + max[i]) / 2);
  const r = Math.max(1e-6, Math.hypot(max[0] - min[0], max[1] - min[1], max[2] - min[2]) / 2);
  const d = r / Math.sin((35 / 2) * Math.PI / 180) * 1.05;
  const dir = [0.45, 0.35, 0.82];
  const len = Math.hypot(...dir);
  return {position: dir.map((v, i) => c[i] + v / len * d), target: c, near: d / 100, far: d * 4};
}

export function applyView(camera, view, controls) {
  camera.position.set(...view.position);
  camera.near = view.near;
  camera.far = view.far;
  camera.updateProjectionMatrix();
  if (controls) {
    controls.target.set(...view.target);
    controls.update();
  } else {
    camera.lookAt(...view.target);
  }
}

// The border samples of an m x m grid, clockwise from (0, 0) (§4.6's perimeter order).
export function borderSamples(m) {
  const out = [];
  for (let c = 0; c < m - 1; ++c) out.push(c);
  for (let r = 0; r < m - 1; ++r) out.push(r * m + m - 1);
  for (let c = m - 1; c > 0; --c) out.push((m - 1) * m + c);
  for (let r = m - 1; r > 0; --r) out.push(r * m);
  return out;
}

// Positions (§4.3: origin + sample * step, per channel) of a frame's int16 planes.
export function positions(samples, m, origin, step, out) {
  const area = m * m;
  for (let i = 0; i < area; ++i) {
    out[3 * i] = origin[0] + samples[i] * step[0];
    out[3 * i + 1] = origin[1] + samples[area + i] * step[1];
    out[3 * i + 2] = origin[2] + samples[2 * area + i] * step[2];
  }
}

// Area-weighted unit vertex normals. Border samples with equal samples (the cut's copies, made
// equal by stitch) share one normal, so that shading does not show the seam.
export function normals(pos, index, samples, m, border, out) {
  out.fill(0);
  for (let k = 0; k < index.length; k += 3) {
    const a = 3 * index[k], b = 3 * index[k + 1], c = 3 * index[k + 2];
    const e1x = pos[b] - pos[a], e1y = pos[b + 1] - pos[a + 1], e1z = pos[b + 2] - pos[a + 2];
    const e2x = pos[c] - pos[a], e2y = pos[c + 1] - pos[a + 1], e2z = pos[c + 2] - pos[a + 2];
    const nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
    out[a] += nx; out[a + 1] += ny; out[a + 2] += nz;
    out[b] += nx; out[b + 1] += ny; out[b + 2] += nz;
    out[c] += nx; out[c + 1] += ny; out[c + 2] += nz;
  }
  const area = m * m;
  const groups = new Map();
  for (const i of border) {
    const key = samples[i] + ',' + samples[area + i] + ',' + samples[2 * area + i];
    const g = groups.get(key);
    if (g) g.push(i); else groups.set(key, [i]);
  }
  for (const g of groups.values()) {
    if (g.length < 2) continue;
    let x = 0, y = 0, z = 0;
    for (const i of g) { x += out[3 * i]; y += out[3 * i + 1]; z += out[3 * i + 2]; }
    for (const i of g) { out[3 * i] = x; out[3 * i + 1] = y; out[3 * i + 2] = z; }
  }
  for (let i = 0; i < out.length; i += 3) {
    const len = Math.hypot(out[i], out[i + 1], out[i + 2]);
    if (len > 0) { out[i] /= len; out[i + 1] /= len; out[i + 2] /= len; } else { out[i + 2] = 1; }
  }
}
