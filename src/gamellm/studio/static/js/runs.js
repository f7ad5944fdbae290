// The run inspector: the run folders under --runs, one run's summary table with intervals and
// paired comparisons, its episodes and plots, and every logged LLM decision: scene, options,
// the designed score table as a heatmap with the chosen joint action, the raw answer, the cost.
// A run still being written is followed (long poll on its files) and redrawn as it grows.

import { api, ApiError, withQuery } from './api.js';
import { evolutionChart, heatmap } from './charts.js';
import { clear, h, num, pct, setText, show } from './dom.js';
import { runHash } from './links.js';

const state = { path: null, view: null, episode: null, decisions: [], decision: null, watch: 0 };

function el(id) {
  return document.getElementById(id);
}

function fileUrl(path, name) {
  return withQuery('/api/run/file', { path, name });
}

function message(node, error) {
  node.appendChild(h('p', { class: 'message', role: 'alert' }, error instanceof ApiError ? error.message : String(error)));
}

// ---------------------------------------------------------------- the list

export async function showList() {
  state.path = null;
  state.watch += 1;
  show(el('runs-list'), true);
  show(el('run-detail'), false);
  const body = clear(el('runs-table').querySelector('tbody'));
  let data;
  try {
    data = await api('/api/runs');
  } catch (error) {
    message(body, error);
    return;
  }
  setText(el('runs-root'), data.root);
  show(el('runs-empty'), data.runs.length === 0);
  for (const run of data.runs) {
    const episodes = run.episodes_planned ? `${run.episodes}/${run.episodes_planned}` : `${run.episodes} ${run.episodes_label === 'rounds' ? 'rounds' : ''}`;
    body.appendChild(
      h(
        'tr',
        { 'data-path': run.path, class: `status-${run.status}` },
        h('td', {}, h('a', { href: runHash('runs', run.path) }, run.path)),
        h('td', {}, run.kind === 'tuning' ? `tune ${run.scenario || ''}` : run.task || run.kind),
        h('td', {}, (run.planners || []).join(', ')),
        h('td', {}, episodes),
        h('td', {}, run.model || '—'),
        h('td', {}, run.created ? run.created.replace('T', ' ').replace('Z', ' UTC') : '—'),
        h('td', { title: run.message || '' }, run.status || '—'),
      ),
    );
  }
}

// ---------------------------------------------------------------- one run

export async function showRun(path) {
  const fresh = state.path !== path;
  state.path = path;
  if (fresh) {
    state.episode = null;
    state.decision = null;
    state.decisions = [];
  }
  show(el('runs-list'), false);
  show(el('run-detail'), true);
  const token = ++state.watch;
  try {
    state.view = await api(withQuery('/api/run', { path }));
  } catch (error) {
    setText(el('run-title'), path);
    setText(el('run-meta'), '');
    message(clear(el('run-body')), error);
    return;
  }
  render();
  watch(path, token);
}

async function watch(path, token) {
  // Follow the run's files while this run is on screen; redraw when they change.
  while (state.watch === token && state.path === path) {
    let answer;
    try {
      answer = await api(withQuery('/api/run/wait', { path, stamp: state.view.stamp, wait: 10 }));
    } catch (error) {
      return;
    }
    if (state.watch !== token || state.path !== path) return;
    if (answer.changed) {
      try {
        state.view = await api(withQuery('/api/run', { path }));
      } catch (error) {
        return;
      }
      render();
      if (state.episode) await loadDecisions(state.episode, false);
    }
  }
}

function render() {
  const v = state.view;
  setText(el('run-title'), v.path);
  const when = v.created ? v.created.replace('T', ' ').replace('Z', ' UTC') : '';
  const model = v.model ? ` · model ${v.model}` : '';
  const what = v.kind === 'tuning' ? `tuning ${v.scenario} with ${v.planners.join(', ')}` : `${v.task}: ${v.planners.join(', ')}`;
  setText(el('run-meta'), `${what}${model} · ${when} · ${v.status}${v.message ? ` (${v.message})` : ''}`);
  const body = clear(el('run-body'));
  if (v.kind === 'tuning') renderTuning(body, v);
  else renderEpisodes(body, v);
}

