// The cabin panel: the seat map, the lockout, the alarms, the cabin pressure and one seat,
// kept live by the server's event stream (/api/events). Plain ES modules, no build step.
import { get, post, login, setCsrf } from './api.js';

const $ = (id) => document.getElementById(id);
const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v; else if (k.startsWith('data-') || k.startsWith('aria-')
      || k === 'role' || k === 'title' || k === 'type') e.setAttribute(k, v); else e[k] = v;
  }
  for (const c of children) if (c != null) e.append(c);
  return e;
};

// Marks beside colour: each state has a symbol and a word.
const STATES = {
  ok: ['✓', 'complies / ok'], pending: ['…', 'lockout not acknowledged yet'],
  fault: ['!', 'fault'], silent: ['∅', 'silent: no status'], drifting: ['~', 'cabin-pressure sensor drifting'],
  unheard: ['?', 'never heard'], unknown: ['–', 'not known to the hub'],
};
const ROLE_RANK = { viewer: 0, crew: 1, maintenance: 2 };

let me = null;
let view = null;
let trend = [];
let selected = null;
let live = null;  // the selected seat's own readings (pressure map, comfort), from the stream
let events = null;

function fmt(n, digits = 1) { return typeof n === 'number' ? n.toFixed(digits) : '–'; }
function ago(ms) { return ms > 0 ? `${(ms / 1000).toFixed(1)} s` : '0 s'; }

function renderSummary() {
  const lo = view.lockout || {};
  const parts = [`Phase ${view.phase}`];
  if (lo.active) {
    parts.push(`LOCKOUT ON (${lo.reason}), ${lo.compliant}/${lo.seats} comply, longest pending ${ago(lo.longest_pending_ms)}`);
  } else {
    parts.push('lockout off');
  }
  $('summary').textContent = parts.join(' · ');
  $('summary').dataset.phase = view.phase;
  $('summary').dataset.lockout = lo.active ? 'on' : 'off';
  const hubError = $('hub-error');
  hubError.hidden = view.hub.reachable;
  hubError.textContent = view.hub.reachable ? '' : `Hub not answering: ${view.hub.error}`;
}

function seatLabel(s) {
  const [mark, word] = STATES[s.state] || ['', s.state];
  const extra = [];
  if (s.occupied) extra.push('occupied');
  if (s.passenger) extra.push(`passenger ${s.passenger}`);
  if ((s.faults || []).length) extra.push(`faults ${s.faults.join(', ')}`);
  return { mark, text: `Seat ${s.seat}, mode ${s.mode}, ${word}${extra.length ? ', ' + extra.join(', ') : ''}` };
}

function renderSeatMap() {
  const map = $('seatmap');
  const focused = document.activeElement?.dataset?.seat;
  const bySeat = new Map(view.seats.map((s) => [s.seat, s]));
  map.replaceChildren();
  for (const row of view.layout.rows) {
    const line = el('div', { class: 'row', role: 'group', 'aria-label': `Row ${row}` },
      el('span', { class: 'rowno' }, String(row)));
    view.layout.groups.forEach((group, gi) => {
      if (gi > 0) line.append(el('span', { class: 'aisle', 'aria-hidden': 'true' }));
      for (const letter of group) {
        const s = bySeat.get(`${row}${letter}`);
        if (!s) { line.append(el('span', { class: 'gap' })); continue; }
        const { mark, text } = seatLabel(s);
        const b = el('button', {
          class: 'seat', type: 'button', 'data-seat': s.seat, 'data-mode': s.mode,
          'data-state': s.state, 'aria-label': text, title: text,
          'aria-pressed': String(selected === s.seat),
        }, s.seat, el('span', { class: 'mode' }, s.mode), el('span', { class: 'mark' },
          mark + (s.occupied ? ' ●' : '') + (s.drifting && s.state !== 'drifting' ? ' ~' : '')));
        b.addEventListener('click', () => selectSeat(s.seat));
        line.append(b);
      }
    });
    map.append(line);
  }
  if (focused) map.querySelector(`[data-seat="${focused}"]`)?.focus();
}

function renderLegend() {
  const legend = $('legend');
  if (legend.childElementCount) return;
  for (const [state, [mark, word]] of Object.entries(STATES)) {
    legend.append(el('li', {}, el('span', { class: 'seat', 'data-state': state, 'aria-hidden': 'true' }, mark), ` ${word}`));
  }
  legend.append(el('li', {}, '● occupied'));
}

