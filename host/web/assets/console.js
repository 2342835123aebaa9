// The operator's console: one page, its views chosen by the address's #fragment
// (#/booths, #/scans, #/scans/ID, #/tuning/BOOTH, #/calibration), everything from the JSON API under /api/v1
// (docs/console.md). No inline script or style: the Content-Security-Policy forbids both.

const api = '/api/v1';
let session = null; // {user, role, csrf_token}
let events = null; // the booths view's event stream

const $ = (id) => document.getElementById(id);

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'text') e.textContent = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? '' : v);
  }
  for (const c of children.flat()) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
}

async function call(method, path, body) {
  const headers = {};
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  if (method !== 'GET' && session) headers['X-CSRF-Token'] = session.csrf_token;
  const r = await fetch(api + path, {
    method, headers, credentials: 'same-origin',
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await r.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch { json = null; }
  if (r.status === 401 && path !== '/session') { showLogin(); throw new Error('logged out'); }
  if (!r.ok) throw new Error((json && json.error) || `${method} ${path}: HTTP ${r.status}`);
  return json;
}

function showLogin(message = '') {
  session = null;
  if (events) { events.close(); events = null; }
  $('login').hidden = false;
  $('nav').hidden = true;
  $('logout').hidden = true;
  $('who').textContent = '';
  $('view').replaceChildren();
  $('login-error').textContent = message;
  $('user').focus();
}

function loggedIn(s) {
  session = s;
  $('login').hidden = true;
  $('nav').hidden = false;
  $('logout').hidden = false;
  $('who').textContent = `${s.user} (${s.role})`;
  route();
}

const roles = ['viewer', 'operator', 'admin'];
const may = (role) => session && roles.indexOf(session.role) >= roles.indexOf(role);

function when(ms) {
  return ms ? new Date(ms).toLocaleString() : '';
}

function setView(title, ...content) {
  document.title = `${title} · bodybooth console`;
  $('view').replaceChildren(el('h1', { text: title, id: 'view-title' }), ...content);
}

function notice(text, cls = 'muted') {
  return el('p', { class: cls, role: cls === 'error' ? 'alert' : 'status', text });
}

// Booths: online or known from their scans; state, LEDs and last error, live: the host
// pushes every change the booths report (server-sent events, GET /api/v1/events).
function boothRows(booths) {
  return booths.map((b) => el('tr', { 'data-booth': b.booth_id },
    el('th', { scope: 'row', text: b.booth_id }),
    el('td', { class: b.online ? 'ok' : 'muted', text: b.online ? 'online' : 'offline' }),
    el('td', { class: 'state', text: b.state || '' }),
    el('td', { class: `leds leds-${b.leds || 'none'}`, text: b.leds || '' }),
    el('td', { text: b.scans ?? '' }),
    el('td', { text: b.spooled ?? '' }),
    el('td', { class: b.last_error ? 'error' : '', text: b.last_error || b.last_outcome || '' }),
    el('td', {}, b.online && may('operator')
      ? [el('button', { type: 'button', 'data-action': `scan-${b.booth_id}`, onclick: (e) => startScan(b.booth_id, e.target) }, `Scan on ${b.booth_id}`),
        ' ', el('a', { href: `#/tuning/${encodeURIComponent(b.booth_id)}`, 'data-action': `tune-${b.booth_id}` }, `Tune ${b.booth_id}`)]
      : '')));
}

// Only the rows that changed are replaced: a control being pressed or focused stays.
function renderBooths(booths) {
  const body = $('booth-rows');
  if (!body) return;
  const focused = document.activeElement && document.activeElement.dataset.action;
  const old = new Map([...body.children].map((r) => [r.dataset.booth, r]));
  const rows = boothRows(booths).map((row, i) => {
    row.dataset.shown = JSON.stringify(booths[i]);
    const was = old.get(row.dataset.booth);
    return was && was.dataset.shown === row.dataset.shown ? was : row;
  });
  if (rows.length !== body.children.length || rows.some((r, i) => body.children[i] !== r))
    body.replaceChildren(...rows);
  $('no-booths').hidden = booths.length > 0;
  if (focused && document.activeElement === document.body) {
    const again = body.querySelector(`[data-action="${CSS.escape(focused)}"]`);
    if (again) again.focus();
  }
}

async function showBooths() {
  const { booths } = await call('GET', '/booths');
  setView('Booths',
    el('p', { id: 'no-booths', text: 'No booth has connected yet.', class: 'muted', hidden: booths.length > 0 }),
    el('table', {},
      el('caption', { class: 'muted', text: 'Booths, updated as they change' }),
      el('thead', {}, el('tr', {}, ...['Booth', 'Link', 'State', 'LEDs', 'Scans', 'Waiting', 'Last outcome', ''].map((h) => el('th', { scope: 'col', text: h })))),
      el('tbody', { id: 'booth-rows' })),
    el('p', { id: 'booth-result', role: 'status' }));
  renderBooths(booths);
  events = new EventSource(`${api}/events`);
  events.addEventListener('booths', (e) => renderBooths(JSON.parse(e.data)));
}

async function startScan(id, button) {
  button.disabled = true;
  const out = $('booth-result');
  out.className = 'muted';
  out.textContent = `Booth ${id} is scanning…`;
  try {
    const r = await call('POST', `/booths/${encodeURIComponent(id)}/scan`);
    out.className = 'ok';
    out.textContent = `Booth ${id}: ${r.message}`;
  } catch (e) {
    out.className = 'error';
    out.textContent = `Booth ${id}: ${e.message}`;
  } finally {
    button.disabled = false;
  }
}

// Scans: the index newest first, filtered by booth and status, 25 a page.
async function showScans(params) {
  const limit = 25;
  const offset = Math.max(0, parseInt(params.get('offset') || '0', 10) || 0);
  const booth = params.get('booth') || '';
  const status = params.get('status') || '';
  const q = new URLSearchParams({ limit, offset });
  if (booth) q.set('booth', booth);
  if (status) q.set('status', status);
  const page = await call('GET', `/scans?${q}`);
  const go = (o) => {
    const p = new URLSearchParams({ offset: o });
    if (booth) p.set('booth', booth);
    if (status) p.set('status', status);
    location.hash = `#/scans?${p}`;
  };
  const boothInput = el('input', { id: 'f-booth', name: 'booth', value: booth });
  const statusSelect = el('select', { id: 'f-status', name: 'status' },
    ['', 'received', 'reconstructing', 'retrying', 'done', 'failed'].map((s) =>
      el('option', { value: s, selected: s === status, text: s || 'any' })));
  const filters = el('form', { class: 'filters', role: 'search', onsubmit: (e) => {
    e.preventDefault();
    const p = new URLSearchParams({ offset: 0 });
    if (boothInput.value) p.set('booth', boothInput.value);
    if (statusSelect.value) p.set('status', statusSelect.value);
    location.hash = `#/scans?${p}`;
  } },
  el('label', { for: 'f-booth' }, 'Booth', boothInput),
  el('label', { for: 'f-status' }, 'Status', statusSelect),
  el('button', { type: 'submit' }, 'Search'));
  const rows = page.scans.map((s) => el('tr', {},
    el('td', {}, el('a', { href: `#/scans/${s.scan_id}` }, s.scan_id)),
    el('td', { text: s.booth_id }),
    el('td', { class: s.status === 'failed' ? 'error' : s.status === 'done' ? 'ok' : '', text: s.status }),
    el('td', { text: when(s.received_unix_ms) }),
    el('td', { class: 'error', text: s.error })));
  const last = Math.min(page.total, offset + page.scans.length);
  setView('Scans', filters,
    page.total === 0 ? notice('No scan matches.') :
      el('table', {},
        el('caption', { class: 'muted', id: 'scans-count', text: `${offset + 1}–${last} of ${page.total}` }),
        el('thead', {}, el('tr', {}, ...['Scan', 'Booth', 'Status', 'Received', 'Error'].map((h) => el('th', { scope: 'col', text: h })))),
        el('tbody', {}, rows)),
    el('div', { class: 'pager' },
      el('button', { type: 'button', class: 'secondary', disabled: offset === 0, onclick: () => go(Math.max(0, offset - limit)) }, 'Newer'),
      el('button', { type: 'button', class: 'secondary', disabled: last >= page.total, onclick: () => go(offset + limit) }, 'Older')));
}

function measurementRows(m) {
  const rows = [];
  const fmt = (v) => (typeof v === 'number' ? v.toFixed(0) : String(v));
  for (const [name, v] of Object.entries(m.lengths_mm || {})) rows.push(['length', name, fmt(v)]);
  for (const [name, g] of Object.entries(m.girths_mm || {})) rows.push(['girth', name, fmt(g.value)]);
  return rows.map(([kind, name, value]) => el('tr', {},
    el('th', { scope: 'row', text: name.replaceAll('_', ' ') }),
    el('td', { text: kind }),
    el('td', { class: 'number', text: value })));
}

// One scan: status, measurements, the previews and overlays, downloads, erasure.
async function showScan(id) {
  const s = await call('GET', `/scans/${encodeURIComponent(id)}`);
  const names = new Set(s.files.map((f) => f.name));
  const file = (n) => `${api}/scans/${encodeURIComponent(id)}/files/${n}`;
  // The model's previews, then each view's overlay (the silhouette and joints the booth found).
  const overlays = Object.entries((s.manifest && s.manifest.views) || {})
    .map(([view, v]) => [v.overlay, `${view.replaceAll('_', ' ')} view: silhouette and joints`]);
  const pictures = [['preview_model_front.png', 'model from the front camera'],
    ['preview_model_side.png', 'model from the side camera'],
    ['preview_iou_front.png', 'model against the front silhouette'],
    ['preview_iou_side.png', 'model against the side silhouette'], ...overlays]
    .filter(([n]) => n && names.has(n))
    .map(([n, caption]) => el('figure', {},
      el('img', { src: file(n), alt: caption }),
      el('figcaption', { text: caption })));
  const downloads = ['model.glb', 'model.wrl', 'model.x3d', 'measurements.json', 'manifest.json']
    .filter((n) => names.has(n))
    .map((n) => el('a', { href: `${file(n)}?download=1`, download: n }, n));
  const parts = [
    el('p', {}, `Booth ${s.booth_id}, received ${when(s.received_unix_ms)}: `,
      el('strong', { class: s.status === 'failed' ? 'error' : '', id: 'scan-status', text: s.status }),
      s.error ? el('span', { class: 'error', text: ` — ${s.error}` }) : ''),
  ];
  if (s.flags) parts.push(notice(`Flagged: ${s.flags}`, 'error'));
  if (s.measurements) {
    parts.push(el('h2', { text: 'Measurements (mm)' }),
      el('table', { id: 'measurements' },
        el('thead', {}, el('tr', {}, ...['Measure', 'Kind', 'mm'].map((h) => el('th', { scope: 'col', text: h })))),
        el('tbody', {}, measurementRows(s.measurements))));
  }
  if (names.has('model.glb')) {
    const canvas = el('canvas', { id: 'model-view', width: 480, height: 640, role: 'img',
      'aria-label': 'The skinned 3D model of this scan; drag to turn it, scroll to zoom' });
    const status = el('p', { id: 'model-status', class: 'muted', role: 'status', text: 'Loading the model…' });
    parts.push(el('h2', { text: '3D model' }), canvas, status);
    showModel(canvas, status, file('model.glb'));
  }
  if (pictures.length) parts.push(el('h2', { text: 'Previews and overlays' }), el('div', { class: 'figures' }, pictures));
  if (downloads.length) parts.push(el('h2', { text: 'Downloads' }), el('p', { class: 'downloads' }, downloads));
  if (may('admin')) {
    parts.push(el('h2', { text: 'Erase' }),
      el('p', { class: 'muted', text: "Erasing removes every file of this scan (the booth's images, the model, the measurements) and its index entry; a booth sending it again is refused." }),
      el('button', { type: 'button', class: 'danger', id: 'erase', onclick: () => eraseScan(id) }, 'Erase this scan'));
  }
  setView(`Scan ${id}`, ...parts);
}

// The scan's model.glb in three.js (Debian's libjs-three, copied into the pages at build
// time), lit from the front, turned with the mouse, a finger or the arrow keys.
async function showModel(canvas, status, url) {
  try {
    const THREE = await import('/vendor/three/build/three.module.js');
    const { GLTFLoader } = await import('/vendor/three/examples/jsm/loaders/GLTFLoader.js');
    const { OrbitControls } = await import('/vendor/three/examples/jsm/controls/OrbitControls.js');
    const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    renderer.setClearColor(0xeef1f4);
    renderer.outputEncoding = THREE.sRGBEncoding;
    const scene = new THREE.Scene();
    scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.0));
    const key = new THREE.DirectionalLight(0xffffff, 0.6);
    key.position.set(1, 2, 3);
    scene.add(key);
    const gltf = await new Promise((ok, no) => new GLTFLoader().load(url, ok, undefined, no));
    scene.add(gltf.scene);
    const box = new THREE.Box3().setFromObject(gltf.scene);
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3());
    const camera = new THREE.PerspectiveCamera(30, canvas.width / canvas.height, 0.05, 50);
    // Far enough that the whole body fits: its height in the vertical field, its span in the
    // horizontal one.
    const tanV = Math.tan((camera.fov / 2) * Math.PI / 180);
    const distance = 1.1 * Math.max(size.y / 2 / tanV, size.x / 2 / (tanV * camera.aspect)) + size.z / 2;
    camera.position.set(centre.x, centre.y, centre.z + distance); // the body faces +Z
    const controls = new OrbitControls(camera, canvas);
    controls.target.copy(centre);
    controls.update();
    const draw = () => renderer.render(scene, camera);
    controls.addEventListener('change', draw);
    draw();
    status.textContent = `${(size.y * 1000).toFixed(0)} mm tall; drag to turn, scroll to zoom.`;
    canvas.dataset.rendered = 'yes';
  } catch (e) {
    status.className = 'error';
    status.textContent = `The 3D model could not be shown: ${e.message}`;
  }
}

