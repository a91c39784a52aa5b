// The cockpit page: reads the bridge's event stream (/events, one JSON frame per message),
// draws the primary flight display on a canvas, writes the latest numbers into elements with
// stable ids (tests read them), and posts key presses to /key, where the bridge turns them
// into PilotInput with the terminal pilot's key map. Hand-written, no framework, nothing
// fetched from elsewhere.
'use strict';

const $ = (id) => document.getElementById(id);
const fmt = (v, d) => (v === null || v === undefined || Number.isNaN(v) ? '-' : v.toFixed(d));
let keysSent = 0;
let lastFrame = null;

function text(id, s) {
  const e = $(id);
  if (e.textContent !== s) e.textContent = s;
}

// ---- the primary flight display -------------------------------------------------------
const canvas = $('pfd');
const g = canvas.getContext('2d');
const W = canvas.width, H = canvas.height;
const CX = W / 2, CY = H / 2 - 10;
const R = 170;                 // radius of the attitude sphere's window, px
const PX_PER_DEG = 5;          // pitch ladder scale

function drawAttitude(f) {
  const roll = f.roll_deg * Math.PI / 180;
  g.save();
  g.beginPath();
  g.arc(CX, CY, R, 0, 2 * Math.PI);
  g.clip();
  g.translate(CX, CY);
  g.rotate(-roll);
  const dy = f.pitch_deg * PX_PER_DEG;
  g.fillStyle = '#2f7fd0';
  g.fillRect(-2 * R, -3 * R + dy, 4 * R, 3 * R);
  g.fillStyle = '#8a5a2b';
  g.fillRect(-2 * R, dy, 4 * R, 3 * R);
  g.strokeStyle = '#fff';
  g.lineWidth = 2;
  g.beginPath(); g.moveTo(-2 * R, dy); g.lineTo(2 * R, dy); g.stroke();
  // Pitch ladder, every 5 deg, numbered every 10.
  g.font = '12px sans-serif';
  g.fillStyle = '#fff';
  g.lineWidth = 1.5;
  for (let p = -90; p <= 90; p += 5) {
    if (p === 0) continue;
    const y = dy - p * PX_PER_DEG;
    if (Math.abs(y) > R) continue;
    const half = p % 10 === 0 ? 50 : 25;
    g.beginPath(); g.moveTo(-half, y); g.lineTo(half, y); g.stroke();
    if (p % 10 === 0) {
      g.textAlign = 'right'; g.fillText(String(p), -half - 4, y + 4);
      g.textAlign = 'left'; g.fillText(String(p), half + 4, y + 4);
    }
  }
  g.restore();
  // Roll scale: ticks at 10, 20, 30, 45, 60 deg, pointer turning with the bank.
  g.save();
  g.translate(CX, CY);
  g.strokeStyle = '#fff';
  g.lineWidth = 2;
  for (const a of [-60, -45, -30, -20, -10, 0, 10, 20, 30, 45, 60]) {
    const t = (a - 90) * Math.PI / 180;
    const len = a % 30 === 0 ? 14 : 8;
    g.beginPath();
    g.moveTo(Math.cos(t) * R, Math.sin(t) * R);
    g.lineTo(Math.cos(t) * (R + len), Math.sin(t) * (R + len));
    g.stroke();
  }
  g.rotate(-roll);
  g.fillStyle = '#ffd000';
  g.beginPath(); g.moveTo(0, -R + 2); g.lineTo(-8, -R + 16); g.lineTo(8, -R + 16); g.closePath(); g.fill();
  g.restore();
  // The aircraft symbol, fixed.
  g.strokeStyle = '#ffd000';
  g.lineWidth = 4;
  g.beginPath();
  g.moveTo(CX - 70, CY); g.lineTo(CX - 25, CY); g.lineTo(CX - 12, CY + 10);
  g.moveTo(CX + 70, CY); g.lineTo(CX + 25, CY); g.lineTo(CX + 12, CY + 10);
  g.stroke();
  g.fillStyle = '#ffd000';
  g.fillRect(CX - 3, CY - 3, 6, 6);
}