function renderAlarms() {
  const list = $('alarms');
  list.replaceChildren();
  if (!view.alarms.length) list.append(el('li', {}, 'No alarms.'));
  for (const a of view.alarms) {
    const li = el('li', { 'data-alarm': a.id, class: a.active ? 'alarm-active' : '' },
      el('span', { class: 'badge' }, a.active ? 'ACTIVE' : 'cleared'),
      `${new Date(a.raised_ms).toISOString().slice(11, 19)}Z ${a.text}`,
      a.acknowledged ? el('span', { class: 'badge' }, `ack by ${a.acknowledged_by}`) : null);
    if (!a.acknowledged && ROLE_RANK[me.role] >= 1) {
      const b = el('button', { type: 'button' }, 'Acknowledge');
      b.addEventListener('click', async () => {
        const r = await post(`/api/alarms/${encodeURIComponent(a.id)}/ack`, {});
        showResult(r);
      });
      li.append(b);
    }
    list.append(li);
  }
}

function renderPressure() {
  const c = view.cabin || {};
  const dl = $('pressure');
  dl.replaceChildren();
  const rows = c.pressure_valid
    ? [['Pressure', `${fmt(c.pressure_kpa, 2)} kPa`], ['Cabin altitude', `${fmt(c.altitude_ft, 0)} ft`],
       ['Climb rate', `${c.climb_fpm >= 0 ? '+' : ''}${fmt(c.climb_fpm, 0)} ft/min`], ['Seats used', c.seats_used]]
    : [['Pressure', 'no estimate']];
  if (c.depressurized) rows.push(['Depressurized', c.depressurization_cause || 'yes']);
  for (const [k, v] of rows) dl.append(el('dt', {}, k), el('dd', {}, String(v)));
  renderTrend();
}

function renderTrend() {
  const svg = $('trend');
  const ns = 'http://www.w3.org/2000/svg';
  svg.replaceChildren();
  const now = Date.now();
  const pts = trend.filter((p) => now - p[0] <= 30 * 60 * 1000);
  const alts = pts.map((p) => p[2]);
  const lo = Math.min(...alts, 0), hi = Math.max(...alts, 8000);
  const x = (t) => 30 + ((t - (now - 30 * 60 * 1000)) / (30 * 60 * 1000)) * 265;
  const y = (a) => 110 - ((a - lo) / (hi - lo || 1)) * 100;
  const text = (tx, ty, s) => { const t = document.createElementNS(ns, 'text'); t.setAttribute('x', tx); t.setAttribute('y', ty); t.textContent = s; svg.append(t); };
  text(0, 12, `${Math.round(hi)} ft`); text(0, 112, `${Math.round(lo)} ft`);
  text(30, 119, '−30 min'); text(270, 119, 'now');
  if (pts.length > 1) {
    const path = document.createElementNS(ns, 'polyline');
    path.setAttribute('class', 'line');
    path.setAttribute('points', pts.map((p) => `${x(p[0]).toFixed(1)},${y(p[2]).toFixed(1)}`).join(' '));
    svg.append(path);
  }
}

function heatColour(v, max) {
  const f = Math.max(0, Math.min(1, v / (max || 1)));
  return `rgb(${Math.round(255 * f)},${Math.round(80 + 100 * (1 - Math.abs(f - 0.5) * 2))},${Math.round(255 * (1 - f))})`;
}

function selectSeat(id) {
  if (selected !== id) live = null;
  selected = id;
  renderSeatMap();
  renderSeatDetail();
  $('seat-section').hidden = false;
  startEvents();  // the stream now carries this seat's own readings too
}

// The selected seat from the live view, so it follows the stream as the seat map does, with its
// own readings (pressure map, BRD%, air-springs) when the panel reads the cabin network.
function renderSeatDetail() {
  if (!selected) return;
  const box = $('seat-detail');
  $('seat-h').textContent = `Seat ${selected}`;
  box.replaceChildren();
  const hubSeat = view.seats.find((seat) => seat.seat === selected);
  if (!hubSeat) { box.append(el('p', { class: 'error' }, 'not in the seat map')); return; }
  const s = { ...hubSeat, ...(live && live.seat === selected ? live : {}) };
  const dl = el('dl', { 'data-detail': s.seat, 'data-mode': s.mode });
  const add = (k, v) => dl.append(el('dt', {}, k), el('dd', {}, v == null || v === '' ? '–' : String(v)));
  add('Mode', s.mode); add('State', (STATES[s.state] || [])[1] || s.state);
  add('Lockout compliant', s.compliant ? 'yes' : 'no'); add('Occupied', s.occupied ? 'yes' : 'no');
  add('Passenger', s.passenger); add('Assigned passenger', s.assigned_passenger);
  add('Faults', (s.faults || []).join(', ')); add('Latched faults', (s.latched_faults || []).join(', '));
  add('Drifting', s.drifting ? 'yes' : 'no');
  add('Seat cabin pressure', s.cabin_pressure_kpa != null ? `${fmt(s.cabin_pressure_kpa, 2)} kPa` : null);
  if (s.last_command) add('Last command', `${s.last_command.kind}${s.last_command.ok === undefined ? ' (no result yet)' : s.last_command.ok ? ' ok' : ' failed: ' + s.last_command.message}`);
  const c = s.comfort;
  if (c) {
    add('BRD%', `${fmt(c.brd_pct, 1)} %`);
    add('Peak contact pressure', `${fmt(c.peak_kpa, 1)} kPa`);
    add('Contact area', `${fmt(c.contact_area_m2 * 1e4, 0)} cm²`);
    add('Load share A1…A5', Object.entries(c.region_share).map(([r, f]) => `${r} ${fmt(f * 100, 0)} %`).join(', '));
    add('Air-springs (gauge)', `lower ${fmt(c.air_spring_kpa.lower, 2)} kPa, upper ${fmt(c.air_spring_kpa.upper, 2)} kPa`);
    add('Learned this flight', `lower ${fmt(c.learned_air_spring_kpa.lower, 2)} kPa, upper ${fmt(c.learned_air_spring_kpa.upper, 2)} kPa`);
  }
  if (s.pressure_map) add('Pressure map', `${s.pressure_map.rows} × ${s.pressure_map.cols}, ${ago(s.pressure_map.age_ms)} old`);
  box.append(dl);
  if (s.pressure_map) box.append(renderHeatMap(s.pressure_map));
  else box.append(el('p', { id: 'no-map' }, 'No pressure map from this seat (the panel reads none, or the seat sends none).'));
  $('maint-form').hidden = ROLE_RANK[me.role] < 2;
}

