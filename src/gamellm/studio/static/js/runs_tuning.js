// A tuning run in the inspector: every round drawn on the road with Play and the time slider, as
// the tuning page draws it (road.js), picked from the round strip or the rounds' table; the
// round's description, behaviour and flags (what in the tuner's answer does not hold together);
// the parameters over the rounds.

import { api, withQuery } from './api.js';
import { evolutionChart } from './charts.js';
import { clear, h, num, s, setText } from './dom.js';
import { runHash } from './links.js';
import { RoadView } from './road.js';

const motions = new Map(); // `${path}|${stamp}|${round}` -> the round's trajectories

function flagText(flags) {
  return (flags || []).map((f) => f.text).join('\n');
}

export function flagList(flags, id) {
  const list = h('ul', { class: 'flags', id });
  for (const flag of flags || []) {
    list.appendChild(h('li', { class: `flag ${flag.kind}`, 'data-kind': flag.kind, 'data-player': flag.player || '' }, `⚠ ${flag.text}`));
  }
  return list;
}

export function renderTuning(body, v, state) {
  body.appendChild(
    h('p', {}, h('a', { href: runHash('tune', v.path), id: 'open-in-tuner', class: 'button-link' }, 'Open in the tuner'), ' (continues the run, as gamellm tune --resume would)'),
  );
  const history = v.history;
  if (!history.length) {
    body.appendChild(h('p', { class: 'muted' }, 'No round has been played yet.'));
    return;
  }
  const numbers = history.map((r) => r.round);
  if (!numbers.includes(state.round)) state.round = numbers[numbers.length - 1];
  const flagged = history.filter((r) => (r.flags || []).length).length;

  const strip = h('div', { class: 'round-strip', id: 'inspect-round-strip' });
  const title = h('h3', { id: 'inspect-round-title' });
  body.appendChild(h('div', { class: 'round-head' }, title, strip));
  const svg = s('svg', { id: 'inspect-road', class: 'road', viewBox: '0 0 1000 120', role: 'img', 'aria-label': 'the round on the road' });
  const button = h('button', { type: 'button', id: 'inspect-play', class: 'small', disabled: true }, 'Play');
  const slider = h('input', { type: 'range', id: 'inspect-time', min: 0, max: 1000, step: 1, value: 0, disabled: true, 'aria-label': 'time' });
  const clock = h('span', { id: 'inspect-time-label', class: 'mono' }, 't = 0.00 s');
  const wrap = h('div', { class: 'road-wrap' }, svg, h('div', { class: 'road-controls' }, button, slider, clock));
  body.appendChild(wrap);
  const info = h('div', { id: 'inspect-round-info', class: 'round-info' });
  body.appendChild(info);
  let road = null;
  if (v.scene) {
    road = new RoadView(svg, { slider, label: clock, button });
    road.setScene(v.scene);
  } else {
    wrap.hidden = true;
    body.insertBefore(h('p', { class: 'message' }, `The rounds cannot be drawn here: ${v.scene_error || 'no scenario'}`), wrap);
  }

  const rows = history.map((r) => ({
    ...r,
    attrs: {
      'data-round': r.round,
      class: `clickable${r.round === state.round ? ' selected' : ''}${(r.flags || []).length ? ' flagged' : ''}`,
      onclick: () => show(r.round),
    },
  }));
  const columns = [
    { label: 'round', value: (r) => num(r.round) },
    { label: 'solved', value: (r) => (r.solve && r.solve.success ? 'yes' : `no (${(r.solve || {}).status})`) },
    { label: 'expectation', value: (r) => (r.check ? (r.check.ok ? 'met' : 'not met') : '—') },
    { label: 'flags', value: (r) => ((r.flags || []).length ? h('span', { class: 'flag-count', title: flagText(r.flags) }, `⚠ ${r.flags.length}`) : '') },
    { label: 'decision', value: (r) => r.decision || 'waiting' },
    { label: 'feedback', value: (r) => r.feedback || '' },
    { label: 'edited', value: (r) => (r.edit ? r.edit.changes.map((c) => `${c.player}.${c.field}`).join(', ') : '') },
    { label: 'tokens', value: (r) => num(((r.llm || {}).prompt_tokens || 0) + ((r.llm || {}).completion_tokens || 0)) },
  ];
  body.appendChild(h('h3', {}, `Rounds (${history.length})${flagged ? ` · ${flagged} flagged` : ''}`));
  body.appendChild(
    h(
      'div',
      { class: 'table-scroll' },
      h(
        'table',
        { id: 'tuning-history', class: 'grid-table' },
        h('thead', {}, h('tr', {}, columns.map((c) => h('th', {}, c.label)))),
        h('tbody', {}, rows.map((row) => h('tr', row.attrs, columns.map((c) => h('td', {}, c.value(row)))))),
      ),
    ),
  );
  const players = [];
  for (const r of history) for (const p of Object.keys(r.params || {})) if (!players.includes(p)) players.push(p);
  const chart = s('svg', { class: 'evolution', id: 'inspect-evolution' });
  evolutionChart(chart, players, history.map((r) => r.params || {}));
  body.appendChild(h('h3', {}, 'Parameters over rounds (log scale)'));
  body.appendChild(chart);

  function show(number) {
    state.round = number;
    const record = history.find((r) => r.round === number);
    clear(strip);
    for (const r of history) {
      const met = r.check ? r.check.ok : r.solve && r.solve.success;
      const warn = (r.flags || []).length;
      strip.appendChild(
        h(
          'button',
          {
            type: 'button',
            class: `round-chip${met ? ' met' : ''}${warn ? ' flagged' : ''}${r.round === number ? ' current' : ''}`,
            'data-round': r.round,
            title: warn ? flagText(r.flags) : r.summary_text || '',
            onclick: () => show(r.round),
          },
          String(r.round),
          warn ? ' ⚠' : '',
        ),
      );
    }
    for (const row of body.querySelectorAll('#tuning-history tbody tr')) row.classList.toggle('selected', Number(row.dataset.round) === number);
    const solve = record.solve || {};
    const verdict = record.check ? (record.check.ok ? ' · expectation met' : ' · expectation not met') : '';
    setText(title, `Round ${number} of ${history.length} · ${solve.success ? 'solved' : `not solved (${solve.status})`}${verdict}`);
    clear(info);
    if ((record.flags || []).length) info.appendChild(flagList(record.flags, 'inspect-flags'));
    info.appendChild(
      h(
        'div',
        { class: 'two-cols' },
        h('div', {}, h('h4', {}, 'Stage 1: motion description'), h('div', { class: 'text-block' }, record.description || 'The baseline tuner writes no description.')),
        h('div', {}, h('h4', {}, 'Behaviour'), h('div', { class: 'text-block' }, record.summary_text || '—')),
      ),
    );
    if (road) draw(number);
  }

  async function draw(number) {
    const key = `${v.path}|${v.stamp}|${number}`;
    let motion = motions.get(key);
    if (!motion) {
      try {
        motion = await api(withQuery('/api/run/round', { path: v.path, number }));
      } catch (error) {
        setText(title, `${title.textContent} · its trajectories cannot be read (${error.message})`);
        return;
      }
      motions.set(key, motion);
    }
    if (state.round !== number || !svg.isConnected) return;
    road.setMotion(motion);
    svg.dataset.round = String(number);
  }

  show(state.round);
}