async function eraseScan(id) {
  if (!window.confirm(`Erase scan ${id} and every file of it? This cannot be undone.`)) return;
  try {
    await call('DELETE', `/scans/${encodeURIComponent(id)}`);
    location.hash = '#/scans';
  } catch (e) {
    $('view').append(notice(`Not erased: ${e.message}`, 'error'));
  }
}

// The thesis's tuning GUI: the booth's segmentation and joint thresholds as controls; each
// change previews the booth's last capture processed with it (on the booth, not applied),
// and Apply sets it on the booth, which may refuse it with its reason.
const tunables = [
  ['segmentation', 'chroma_threshold', 'Chroma distance threshold (CD)'],
  ['segmentation', 'alpha_low', 'Brightness ratio α, low'],
  ['segmentation', 'alpha_high', 'Brightness ratio α, high'],
  ['segmentation', 'coverage', 'Coarse-pass coverage'],
  ['silhouette', 'open_px', 'Opening (px)'],
  ['silhouette', 'close_px', 'Closing (px)'],
  ['joints', 'contour_t_arm', 'Contour corner arm T_arm (of the height)'],
  ['joints', 'contour_t_d', 'Contour corner depth T_d (of the height)'],
  ['joints', 'contour_t_angle_deg', 'Contour corner angle T_angle (°)'],
  ['joints', 'skeleton_t_arm', 'Skeleton corner arm T_arm (of the height)'],
  ['joints', 'skeleton_t_d', 'Skeleton corner depth T_d (of the height)'],
  ['joints', 'skeleton_t_angle_deg', 'Skeleton corner angle T_angle (°)'],
];

