// The subject's screen in Chromium, against a running bodyboothd whose scripted button press
// starts a scan on the replay camera: the page walks through the three poses (each drawn,
// with its countdown), then processing and the result — the host's preview of the model and
// a few measurements, sent back to the booth — pushed by the daemon as they happen.
// A screenshot of each pose is kept in OUT_DIR. Then the page alone, fed by a stand-in
// stream, shows a failed pose check's reason in plain words and the retry. Bounded waits.
//
// Usage: node screen_check.mjs URL OUT_DIR
import { launch, serve } from './browser.mjs';
import { readFile } from 'node:fs/promises';

const [url, out] = process.argv.slice(2);
const fail = (why) => { console.error(`FAIL: ${why}`); process.exit(1); };

const browser = await launch();
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 800 }); // a booth's landscape display
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  await page.goto(`${url}/`, { waitUntil: 'domcontentloaded', timeout: 30000 });
  await page.evaluate(() => {
    window.phases = [];
    const note = () => {
      const p = `${document.body.dataset.phase}${document.body.dataset.step ? `:${document.body.dataset.step}` : ''}`;
      if (window.phases.at(-1) !== p) window.phases.push(p);
    };
    note();
    new MutationObserver(note).observe(document.body, { attributes: true });
  });
  for (const step of ['tpose', 'joint', 'arms_side']) {
    await page.waitForFunction((s) => document.body.dataset.phase === 'pose' && document.body.dataset.step === s,
      { timeout: 60000, polling: 'mutation' }, step);
    await page.waitForFunction(() => !document.querySelector('#countdown').hidden, { timeout: 5000 });
    const shown = await page.evaluate(() => ({
      title: document.querySelector('#title').textContent,
      pose: document.querySelector('#pose').getAttribute('src'),
      visible: !document.querySelector('#pose').hidden,
      countdown: document.querySelector('#countdown').textContent,
    }));
    if (!shown.visible || !shown.pose.endsWith(`${step}.svg`)) fail(`${step}: the pose is not drawn (${JSON.stringify(shown)})`);
    if (!/^[1-9]$/.test(shown.countdown)) fail(`${step}: no countdown (${shown.countdown})`);
    await page.screenshot({ path: `${out}/screen_${step}.png` });
    console.log(`${step}: "${shown.title}", ${shown.pose}, countdown ${shown.countdown}`);
  }
  await page.waitForFunction(() => document.body.dataset.phase === 'done', { timeout: 60000, polling: 'mutation' });
  // The host made the model and sent the booth its preview and a few measurements.
  await page.waitForFunction(() => document.querySelector('#pose').src.startsWith('data:image/png') &&
    !document.querySelector('#pose').hidden, { timeout: 60000 });
  await page.waitForFunction(() => document.querySelector('#pose').complete && document.querySelector('#pose').naturalWidth > 0, { timeout: 10000 });
  const told = await page.$eval('#detail', (e) => e.textContent);
  if (!/Height 1[5-9]\d\.\d cm/.test(told) || !/Chest/.test(told)) fail(`the result's measurements: "${told}"`);
  console.log(`result from the host: "${told}"`);
  await page.screenshot({ path: `${out}/screen_done.png` });
  const phases = await page.evaluate(() => window.phases);
  const expect = ['pose:tpose', 'capturing:tpose', 'pose:joint', 'capturing:joint', 'pose:arms_side',
    'capturing:arms_side', 'processing', 'done'];
  let at = 0;
  for (const p of phases) if (p.startsWith(expect[at] ?? '\u0000')) ++at;
  if (at !== expect.length) fail(`the phases shown: ${phases.join(' → ')}`);
  console.log(`phases: ${phases.join(' → ')}`);
  const title = await page.$eval('#title', (e) => e.textContent);
  console.log(`result: "${title}"`);

  // A pose check that failed: the page says why, in the words the booth gives, and the retry.
  const html = await readFile(new URL('../../appliance/screen/assets/index.html', import.meta.url));
  const reason = 'the left upper arm is 31° below horizontal (stretch both arms out horizontally)';
  const feed = await serve({
    '/': html,
    '/events': { type: 'text/event-stream',
      body: `event: state\ndata: ${JSON.stringify({ phase: 'pose', step: 'tpose', reason, countdown_ms: 3000 })}\n\n` },
  }, { '/': new URL('../../appliance/screen/assets/', import.meta.url).pathname });
  const again = await browser.newPage();
  await again.setViewport({ width: 1280, height: 800 });
  await again.goto(`${feed.url}/`, { waitUntil: 'domcontentloaded' });
  await again.waitForFunction(() => !document.querySelector('#again').hidden, { timeout: 10000 });
  const said = await again.$eval('#again', (e) => e.textContent);
  if (said !== `Once more: ${reason}`) fail(`the retry says "${said}"`);
  const retitled = await again.$eval('#title', (e) => e.textContent);
  if (retitled !== 'Stretch your arms out') fail(`the retry's title: "${retitled}"`);
  await again.screenshot({ path: `${out}/screen_retry.png` });
  console.log(`retry: "${said}"`);
  feed.close();
  if (problems.length) fail(problems.join('; '));
  console.log('ok');
} finally {
  await browser.close();
}
