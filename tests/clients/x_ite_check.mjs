// X_ITE (npm x_ite), an X3D browser in JavaScript, loads an X3D file in headless Chromium
// and reports its skinned humanoid as one JSON line: the joints, the skin's coordinates and
// the skin's shapes. Exits 1 when the file did not load, the humanoid has not JOINTS joints
// (16 by default: a whole body's LOA-1 set) each but HumanoidRoot weighting the skin, or X_ITE
// or the page printed an error or a warning.
//
// node x_ite_check.mjs MODEL.x3d [JOINTS]
import { readFile } from 'node:fs/promises';
import { basename, dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launch, serve } from './browser.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const file = process.argv[2];
if (!file) throw new Error('usage: node x_ite_check.mjs MODEL.x3d');
const expected = Number(process.argv[3] ?? 16);
const name = `/${basename(file)}`;
const page_html = `<!doctype html><html><head><meta charset="utf-8">
<script src="/x_ite/x_ite.min.js"></script></head>
<body style="margin:0"><x3d-canvas style="width:640px;height:480px"></x3d-canvas></body></html>`;
const served = await serve({ '/': page_html, [name]: await readFile(file) },
                           { '/x_ite/': join(here, 'node_modules', 'x_ite', 'dist') });
const browser = await launch();
const complaints = [];
try {
  const page = await browser.newPage();
  page.on('pageerror', (e) => complaints.push(`page error: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error' || m.type() === 'warn') complaints.push(`${m.type()}: ${m.text()}`);
  });
  await page.goto(`${served.url}/`);
  const report = await page.evaluate(async (url) => {
    const canvas = document.querySelector('x3d-canvas');
    const browser = X3D.getBrowser(canvas);
    await browser.loadURL(new X3D.MFString(url));
    const humanoid = browser.currentScene.getNamedNode('hanim_humanoid');
    const joints = [...humanoid.joints].map((j) => j.name);
    const weighted = [...humanoid.joints].filter((j) => j.skinCoordIndex.length > 0).length;
    return { version: browser.version, humanoid: humanoid.name, humanoid_version: humanoid.version,
             joints, weighted_joints: weighted, skin_points: humanoid.skinCoord.point.length,
             skin_shapes: humanoid.skin.length };
  }, name);
  console.log(JSON.stringify(report));
  for (const c of complaints) console.log(c);
  const ok = complaints.length === 0 && report.joints.length === expected &&
             report.weighted_joints === expected - 1 && report.skin_points > 0 &&
             report.skin_shapes === 1;
  if (!ok) console.log(`expected ${expected} joints, ${expected - 1} of them weighted, one skin`);
  process.exitCode = ok ? 0 : 1;
} catch (e) {
  console.log(`X_ITE could not load ${file}: ${e.message}`);
  for (const c of complaints) console.log(c);
  process.exitCode = 1;
} finally {
  await browser.close();
  served.close();
}