// A vertical tape: value in the middle box, ticks every `step`, labels every `label`.
function drawTape(x, value, step, label, unit, title) {
  const top = CY - R, h = 2 * R, w = 70, pxPer = 40 / step;
  g.save();
  g.fillStyle = 'rgba(40,44,52,0.9)';
  g.fillRect(x, top, w, h);
  g.beginPath(); g.rect(x, top, w, h); g.clip();
  g.strokeStyle = '#ccc'; g.fillStyle = '#ddd'; g.font = '12px sans-serif'; g.lineWidth = 1;
  const first = Math.floor((value - h / 2 / pxPer) / step) * step;
  for (let v = first; v <= value + h / 2 / pxPer; v += step) {
    const y = CY - (v - value) * pxPer;
    g.beginPath(); g.moveTo(x, y); g.lineTo(x + 10, y); g.stroke();
    if (Math.abs(v / label - Math.round(v / label)) < 1e-6) g.fillText(String(Math.round(v)), x + 14, y + 4);
  }
  g.restore();
  g.fillStyle = '#000'; g.strokeStyle = '#ffd000'; g.lineWidth = 2;
  g.fillRect(x, CY - 14, w, 28); g.strokeRect(x, CY - 14, w, 28);
  g.fillStyle = '#fff'; g.font = 'bold 15px monospace'; g.textAlign = 'center';
  g.fillText(value.toFixed(1), x + w / 2, CY + 5);
  g.font = '12px sans-serif'; g.fillStyle = '#9fb3c8';
  g.fillText(title + ' ' + unit, x + w / 2, top - 6);
  g.textAlign = 'left';
}

function drawVerticalSpeed(vs) {
  const x = W - 28, h = R, clamp = Math.max(-6, Math.min(6, vs));
  g.fillStyle = 'rgba(40,44,52,0.9)';
  g.fillRect(x, CY - h, 22, 2 * h);
  g.strokeStyle = '#ccc'; g.lineWidth = 1;
  for (let v = -6; v <= 6; v += 2) {
    const y = CY - v / 6 * h;
    g.beginPath(); g.moveTo(x, y); g.lineTo(x + 6, y); g.stroke();
  }
  g.strokeStyle = '#6fd36f'; g.lineWidth = 4;
  g.beginPath(); g.moveTo(x + 11, CY); g.lineTo(x + 11, CY - clamp / 6 * h); g.stroke();
  g.fillStyle = '#9fb3c8'; g.font = '11px sans-serif'; g.textAlign = 'center';
  g.fillText('VS', x + 11, CY - h - 6);
  g.fillStyle = '#fff'; g.fillText(vs.toFixed(1), x + 11, CY + h + 14);
  g.textAlign = 'left';
}

function drawHeading(hdg) {
  const y = H - 52, w = 2 * R, x0 = CX - R, pxPer = 4;
  g.save();
  g.fillStyle = 'rgba(40,44,52,0.9)';
  g.fillRect(x0, y, w, 40);
  g.beginPath(); g.rect(x0, y, w, 40); g.clip();
  g.strokeStyle = '#ccc'; g.fillStyle = '#ddd'; g.font = '12px sans-serif'; g.textAlign = 'center';
  const names = { 0: 'N', 90: 'E', 180: 'S', 270: 'W' };
  for (let d = Math.floor((hdg - 45) / 5) * 5; d <= hdg + 45; d += 5) {
    const x = CX + (d - hdg) * pxPer;
    const n = ((d % 360) + 360) % 360;
    g.beginPath(); g.moveTo(x, y); g.lineTo(x, y + (n % 10 === 0 ? 10 : 5)); g.stroke();
    if (n % 30 === 0) g.fillText(names[n] || String(n / 10), x, y + 24);
  }
  g.restore();
  g.fillStyle = '#000'; g.strokeStyle = '#ffd000'; g.lineWidth = 2;
  g.fillRect(CX - 28, y - 26, 56, 22); g.strokeRect(CX - 28, y - 26, 56, 22);
  g.fillStyle = '#fff'; g.font = 'bold 14px monospace'; g.textAlign = 'center';
  g.fillText(hdg.toFixed(0).padStart(3, '0'), CX, y - 10);
  g.textAlign = 'left';
}

function drawPfd(f) {
  g.fillStyle = '#000';
  g.fillRect(0, 0, W, H);
  if (!f) {
    g.fillStyle = '#888'; g.font = '16px sans-serif'; g.textAlign = 'center';
    g.fillText('waiting for the aircraft state', CX, CY); g.textAlign = 'left';
    return;
  }
  drawAttitude(f);
  drawTape(8, f.airspeed_m_s, 2, 10, 'm/s', 'IAS');
  drawTape(W - 110, f.altitude_m, 5, 10, 'm', 'ALT');
  drawVerticalSpeed(f.vertical_speed_m_s);
  drawHeading(f.heading_deg);
}

// ---- the panels -----------------------------------------------------------------------
function rows(table, list, cells) {
  const t = $(table);
  while (t.rows.length > list.length) t.deleteRow(-1);
  list.forEach((item, i) => {
    const row = t.rows[i] || t.insertRow();
    const values = cells(item);
    while (row.cells.length < values.length) row.insertCell();
    values.forEach(([s, cls], j) => {
      if (row.cells[j].textContent !== s) row.cells[j].textContent = s;
      row.cells[j].className = cls || '';
    });
  });
}

