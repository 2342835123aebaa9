// The operator's console in Chromium against a running `bodybooth-host serve` with a booth
// connected: a wrong password refused; the operator logs in and sees the booth online;
// starts a scan from the console and sees it arrive in the scans list and be reconstructed;
// opens its page (the measurements table, the previews, the model drawn by three.js in
// WebGL); tunes a threshold (a different preview, applied to the booth, a bad value
// refused with the booth's reason); logs out; an admin logs in and
// erases the scan, and it is gone from the list and the API. A screenshot of each page is
// kept in OUT_DIR. Every wait is bounded.
//
// PART: `scans` (the booths live, a scan started, listed, its page, its erasure) or `tuning`
// (a scan started, then the tuning page).
//
// Usage: node console_check.mjs URL SPKI_SHA256_BASE64 OUT_DIR PART
import { launch } from './browser.mjs';

const [url, spki, out, part] = process.argv.slice(2);
if (!['scans', 'tuning'].includes(part)) throw new Error(`PART must be scans or tuning, not ${part}`);
const fail = (why) => { console.error(`FAIL: ${why}`); process.exit(1); };

const browser = await launch([`--ignore-certificate-errors-spki-list=${spki}`]);
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1024, height: 768 }); // a tablet's screen
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error' && !/40[134]|422/.test(m.text())) problems.push(m.text()); });
  page.on('dialog', (d) => d.accept());
  const text = (sel) => page.$eval(sel, (e) => e.textContent);

  await page.goto(`${url}/`, { waitUntil: 'networkidle0', timeout: 30000 });
  await page.waitForSelector('#login:not([hidden])', { timeout: 10000 });
  const login = async (user, password) => {
    await page.$eval('#user', (e) => { e.value = ''; });
    await page.$eval('#password', (e) => { e.value = ''; });
    await page.type('#user', user);
    await page.type('#password', password);
    await page.keyboard.press('Enter'); // the form is used from the keyboard
  };
  await login('operator-1', 'not the password');
  await page.waitForFunction(() => document.querySelector('#login-error').textContent.length > 0, { timeout: 10000 });
  const refused = await text('#login-error');
  if (!/wrong user name or password/.test(refused)) fail(`wrong password: "${refused}"`);
  await page.screenshot({ path: `${out}/console_login.png` });
  console.log(`wrong password refused: "${refused}"`);

  await login('operator-1', 'operator password');
  await page.waitForSelector('tr[data-booth="booth-1"]', { timeout: 15000 });
  const row = await text('tr[data-booth="booth-1"]');
  if (!/online/.test(row) || !/idle/.test(row)) fail(`booth row: "${row}"`);
  await page.screenshot({ path: `${out}/console_booths.png` });
  console.log(`booths page: "${row}"`);

  // What the booths page shows while the scan runs, as the host pushes it (no reload).
  await page.evaluate(() => {
    window.seen = new Set();
    const note = () => document.querySelectorAll('tr[data-booth="booth-1"]').forEach((r) =>
      window.seen.add(`${r.querySelector('.state').textContent}/${r.querySelector('.leds').textContent}`));
    new MutationObserver(note).observe(document.querySelector('#view'), { subtree: true, childList: true, characterData: true });
  });
  const started = Date.now();
  await page.$eval('tr[data-booth="booth-1"] button', (b) => b.click());
  await page.waitForFunction(() => /booth-1: /.test(document.querySelector('#booth-result')?.textContent ?? '') &&
    !/scanning/.test(document.querySelector('#booth-result').textContent), { timeout: 200000 });
  const result = await page.$eval('#booth-result', (e) => ({ cls: e.className, text: e.textContent }));
  if (result.cls !== 'ok') fail(`scan from the console: ${result.text}`);
  await page.waitForFunction(() => [...window.seen].some((s) => s.startsWith('idle/ready')), { timeout: 10000 });
  const seen = await page.evaluate(() => [...window.seen]);
  if (!seen.some((s) => s.startsWith('scanning/')) || !seen.some((s) => s.endsWith('/busy')))
    fail(`the booths page did not follow the scan live: ${seen.join(', ')}`);
  console.log(`booths page followed the scan live: ${seen.join(' → ')}`);
  console.log(`scan started from the console: "${result.text}" in ${((Date.now() - started) / 1000).toFixed(1)} s`);

  // The scan arrives (uploaded, stored) and is reconstructed: the list shows it done.
  let id = null;
  for (let i = 0; i < 120 && !id; ++i) {
    await page.goto(`${url}/#/scans?status=done&r=${i}`, { waitUntil: 'networkidle0' });
    await page.waitForFunction(() => document.querySelector('#view-title')?.textContent === 'Scans', { timeout: 10000 });
    id = await page.$eval('#view', (v) => v.querySelector('tbody a')?.textContent ?? null);
    if (!id) await new Promise((ok) => setTimeout(ok, 1000));
  }
  if (!id) fail('the scan did not arrive in the list as done within 120 s');
  await page.screenshot({ path: `${out}/console_scans.png` });
  console.log(`scan ${id} listed as done, ${((Date.now() - started) / 1000).toFixed(1)} s after the click`);

  await page.click('tbody a');
  await page.waitForSelector('#measurements tbody tr', { timeout: 15000 });
  const measures = await page.$$eval('#measurements tbody tr', (rows) => rows.map((r) => r.textContent));
  if (measures.length < 10 || !measures.some((m) => /stature/.test(m))) fail(`measurements: ${measures}`);
  await page.waitForFunction(() => [...document.images].length >= 2 && [...document.images].every((i) => i.complete && i.naturalWidth > 0), { timeout: 15000 });
  // The 3D view: three.js drew the model (WebGL): a good part of the canvas is not background.
  await page.waitForSelector('#model-view[data-rendered="yes"], #model-status.error', { timeout: 60000 });
  const modelStatus = await text('#model-status');
  const covered = await page.$eval('#model-view', async (c) => {
    const img = new Image();
    img.src = c.toDataURL('image/png');
    await img.decode();
    const s = document.createElement('canvas');
    s.width = c.width; s.height = c.height;
    const g = s.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, s.width, s.height).data;
    let body = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - 0xee) + Math.abs(d[i + 1] - 0xf1) + Math.abs(d[i + 2] - 0xf4) > 30) ++body;
    }
    return body / (d.length / 4);
  });
  if (!(covered > 0.05)) fail(`the 3D view is blank (${(100 * covered).toFixed(1)} % drawn): ${modelStatus}`);
  console.log(`3D view: ${(100 * covered).toFixed(1)} % of the canvas is the model; "${modelStatus}"`);
  await page.screenshot({ path: `${out}/console_scan.png`, fullPage: true });
  console.log(`scan page: ${measures.length} measurements, ${await page.$$eval('img', (i) => i.length)} pictures`);

  if (part === 'tuning') {
  // Tuning (the thesis's GUI): the booth's thresholds as they are in effect; a change is
  // previewed on the booth's latest scan, a different preview; applied, it reaches the
  // booth; a value out of range is refused with the booth's reason.
  await page.goto(`${url}/#/tuning/booth-1`, { waitUntil: 'networkidle0' });
  const chroma = '[id="t-segmentation.chroma_threshold"]';
  await page.waitForSelector('#preview figure[data-view="front"] img', { timeout: 60000 });
  const running = await page.$eval(chroma, (e) => e.value);
  const before = await page.$eval('#preview figure[data-view="front"] img', (i) => i.src);
  const setValue = async (v) => {
    await page.$eval(chroma, (e) => { e.value = ''; });
    await page.type(chroma, v);
  };
  await setValue('30');
  await page.waitForFunction(() => document.querySelector('#preview').dataset.value === '30', { timeout: 60000 });
  const after = await page.$eval('#preview figure[data-view="front"] img', (i) => i.src);
  if (after === before) fail('the preview did not change with chroma_threshold 30');
  await page.screenshot({ path: `${out}/console_tuning.png`, fullPage: true });
  await page.$eval(chroma, (e) => e.closest('tr').querySelector('button').click()); // its Apply
  await page.waitForFunction((sel) => /applied/.test(document.querySelector(sel).closest('tr').textContent), { timeout: 20000 }, chroma);
  const reached = await page.evaluate(async () => (await (await fetch('/api/v1/booths/booth-1')).json()).vision['segmentation.chroma_threshold']);
  if (reached !== 30) fail(`the booth's chroma_threshold after Apply: ${reached}`);
  await setValue('500');
  await page.waitForFunction(() => /Not previewed/.test(document.querySelector('#tuning-status').textContent), { timeout: 60000 });
  await page.$eval(chroma, (e) => e.closest('tr').querySelector('button').click());
  await page.waitForFunction((sel) => /refused/.test(document.querySelector(sel).closest('tr').textContent), { timeout: 20000 }, chroma);
  const refusal = await page.$eval(chroma, (e) => e.closest('tr').textContent);
  if (!/chroma_threshold must be in/.test(refusal)) fail(`the refusal does not say why: ${refusal}`);
  console.log(`tuning: chroma_threshold ${running} → 30 previewed (a different overlay) and applied (the booth reports ${reached}); 500 refused: "${refusal.replace(/.*refused: /, '')}"`);
  } else {

  // Calibration: both cameras, every mark's residual, the cube images with the marks found.
  await page.goto(`${url}/#/calibration`, { waitUntil: 'networkidle0' });
  await page.waitForFunction(() => document.querySelector('#view-title')?.textContent === 'Calibration', { timeout: 10000 });
  await page.waitForFunction(() => [...document.images].length === 2 && [...document.images].every((i) => i.complete && i.naturalWidth > 0), { timeout: 15000 });
  const cams = await page.$$eval('section[data-camera]', (ss) => ss.map((s) => ({
    name: s.dataset.camera, marks: s.querySelectorAll('.residuals tbody tr').length, rms: s.querySelector('p').textContent })));
  if (cams.length !== 2 || cams.some((c) => c.marks !== 24)) fail(`calibration page: ${JSON.stringify(cams)}`);
  await page.screenshot({ path: `${out}/console_calibration.png`, fullPage: true });
  console.log(`calibration page: ${cams.map((c) => `${c.name} ${c.marks} marks`).join(', ')}; ${cams[0].rms.split(';')[0]}`);

  // A viewer or operator sees no erase button; an admin erases the scan.
  await page.goto(`${url}/#/scans/${id}`, { waitUntil: 'networkidle0' });
  await page.waitForSelector('#measurements', { timeout: 15000 });
  if (await page.$('#erase')) fail('the operator is offered to erase');
  await page.click('#logout');
  await page.waitForSelector('#login:not([hidden])', { timeout: 10000 });
  await login('admin-1', 'admin password'); // back on the page the operator left
  await page.waitForSelector('#erase', { timeout: 15000 });
  if (!(await page.evaluate(() => location.hash)).includes(id)) fail('the login did not come back to the scan');
  await page.click('#erase');
  await page.waitForFunction(() => location.hash.startsWith('#/scans') && !location.hash.includes('-'), { timeout: 15000 });
  await page.waitForFunction(() => document.querySelector('#view-title')?.textContent === 'Scans', { timeout: 10000 });
  const listed = await page.$eval('#view', (v) => v.textContent);
  if (listed.includes(id)) fail('the erased scan is still listed');
  const status = await page.evaluate(async (sid) => (await fetch(`/api/v1/scans/${sid}`)).status, id);
  if (status !== 404) fail(`the erased scan's API answer: ${status}`);
  console.log(`scan ${id} erased by the admin: gone from the list, the API answers ${status}`);
  }
  if (problems.length) fail(problems.join('; '));
  console.log(`ok: ${id}`);
} finally {
  await browser.close();
}
