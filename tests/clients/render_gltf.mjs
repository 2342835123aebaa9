// Renders a glTF model with three.js (GLTFLoader) in headless Chromium (Debian's, driven by
// puppeteer-core), through one of the booth's calibrated cameras: the model placed in the
// booth's world by its scene's extras.world_from_humanoid, the camera's projection made from
// its K, R and centre. Writes one PNG per time and prints one JSON line per render:
//   {"time": t, "pixels": n, "changed": fraction of the first render's pixels that differ}
//
// node render_gltf.mjs --glb FILE --cameras cameras.json --camera front --out PREFIX
//                      [--time T]... [--silhouette] [--scale S] [--crop X,Y,W,H]
// --silhouette renders the body flat white on black (for IoU checks); otherwise textured
// and lit, for pictures (--crop keeps that rectangle of the rendered image). PREFIX_<i>.png is
// written for the i-th time (0 when none is given).
import { readFile, writeFile } from 'node:fs/promises';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch, serve } from './browser.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const args = { time: [], silhouette: false, scale: 1 };
for (let i = 2; i < process.argv.length; ++i) {
  const a = process.argv[i];
  if (a === '--silhouette') args.silhouette = true;
  else if (a === '--time') args.time.push(Number(process.argv[++i]));
  else if (a.startsWith('--')) args[a.slice(2)] = process.argv[++i];
  else throw new Error(`unexpected argument ${a}`);
}
for (const need of ['glb', 'cameras', 'camera', 'out']) {
  if (!args[need]) throw new Error(`--${need} is required`);
}
if (args.time.length === 0) args.time.push(0);
const scale = Number(args.scale);

const cam = JSON.parse(await readFile(args.cameras, 'utf8')).cameras[args.camera];
if (!cam) throw new Error(`${args.cameras} has no camera "${args.camera}"`);
const [width, height] = cam.image_size.map((v) => Math.round(v * scale));
const K = cam.K, R = cam.R, C = cam.centre_world;
const fx = K[0][0] * scale, fy = K[1][1] * scale;
const cx = (K[0][2] + 0.5) * scale, cy = (K[1][2] + 0.5) * scale;  // pixel edges
const near = 0.1, far = 20;
// OpenGL's clip space from the pinhole: eye = (x, -y, -z) of the camera's frame.
const projection = [
  2 * fx / width, 0, 1 - 2 * cx / width, 0,
  0, 2 * fy / height, 2 * cy / height - 1, 0,
  0, 0, -(far + near) / (far - near), -2 * far * near / (far - near),
  0, 0, -1, 0,
];
// Camera → world: the columns of Rᵀ with y and z flipped, then the centre.
const cameraWorld = [
  R[0][0], -R[1][0], -R[2][0], C[0],
  R[0][1], -R[1][1], -R[2][1], C[1],
  R[0][2], -R[1][2], -R[2][2], C[2],
  0, 0, 0, 1,
];