function table(rows, columns, { id, className = 'grid-table' } = {}) {
  return h(
    'table',
    { id, class: className },
    h('thead', {}, h('tr', {}, columns.map((c) => h('th', {}, c.label)))),
    h('tbody', {}, rows.map((row) => h('tr', row.attrs || {}, columns.map((c) => h('td', {}, c.value(row)))))),
  );
}

function isInterval(value) {
  return Array.isArray(value) && value.length === 2 && value.every((x) => typeof x === 'number');
}

function formatCell(key, value) {
  if (value === null || value === undefined) return '—';
  if (isInterval(value)) {
    const rate = /ci95$/.test(key) && value.every((x) => x >= 0 && x <= 1);
    return rate ? `[${(100 * value[0]).toFixed(1)}, ${(100 * value[1]).toFixed(1)}] %` : `[${num(value[0])}, ${num(value[1])}]`;
  }
  if (typeof value === 'number' && /rate$/.test(key)) return pct(value);
  if (typeof value === 'object') return JSON.stringify(value);
  return num(value);
}

function summaryTable(summaries) {
  const keys = [];
  for (const row of summaries) for (const key of Object.keys(row)) if (key !== 'llm' && !keys.includes(key)) keys.push(key);
  const columns = keys.map((key) => ({ label: key.replace(/_/g, ' '), value: (row) => formatCell(key, row[key]) }));
  columns.push({ label: 'LLM calls', value: (row) => num((row.llm || {}).calls) });
  columns.push({ label: 'tokens', value: (row) => num(((row.llm || {}).prompt_tokens || 0) + ((row.llm || {}).completion_tokens || 0)) });
  return table(summaries, columns, { id: 'summary-table' });
}

function renderEpisodes(body, v) {
  if (v.summaries) {
    body.appendChild(h('h3', {}, 'Summary (95 % intervals)'));
    body.appendChild(summaryTable(v.summaries));
  }
  if (v.paired && v.paired.length) {
    body.appendChild(h('h3', {}, 'Paired comparisons (same seeds)'));
    const keys = Object.keys(v.paired[0]);
    body.appendChild(table(v.paired, keys.map((key) => ({ label: key.replace(/_/g, ' '), value: (row) => formatCell(key, row[key]) })), { id: 'paired-table' }));
  }
  if (!v.summaries || v.status === 'running') {
    body.appendChild(h('h3', {}, v.summaries ? 'Episodes so far' : 'Episodes so far (the run is still being written)'));
    body.appendChild(
      table(
        v.live,
        [
          { label: 'planner', value: (r) => r.planner },
          { label: 'episodes', value: (r) => num(r.episodes) },
          { label: 'outcomes', value: (r) => Object.entries(r.outcomes).map(([k, n]) => `${k} ${n}`).join(', ') },
          { label: 'LLM calls', value: (r) => num(r.llm.calls || 0) },
        ],
        { id: 'live-table' },
      ),
    );
  }
  for (const plot of v.plots) body.appendChild(h('img', { class: 'run-plot', src: fileUrl(v.path, plot), alt: plot }));
  body.appendChild(h('h3', {}, `Episodes (${v.episodes_list.length})`));
  const rows = v.episodes_list.map((e) => ({
    ...e,
    attrs: {
      'data-planner': e.planner,
      'data-episode': e.episode,
      class: state.episode && state.episode.planner === e.planner && state.episode.episode === e.episode ? 'selected clickable' : 'clickable',
      onclick: () => selectEpisode(e),
    },
  }));
  body.appendChild(
    h(
      'div',
      { class: 'table-scroll tall' },
      table(
        rows,
        [
          { label: 'planner', value: (e) => e.planner },
          { label: 'episode', value: (e) => num(e.episode) },
          { label: 'seed', value: (e) => num(e.seed) },
          { label: 'outcome', value: (e) => e.outcome },
          { label: 'decisions', value: (e) => num(e.decisions) },
          { label: 'logged', value: (e) => (e.logged_decisions ? num(e.logged_decisions) : '—') },
          { label: 'tokens', value: (e) => num(((e.llm || {}).prompt_tokens || 0) + ((e.llm || {}).completion_tokens || 0)) },
          { label: 'message', value: (e) => e.message || '' },
        ],
        { id: 'episodes-table' },
      ),
    ),
  );
  body.appendChild(h('div', { id: 'episode-detail' }));
  if (state.episode) renderEpisode();
}