async function showTuning(id) {
  const b = await call('GET', `/booths/${encodeURIComponent(id)}`);
  const values = b.vision || {}; // the thresholds in effect on the booth
  const previews = el('div', { class: 'figures', id: 'preview' });
  const state = el('p', { id: 'tuning-status', role: 'status', class: 'muted', text: 'Previewing the running values…' });
  let timer = null;
  let asked = 0;
  const preview = async (key, value) => {
    const mine = ++asked;
    state.className = 'muted';
    state.textContent = key ? `Previewing ${key} = ${value}…` : 'Previewing the running values…';
    try {
      const p = await call('POST', `/booths/${encodeURIComponent(id)}/preview`, { key, value });
      if (mine !== asked) return; // a newer value was asked for meanwhile
      previews.replaceChildren(...p.views.map((v) => el('figure', { 'data-view': v.view },
        v.overlay ? el('img', { src: v.overlay, alt: `${v.view.replaceAll('_', ' ')} view with this value: silhouette and joints` }) : '',
        el('figcaption', { class: v.error ? 'error' : '', text: `${v.view.replaceAll('_', ' ')} view${v.error ? ` — ${v.error}` : ': ok'}` }))));
      state.className = 'ok';
      state.textContent = `Preview: ${p.message}`;
      previews.dataset.key = key;
      previews.dataset.value = value;
    } catch (e) {
      if (mine !== asked) return;
      state.className = 'error';
      state.textContent = `Not previewed: ${e.message}`;
    }
  };
  const rows = tunables.map(([section, name, label]) => {
    const key = `${section}.${name}`;
    const current = values[key];
    const input = el('input', { id: `t-${key}`, name: key, type: 'number', step: 'any', value: current ?? '', 'data-key': key });
    const result = el('span', { role: 'status', class: 'muted' });
    const apply = el('button', { type: 'button', class: 'secondary', disabled: true, onclick: async () => {
      apply.disabled = true;
      try {
        const r = await call('PUT', `/booths/${encodeURIComponent(id)}/parameters/${encodeURIComponent(key)}`, { value: input.value });
        result.className = 'ok';
        result.textContent = `applied: ${r.message}`;
        input.dataset.applied = input.value;
      } catch (e) {
        result.className = 'error';
        result.textContent = `refused: ${e.message}`;
        apply.disabled = false;
      }
    } }, 'Apply');
    input.dataset.applied = input.value;
    input.addEventListener('input', () => {
      apply.disabled = input.value === input.dataset.applied || input.value === '';
      result.textContent = '';
      clearTimeout(timer);
      if (input.value !== '') timer = setTimeout(() => preview(key, input.value), 400);
    });
    return el('tr', {},
      el('th', { scope: 'row' }, el('label', { for: `t-${key}` }, label), el('br'), el('code', { class: 'muted', text: key })),
      el('td', {}, input), el('td', {}, apply, ' ', result));
  });
  setView(`Tuning ${id}`,
    el('p', { class: 'muted', text: "Each change is previewed on the booth's latest scan (its background plates and its four views, processed again on the booth with that value); nothing changes on the booth until you apply it." }),
    el('table', { id: 'tunables' },
      el('thead', {}, el('tr', {}, ...['Parameter', 'Value', ''].map((h) => el('th', { scope: 'col', text: h })))),
      el('tbody', {}, rows)),
    el('h2', { text: 'Preview' }), state, previews);
  preview('', '');
}