// The map as the passenger's back: row 0 (lumbar end) at the bottom, the passenger's left on the
// left; the backrest regions outlined and named; a colour scale in kPa on the right.
const CELL = 24;
const SCALE_W = 64;
function renderHeatMap(m) {
  const w = m.cols * CELL, h = m.rows * CELL;
  const max = Math.max(m.max_kpa, 1);
  const canvas = el('canvas', { id: 'heatmap', width: w + SCALE_W, height: h + 2, role: 'img',
    'data-max-kpa': String(m.max_kpa),
    'aria-label': `pressure map ${m.rows} by ${m.cols}, max ${fmt(m.max_kpa, 1)} kPa` });
  const g = canvas.getContext('2d');
  const x = (col) => col * CELL, y = (row) => (m.rows - 1 - row) * CELL + 1;
  m.kpa.forEach((v, i) => { g.fillStyle = heatColour(v, max); g.fillRect(x(i % m.cols), y(Math.floor(i / m.cols)), CELL, CELL); });
  if (m.regions) {
    const at = (r, c) => (r < 0 || c < 0 || r >= m.rows || c >= m.cols ? null : m.regions[r * m.cols + c]);
    g.strokeStyle = '#fff'; g.lineWidth = 2; g.beginPath();
    for (let r = 0; r < m.rows; r++) {
      for (let c = 0; c < m.cols; c++) {
        if (at(r, c) !== at(r, c + 1) && c + 1 < m.cols) { g.moveTo(x(c + 1), y(r)); g.lineTo(x(c + 1), y(r) + CELL); }
        if (at(r, c) !== at(r + 1, c) && r + 1 < m.rows) { g.moveTo(x(c), y(r)); g.lineTo(x(c) + CELL, y(r)); }
      }
    }
    g.stroke();
    const centres = {};
    m.regions.forEach((name, i) => {
      if (!name) return;
      const p = centres[name] || (centres[name] = [0, 0, 0]);
      p[0] += x(i % m.cols) + CELL / 2; p[1] += y(Math.floor(i / m.cols)) + CELL / 2; p[2] += 1;
    });
    g.font = 'bold 11px system-ui, sans-serif'; g.textAlign = 'center'; g.textBaseline = 'middle';
    for (const [name, [sx, sy, n]] of Object.entries(centres)) {
      g.fillStyle = 'rgba(255,255,255,0.85)'; g.fillRect(sx / n - 11, sy / n - 7, 22, 14);
      g.fillStyle = '#111'; g.fillText(name, sx / n, sy / n);
    }
  }
  const bx = w + 8, bw = 14;
  for (let py = 0; py < h; py++) { g.fillStyle = heatColour(max * (1 - py / (h - 1)), max); g.fillRect(bx, py + 1, bw, 1); }
  g.fillStyle = '#111'; g.font = '11px system-ui, sans-serif'; g.textAlign = 'left';
  g.textBaseline = 'top'; g.fillText(`${fmt(max, 1)}`, bx + bw + 3, 1);
  g.textBaseline = 'middle'; g.fillText(`${fmt(max / 2, 1)}`, bx + bw + 3, h / 2 + 1);
  g.textBaseline = 'bottom'; g.fillText('0', bx + bw + 3, h + 1);
  g.fillText('kPa', bx + bw + 3, h - 14);
  const figure = el('figure', { class: 'heatmap' }, canvas,
    el('figcaption', {}, `Contact pressure, kPa (scale 0–${fmt(max, 1)}). Top: upper back (A1); bottom: lumbar (A5); A2 and A3 the sides, A4 mid back; seen from the front, passenger's left on the left.`));
  return figure;
}