function selectEpisode(e) {
  state.episode = { planner: e.planner, episode: e.episode };
  state.decision = null;
  for (const row of document.querySelectorAll('#episodes-table tbody tr')) {
    row.classList.toggle('selected', row.dataset.planner === e.planner && Number(row.dataset.episode) === e.episode);
  }
  loadDecisions(state.episode, true);
}

async function loadDecisions(which, pickFirst) {
  try {
    const data = await api(withQuery('/api/run/decisions', { path: state.path, planner: which.planner, episode: which.episode }));
    state.decisions = data.decisions;
  } catch (error) {
    state.decisions = [];
  }
  if (pickFirst && state.decisions.length) state.decision = 0;
  renderEpisode();
}

function renderEpisode() {
  const node = document.getElementById('episode-detail');
  if (!node || !state.episode) return;
  clear(node);
  const { planner, episode } = state.episode;
  const record = state.view.episodes_list.find((e) => e.planner === planner && e.episode === episode);
  node.appendChild(h('h3', {}, `${planner}, episode ${episode}${record ? `: ${record.outcome}` : ''}`));
  if (record && record.plot) node.appendChild(h('img', { class: 'episode-plot', src: fileUrl(state.path, record.plot), alt: record.plot }));
  if (!state.decisions.length) {
    node.appendChild(h('p', { class: 'muted' }, 'No logged decisions (only the LLM planners log theirs).'));
    return;
  }
  const list = h('div', { class: 'decision-list', id: 'decision-list' });
  state.decisions.forEach((d, i) => {
    const chosen = d.chosen ? Object.values(d.chosen).join(' / ') : d.error ? 'error' : '—';
    list.appendChild(
      h(
        'button',
        {
          type: 'button',
          class: `decision${i === state.decision ? ' current' : ''}${d.error ? ' failed' : ''}`,
          'data-decision': d.decision,
          onclick: () => {
            state.decision = i;
            renderEpisode();
          },
        },
        `#${d.decision}: ${chosen}`,
      ),
    );
  });
  node.appendChild(list);
  if (state.decision !== null && state.decisions[state.decision]) node.appendChild(decisionView(state.decisions[state.decision]));
}

function sameTables(tables) {
  const values = Object.values(tables).map((t) => JSON.stringify(t));
  return values.every((v) => v === values[0]);
}

function slices(players, options, table, chosenIndex) {
  // 2-D slices of an N-player table: rows player 0, columns player 1, one slice per choice of
  // the others (the chosen one first).
  const [p0, p1, ...rest] = players;
  const out = [];
  const walk = (node, fixed, depth) => {
    if (depth === rest.length) {
      out.push({ fixed, matrix: node });
      return;
    }
    options[rest[depth]].forEach((label, i) => walk(node.map((row) => row.map((cell) => cell[i])), [...fixed, [rest[depth], i]], depth + 1));
  };
  walk(table, [], 0);
  const isChosen = (slice) => slice.fixed.every(([p, i]) => chosenIndex && chosenIndex[p] === i);
  out.sort((a, b) => Number(isChosen(b)) - Number(isChosen(a)));
  return out.slice(0, 12).map((slice) => ({ ...slice, chosen: isChosen(slice), p0, p1 }));
}