// Calibration: each camera's fit to the cube (RMS, focal length, OpenCV's own as a check),
// its image with the marks found, and every mark's residual, the worst first.
async function showCalibration() {
  const c = await call('GET', '/calibration');
  const parts = [el('p', { class: 'muted' }, `Camera file ${c.file}`, el('br'), `calibration_id ${c.calibration_id}`)];
  for (const [name, cam] of Object.entries(c.cameras)) {
    const rows = [...cam.residuals_px]
      .map((r) => ({ ...r, d: Math.hypot(r.du, r.dv) }))
      .sort((a, b) => b.d - a.d)
      .map((r) => el('tr', {},
        el('th', { scope: 'row', text: r.name }),
        el('td', { text: r.du.toFixed(3) }), el('td', { text: r.dv.toFixed(3) }),
        el('td', { class: r.d >= 0.5 ? 'error' : 'ok', text: r.d.toFixed(3) })));
    parts.push(el('section', { 'data-camera': name, 'aria-labelledby': `cam-${name}` },
      el('h2', { id: `cam-${name}`, text: `${name} camera` }),
      el('p', {}, `RMS ${cam.rms_px.toFixed(3)} px over ${cam.residuals_px.length} marks; f ${cam.f_px.toFixed(1)} px, image ${cam.image_size.join(' × ')}; OpenCV's own: f ${cam.opencv_check.f_px.toFixed(1)} px, RMS ${cam.opencv_check.rms_px.toFixed(3)} px`),
      cam.marks_image
        ? el('figure', {}, el('img', { src: `${api}/calibration/marks/${encodeURIComponent(name)}`, alt: `The cube seen by the ${name} camera, each found mark circled and named, its residual drawn 100 times as long` }),
          el('figcaption', { text: 'Marks found; residuals ×100 (green under 0.5 px)' }))
        : notice('No marks image beside the camera file (bodybooth-host calibrate writes one).'),
      el('table', { class: 'residuals' },
        el('caption', { class: 'muted', text: `Residuals (px), the worst first` }),
        el('thead', {}, el('tr', {}, ...['Mark', 'du', 'dv', '|d|'].map((h) => el('th', { scope: 'col', text: h })))),
        el('tbody', {}, rows))));
  }
  setView('Calibration', ...parts);
}

async function route() {
  if (events) { events.close(); events = null; }
  if (!session) return;
  const hash = location.hash || '#/booths';
  const [path, query] = hash.slice(1).split('?');
  const parts = path.split('/').filter(Boolean);
  try {
    if (parts[0] === 'calibration') await showCalibration();
    else if (parts[0] === 'tuning' && parts[1]) await showTuning(decodeURIComponent(parts[1]));
    else if (parts[0] === 'scans' && parts[1]) await showScan(decodeURIComponent(parts[1]));
    else if (parts[0] === 'scans') await showScans(new URLSearchParams(query || ''));
    else await showBooths();
    $('main').focus();
  } catch (e) {
    if (session) setView('Error', notice(e.message, 'error'));
  }
}

$('login-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  $('login-error').textContent = '';
  try {
    loggedIn(await call('POST', '/session', { user: $('user').value, password: $('password').value }));
    $('password').value = '';
  } catch (err) {
    $('login-error').textContent = err.message;
  }
});

$('logout').addEventListener('click', async () => {
  try { await call('DELETE', '/session'); } finally { showLogin(); }
});

window.addEventListener('hashchange', route);

call('GET', '/session').then(loggedIn).catch(() => showLogin());