function effectorBars(effs) {
  const box = $('effectors');
  if (box.children.length !== effs.length) {
    box.textContent = '';
    for (const e of effs) {
      const d = document.createElement('div');
      d.className = 'eff';
      d.innerHTML = '<span class="name"></span><div class="bar"><div class="fill"></div><div class="tick"></div></div><span class="val"></span>';
      d.querySelector('.name').textContent = e.name;
      d.title = e.name;
      box.appendChild(d);
    }
  }
  effs.forEach((e, i) => {
    const d = box.children[i];
    const span = e.max - e.min || 1;
    const frac = (v) => Math.max(0, Math.min(1, (v - e.min) / span));
    d.className = 'eff' + (e.saturated ? ' sat' : '') + (e.health !== 'healthy' ? ' ' + e.health : '');
    d.dataset.saturated = String(e.saturated);
    d.querySelector('.fill').style.width = (e.value === null ? 0 : 100 * frac(e.value)) + '%';
    const tick = d.querySelector('.tick');
    tick.style.display = e.demand === null ? 'none' : '';
    if (e.demand !== null) tick.style.left = 'calc(' + 100 * frac(e.demand) + '% - 1px)';
    d.querySelector('.val').textContent = fmt(e.value, 1) + ' ' + e.unit;
  });
}

function show(frame) {
  lastFrame = frame;
  const f = frame.flight;
  text('step', frame.step === null ? '-' : String(frame.step));
  text('time-s', fmt(frame.time_s, 3));
  if (f) {
    text('roll-deg', fmt(f.roll_deg, 3));
    text('pitch-deg', fmt(f.pitch_deg, 3));
    text('heading-deg', fmt(f.heading_deg, 3));
    text('airspeed-m-s', fmt(f.airspeed_m_s, 3));
    text('altitude-m', fmt(f.altitude_m, 3));
    text('vertical-speed-m-s', fmt(f.vertical_speed_m_s, 3));
    text('alpha-deg', fmt(f.alpha_deg, 2));
    text('beta-deg', fmt(f.beta_deg, 2));
  }
  text('pilot-mode', frame.page_pilots ? 'keys fly the aircraft' : 'view only: the session has its own pilot');
  $('keymap').hidden = !frame.page_pilots;
  const p = frame.pilot;
  for (const k of ['roll', 'pitch', 'yaw', 'throttle', 'transition']) text('pilot-' + k, p ? fmt(p[k], 3) : '-');
  rows('laws', Object.entries(frame.laws), ([axis, law]) => [[axis], [law.toUpperCase()]]);
  const fails = $('failures');
  const items = frame.failures.length ? frame.failures : ['none'];
  if (fails.textContent !== items.join('')) {
    fails.textContent = '';
    for (const s of items) { const li = document.createElement('li'); li.textContent = s; if (s !== 'none') li.className = 'bad'; fails.appendChild(li); }
  }
  rows('processes', frame.processes, (h) => [
    [h.name],
    [h.state, h.state === 'Running' ? 'ok' : (h.state === 'Error' || h.state === 'Failsafe' ? 'bad' : 'warn')],
    [h.failsafe === 'None' ? '' : 'failsafe ' + h.failsafe, 'bad'],
    [String(h.step)],
    [h.age_s.toFixed(1) + ' s', h.age_s > 1 ? 'bad' : ''],
  ]);
  effectorBars(frame.effectors);
}

function render() {
  drawPfd(lastFrame && lastFrame.flight);
  requestAnimationFrame(render);
}

// ---- the event stream and the keys ----------------------------------------------------
const events = new EventSource('/events');
events.onopen = () => { text('link', 'live'); $('link').className = 'ok'; };
events.onerror = () => { text('link', 'disconnected'); $('link').className = 'bad'; };
events.onmessage = (m) => show(JSON.parse(m.data));

const KEYS = new Set(['ArrowUp', 'ArrowDown', 'ArrowLeft', 'ArrowRight', ' ', 'w', 's', 'a', 'd', 'q', 'e', 'r', 'f', 't', 'g',
  'W', 'S', 'A', 'D', 'Q', 'E', 'R', 'F', 'T', 'G', '0', '1', '2', '3', '4']);
document.addEventListener('keydown', (ev) => {
  if (!lastFrame || !lastFrame.page_pilots) return;
  if (!KEYS.has(ev.key) || ev.ctrlKey || ev.metaKey || ev.altKey) return;
  ev.preventDefault();
  keysSent += 1;
  text('keys-sent', String(keysSent));
  fetch('/key', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ key: ev.key }) })
    .catch(() => {});
});

requestAnimationFrame(render);