function decisionView(d) {
  const box = h('div', { class: 'decision-detail', id: 'decision-detail', 'data-decision': d.decision });
  const players = Object.keys(d.options || {});
  const cost = d.llm || {};
  box.appendChild(
    h(
      'p',
      { class: 'muted', id: 'decision-cost' },
      `decision ${d.decision} · ${num(cost.calls)} call(s), ${num(cost.prompt_tokens)} prompt + ${num(cost.completion_tokens)} answer tokens, ` +
        `model latency ${num(cost.latency_s)} s, decision ${num(d.seconds)} s${cost.cached ? ` · ${cost.cached} from the cache` : ''}` +
        `${d.tied_cells !== undefined ? ` · ${d.tied_cells} tied cells` : ''}`,
    ),
  );
  if (d.error) box.appendChild(h('p', { class: 'message' }, `This decision failed: ${d.error}`));
  const left = h('div', { class: 'decision-text' });
  const right = h('div', { class: 'decision-table' });
  box.appendChild(h('div', { class: 'decision-grid' }, left, right));
  left.appendChild(h('h4', {}, 'Scene'));
  left.appendChild(h('pre', { class: 'scene', id: 'scene-text' }, d.scene || ''));
  if (d.objective) {
    left.appendChild(h('h4', {}, 'Objective'));
    left.appendChild(h('p', { class: 'objective' }, d.objective));
  }
  left.appendChild(h('h4', {}, 'Options as shown'));
  const optionTables = h('div', { class: 'options' });
  for (const player of players) {
    const chosen = d.chosen ? d.chosen[player] : null;
    optionTables.appendChild(
      h(
        'div',
        {},
        h('strong', {}, player),
        h('ol', { type: 'A' }, d.options[player].map((label) => h('li', { class: label === chosen ? 'chosen-label' : null }, label, label === chosen ? ' ← chosen' : ''))),
      ),
    );
  }
  left.appendChild(optionTables);
  if (d.table && players.length >= 2) {
    right.appendChild(h('h4', {}, 'Designed scores (the chosen joint action outlined)'));
    const maps = h('div', { class: 'heatmaps', id: 'heatmaps' });
    const owners = sameTables(d.table) ? [[null, Object.values(d.table)[0]]] : Object.entries(d.table);
    // the table's rows and columns are the options pruning kept, when it ran
    const axes = d.kept || d.options;
    for (const [owner, nested] of owners) {
      for (const slice of slices(players, axes, nested, d.chosen_index)) {
        const where = slice.fixed.map(([p, i]) => `${p} = ${axes[p][i]}`).join(', ');
        const title = `${owner ? `${owner}'s score` : 'Team score'}${where ? ` (${where})` : ''}`;
        const ci = d.chosen_index || {};
        const chosen = slice.chosen && ci[slice.p0] !== undefined && ci[slice.p1] !== undefined ? { row: ci[slice.p0], col: ci[slice.p1] } : null;
        maps.appendChild(heatmap({ title, rowPlayer: slice.p0, colPlayer: slice.p1, rows: axes[slice.p0], cols: axes[slice.p1], matrix: slice.matrix, chosen }));
      }
    }
    right.appendChild(maps);
  }
  right.appendChild(h('h4', {}, `The model's answer${(d.answers || []).length === 1 ? '' : 's'} (raw text)`));
  for (const answer of d.answers || []) right.appendChild(h('pre', { class: 'answer' }, answer));
  return box;
}

// ---------------------------------------------------------------- a tuning run

function renderTuning(body, v) {
  body.appendChild(
    h('p', {}, h('a', { href: runHash('tune', v.path), id: 'open-in-tuner', class: 'button-link' }, 'Open in the tuner'), ' (continues the run, as gamellm tune --resume would)'),
  );
  const rows = v.history.map((r) => ({ ...r, attrs: { 'data-round': r.round } }));
  body.appendChild(
    table(
      rows,
      [
        { label: 'round', value: (r) => num(r.round) },
        { label: 'solved', value: (r) => (r.solve && r.solve.success ? 'yes' : `no (${(r.solve || {}).status})`) },
        { label: 'expectation', value: (r) => (r.check ? (r.check.ok ? 'met' : 'not met') : '—') },
        { label: 'decision', value: (r) => r.decision || 'waiting' },
        { label: 'feedback', value: (r) => r.feedback || '' },
        { label: 'edited', value: (r) => (r.edit ? r.edit.changes.map((c) => `${c.player}.${c.field}`).join(', ') : '') },
        { label: 'tokens', value: (r) => num(((r.llm || {}).prompt_tokens || 0) + ((r.llm || {}).completion_tokens || 0)) },
      ],
      { id: 'tuning-history' },
    ),
  );
  const players = [];
  for (const r of v.history) for (const p of Object.keys(r.params || {})) if (!players.includes(p)) players.push(p);
  const chart = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
  chart.setAttribute('class', 'evolution');
  evolutionChart(chart, players, v.history.map((r) => r.params || {}));
  body.appendChild(h('h3', {}, 'Parameters over rounds (log scale)'));
  body.appendChild(chart);
}
