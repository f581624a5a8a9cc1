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
  selected = id;
  renderSeatMap();
  renderSeatDetail();
  $('seat-section').hidden = false;
}

// The selected seat from the live view, so it follows the stream as the seat map does.
function renderSeatDetail() {
  if (!selected) return;
  const box = $('seat-detail');
  $('seat-h').textContent = `Seat ${selected}`;
  box.replaceChildren();
  const s = view.seats.find((seat) => seat.seat === selected);
  if (!s) { box.append(el('p', { class: 'error' }, 'not in the seat map')); return; }
  const dl = el('dl', { 'data-detail': s.seat, 'data-mode': s.mode });
  const add = (k, v) => dl.append(el('dt', {}, k), el('dd', {}, v == null || v === '' ? '–' : String(v)));
  add('Mode', s.mode); add('State', (STATES[s.state] || [])[1] || s.state);
  add('Lockout compliant', s.compliant ? 'yes' : 'no'); add('Occupied', s.occupied ? 'yes' : 'no');
  add('Passenger', s.passenger); add('Assigned passenger', s.assigned_passenger);
  add('Faults', (s.faults || []).join(', ')); add('Latched faults', (s.latched_faults || []).join(', '));
  add('Drifting', s.drifting ? 'yes' : 'no');
  add('Seat cabin pressure', s.cabin_pressure_kpa != null ? `${fmt(s.cabin_pressure_kpa, 2)} kPa` : null);
  if (s.last_command) add('Last command', `${s.last_command.kind}${s.last_command.ok === undefined ? ' (no result yet)' : s.last_command.ok ? ' ok' : ' failed: ' + s.last_command.message}`);
  box.append(dl);
  if (s.pressure_map) box.append(renderHeatMap(s.pressure_map));
  $('maint-form').hidden = ROLE_RANK[me.role] < 2;
}

function renderHeatMap(m) {
  const canvas = el('canvas', { id: 'heatmap', width: m.cols * 12, height: m.rows * 12, role: 'img',
    'aria-label': `pressure map ${m.rows} by ${m.cols}, max ${fmt(m.max_kpa, 1)} kPa` });
  const g = canvas.getContext('2d');
  m.kpa.forEach((v, i) => { g.fillStyle = heatColour(v, m.max_kpa); g.fillRect((i % m.cols) * 12, Math.floor(i / m.cols) * 12, 12, 12); });
  return canvas;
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
  events = new EventSource('/api/events');
  events.addEventListener('cabin', (e) => { view = JSON.parse(e.data); render(); });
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