function showResult(r) {
  const out = $('action-result');
  out.textContent = r.status === 200 ? 'Done.' : `Refused (${r.status}): ${r.data.message || r.data.error}`;
  out.className = r.status === 200 ? '' : 'error';
}

function render() {
  renderSummary(); renderSeatMap(); renderLegend(); renderAlarms(); renderPressure(); renderSeatDetail();
}

function startEvents() {
  if (events) events.close();
  events = new EventSource(selected ? `/api/events?seat=${encodeURIComponent(selected)}` : '/api/events');
  events.addEventListener('cabin', (e) => { view = JSON.parse(e.data); render(); });
  events.addEventListener('seat', (e) => {
    live = JSON.parse(e.data);
    if (live.seat === selected) renderSeatDetail();
  });
  events.addEventListener('trend', (e) => { trend.push(JSON.parse(e.data)); renderTrend(); });
  events.onerror = async () => {
    const r = await get('/api/session');
    if (r.status === 401) { events.close(); showLogin(); }
  };
}

async function showPanel() {
  const r = await get('/api/cabin');
  if (r.status !== 200) return showLogin();
  view = r.data; trend = view.trend || []; me = view.you;
  $('login-view').hidden = true; $('panel-view').hidden = false;
  $('who').textContent = `${me.user} (${me.role})`;
  $('crew-section').hidden = ROLE_RANK[me.role] < 1;
  render();
  startEvents();
}

function showLogin() {
  $('panel-view').hidden = true; $('login-view').hidden = false;
  $('login-user').focus();
}

function wire() {
  $('login-form').addEventListener('submit', async (e) => {
    e.preventDefault();
    const r = await login($('login-user').value, $('login-password').value);
    $('login-password').value = '';
    if (r.status === 200) { $('login-error').textContent = ''; showPanel(); }
    else $('login-error').textContent = r.data.message || 'Login failed';
  });
  $('logout').addEventListener('click', async () => { await post('/logout', {}); if (events) events.close(); showLogin(); });
  $('phase-form').addEventListener('submit', async (e) => {
    e.preventDefault(); showResult(await post('/api/phase', { phase: $('phase-select').value }));
  });
  $('lockout-form').addEventListener('submit', async (e) => {
    e.preventDefault(); showResult(await post('/api/lockout', { on: true, reason: $('lockout-reason').value }));
  });
  $('lockout-off').addEventListener('click', async () => showResult(await post('/api/lockout', { on: false })));
  $('maint-form').addEventListener('submit', async (e) => {
    e.preventDefault();
    showResult(await post(`/api/seats/${selected}/maintain`, { kind: $('maint-kind').value }));
  });
  $('reset-faults').addEventListener('click', async () => showResult(await post(`/api/seats/${selected}/reset`, {})));
  $('history-form').addEventListener('submit', async (e) => {
    e.preventDefault();
    const q = new URLSearchParams();
    if ($('hist-seat').value) q.set('seat', $('hist-seat').value.toUpperCase());
    if ($('hist-kind').value) q.set('kind', $('hist-kind').value);
    if ($('hist-since').value) q.set('since', $('hist-since').value);
    const r = await get(`/api/maintenance/history?${q}`);
    table(r, 'records', ['seat', 'kind', 'started_ms', 'passed', 'duration_ms', 'record_id', 'summary']);
  });
  $('due-button').addEventListener('click', async () => {
    const r = await get(`/api/maintenance/due?older_than=${encodeURIComponent($('due-age').value)}`);
    table(r, 'due', ['seat', 'kind', 'last_passed_ms']);
  });
}

function table(r, key, cols) {
  const out = $('maint-result');
  out.replaceChildren();
  if (r.status !== 200) { out.append(el('p', { class: 'error' }, r.data.message || `error ${r.status}`)); return; }
  const t = el('table', {}, el('tr', {}, ...cols.map((c) => el('th', { scope: 'col' }, c))));
  for (const row of r.data[key]) {
    t.append(el('tr', {}, ...cols.map((c) => {
      let v = row[c];
      if (c.endsWith('_ms') && c !== 'duration_ms') v = v == null ? 'never' : new Date(v).toISOString().slice(0, 19) + 'Z';
      if (c === 'passed') v = v ? 'yes' : 'no';
      const td = el('td', {}, String(v ?? ''));
      if (c === 'summary' && row.details) td.title = JSON.stringify(row.details);
      return td;
    })));
  }
  out.append(t);
}

wire();
get('/api/session').then((r) => { if (r.status === 200) { setCsrf(r.data.csrf); showPanel(); } else showLogin(); });