const page_html = `<!doctype html><html><body style="margin:0;background:#000">
<script type="importmap">{"imports": {"three": "/three/build/three.module.js",
                                      "three/addons/": "/three/examples/jsm/"}}</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
window.render = async (setup) => {
  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(setup.width, setup.height);
  document.body.appendChild(renderer.domElement);
  const gltf = await new GLTFLoader().loadAsync('/model.glb');
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(setup.silhouette ? 0x000000 : 0x404040);
  const root = gltf.scene;
  const placement = gltf.scene.userData.world_from_humanoid;
  if (!placement) throw new Error('the model has no extras.world_from_humanoid');
  root.matrixAutoUpdate = false;
  root.matrix.fromArray(placement);
  scene.add(root);
  root.traverse((o) => {
    if (!o.isMesh) return;
    o.frustumCulled = false;
    if (setup.silhouette) o.material = new THREE.MeshBasicMaterial({ color: 0xffffff });
  });
  // Sky and ground light, and a lamp beside the camera: the photographs carry the booth's
  // light already, so the model is lit evenly.
  scene.add(new THREE.HemisphereLight(0xffffff, 0xa0a0a0, 2.5));
  const lamp = new THREE.DirectionalLight(0xffffff, 1.5);
  lamp.position.set(...setup.cameraWorld.filter((_, i) => i % 4 === 3).slice(0, 3));
  scene.add(lamp);
  const camera = new THREE.PerspectiveCamera();
  camera.matrixAutoUpdate = false;
  camera.matrixWorld.set(...setup.cameraWorld);
  camera.matrixWorldInverse.copy(camera.matrixWorld).invert();
  camera.projectionMatrix.set(...setup.projection);
  camera.projectionMatrixInverse.copy(camera.projectionMatrix).invert();
  const mixer = gltf.animations.length ? new THREE.AnimationMixer(root) : null;
  if (mixer) {
    // Once, held at its end: a time at the clip's end shows its last key, not its first.
    const action = mixer.clipAction(gltf.animations[0]);
    action.setLoop(THREE.LoopOnce);
    action.clampWhenFinished = true;
    action.play();
  }
  const results = [];
  let first = null;
  const canvas2d = document.createElement('canvas');
  canvas2d.width = setup.width;
  canvas2d.height = setup.height;
  const ctx = canvas2d.getContext('2d');
  for (const t of setup.times) {
    if (mixer) mixer.setTime(t);
    root.updateMatrixWorld(true);
    renderer.render(scene, camera);
    ctx.drawImage(renderer.domElement, 0, 0);
    const px = ctx.getImageData(0, 0, setup.width, setup.height).data;
    const mask = new Uint8Array(setup.width * setup.height);
    let pixels = 0, changed = 0;
    for (let i = 0; i < mask.length; ++i) {
      mask[i] = setup.silhouette ? (px[4 * i] > 127 ? 1 : 0) : (px[4 * i + 3] > 0 ? 1 : 0);
      pixels += mask[i];
      if (first && mask[i] !== first[i]) changed += 1;
    }
    if (!first) first = mask;
    let png = renderer.domElement.toDataURL('image/png');
    if (setup.crop) {
      const [x, y, w, h] = setup.crop;
      const out = document.createElement('canvas');
      out.width = w;
      out.height = h;
      out.getContext('2d').drawImage(renderer.domElement, x, y, w, h, 0, 0, w, h);
      png = out.toDataURL('image/png');
    }
    results.push({ time: t, pixels, changed: changed / Math.max(1, first.reduce((a, b) => a + b, 0)),
                   png });
  }
  return results;
};
window.ready = true;
</script></body></html>`;

const served = await serve({ '/': page_html, '/model.glb': await readFile(args.glb) },
                           { '/three/': join(here, 'node_modules', 'three') });
const browser = await launch();
let failed = false;
try {
  const page = await browser.newPage();
  page.on('pageerror', (e) => { console.error(`page error: ${e.message}`); failed = true; });
  page.on('console', (m) => { if (m.type() === 'error') console.error(`console: ${m.text()}`); });
  await page.goto(`${served.url}/`);
  await page.waitForFunction('window.ready === true', { timeout: 30000 });
  const results = await page.evaluate(
      (setup) => window.render(setup),
      { width, height, projection, cameraWorld, times: args.time, silhouette: args.silhouette,
        crop: args.crop ? args.crop.split(',').map(Number) : null });
  for (let i = 0; i < results.length; ++i) {
    const r = results[i];
    await writeFile(`${args.out}_${i}.png`, Buffer.from(r.png.split(',')[1], 'base64'));
    console.log(JSON.stringify({ time: r.time, pixels: r.pixels, changed: Number(r.changed.toFixed(4)) }));
  }
} finally {
  await browser.close();
  served.close();
}
process.exit(failed ? 1 : 0);
