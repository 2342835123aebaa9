// The subject's screen: what to do now, pushed by bodyboothd as its scan goes on (GET /events,
// server-sent); the page never polls. The words are for the person in the booth.

const $ = (id) => document.getElementById(id);

const steps = {
  tpose: {
    title: 'Stretch your arms out',
    detail: 'Stand on the mark, feet a little apart, and stretch both arms out to the sides at shoulder height, palms down.',
  },
  joint: {
    title: 'Now bend your arms',
    detail: 'Keep your upper arms out, let your elbows drop a little, and point your forearms up, hands out to the sides.',
  },
  arms_side: {
    title: 'Arms out again, palms forward',
    detail: 'Stretch both arms out to the sides at shoulder height again, and turn your palms to face forward.',
  },
};

let ticking = null;

function countdown(ms) {
  clearInterval(ticking);
  const end = Date.now() + ms;
  const show = () => {
    const left = Math.ceil((end - Date.now()) / 1000);
    $('countdown').textContent = left > 0 ? String(left) : '';
    $('countdown').hidden = left <= 0;
    if (left <= 0) clearInterval(ticking);
  };
  show();
  ticking = setInterval(show, 200);
}

function render(s) {
  document.body.dataset.phase = s.phase;
  document.body.dataset.step = s.step || '';
  const pose = $('pose');
  const step = steps[s.step];
  $('again').hidden = true;
  $('countdown').hidden = true;
  clearInterval(ticking);
  pose.hidden = !(step && (s.phase === 'pose' || s.phase === 'capturing'));
  if (step) {
    pose.src = `/poses/${s.step}.svg`;
    pose.alt = `${step.title}: ${step.detail}`;
  }
  switch (s.phase) {
    case 'pose':
      $('title').textContent = step ? step.title : 'Take the pose';
      $('detail').textContent = step ? `${step.detail} Then hold still.` : '';
      if (s.reason) {
        $('again').hidden = false;
        $('again').textContent = `Once more: ${s.reason}`;
      }
      if (s.countdown_ms > 0) countdown(s.countdown_ms);
      break;
    case 'capturing':
      $('title').textContent = 'Hold still…';
      $('detail').textContent = 'Taking the picture.';
      break;
    case 'processing':
      $('title').textContent = 'Thank you! You can relax now.';
      $('detail').textContent = 'The booth is measuring you: this takes a few seconds.';
      break;
    case 'sending':
      $('title').textContent = 'Sending your scan…';
      $('detail').textContent = s.message || 'Your 3D model is made from it next.';
      break;
    case 'done':
      $('title').textContent = 'Done — thank you!';
      $('detail').textContent = s.message || 'Your scan is saved; your 3D model is being made.';
      if (s.preview) { // what the host made of it
        pose.hidden = false;
        pose.src = s.preview;
        pose.alt = 'Your 3D model, seen from the front camera';
      }
      if (s.measurements) {
        const names = { stature: 'Height', chest: 'Chest', waist: 'Waist', hip: 'Hips' };
        const shown = Object.entries(names).filter(([k]) => k in s.measurements)
          .map(([k, label]) => `${label} ${(s.measurements[k] / 10).toFixed(1)} cm`);
        if (shown.length) $('detail').textContent = `${s.message} ${shown.join(' · ')}`;
      }
      break;
    case 'failed':
      $('title').textContent = 'That did not work, sorry.';
      $('detail').textContent = `${s.message || ''} Please press the button to try again, or ask the staff.`;
      break;
    case 'connecting':
      $('title').textContent = 'One moment…';
      $('detail').textContent = 'The booth is starting.';
      break;
    default:
      $('title').textContent = 'Welcome';
      $('detail').textContent = 'Step into the booth and press the button to start your scan.';
  }
}

// The stream reconnects by itself; only when it stays away (the daemon restarting) does the
// page say so.
let lost = null;
const events = new EventSource('/events');
events.addEventListener('state', (e) => {
  clearTimeout(lost);
  render(JSON.parse(e.data));
});
events.onerror = () => {
  clearTimeout(lost);
  lost = setTimeout(() => render({ phase: 'connecting' }), 5000);
};
