// The run inspector: the run folders under --runs; one run's summary as a chart (every
// planner's rate with its 95 % interval, the paper's figures as reference marks) and as a table
// with paired comparisons; its episodes, each opening under its own row with its plot, its
// decision trace and every logged LLM decision: scene, options, the designed score table as a
// heatmap with the chosen joint action, the raw answer, the cost. A tuning run draws its rounds
// on the road (runs_tuning.js). A run still being written is followed (long poll on its files)
// and redrawn as it grows.

import { api, ApiError, withQuery } from './api.js';
import { heatmap, summaryChart } from './charts.js';
import { clear, h, num, pct, setText, show } from './dom.js';
import { runHash } from './links.js';
import { renderTuning } from './runs_tuning.js';

const state = { path: null, view: null, episode: null, decisions: [], trace: [], decision: null, watch: 0, round: null };

// Column headers in words (the files' field names are for programs).
const LABELS = {
  planner: 'planner',
  episodes: 'episodes',
  poaches: 'poached',
  interceptions: 'intercepted',
  secured: 'secured',
  errors: 'errors',
  success_rate: 'success rate',
  ci95: '95 % interval',
  capped: 'capped (decision limit)',
  transport_rate: 'transport rate (TR)',
  ei: 'efficiency improvement (EI)',
  ei_excluded: 'episodes left out of EI',
  ei_ci95: 'EI 95 % interval',
  frames_mean: 'mean frames',
  tables: 'designed tables',
  tied_cell_fraction: 'tied cells',
  a: 'planner A',
  b: 'planner B',
  won_only_by_a: 'won by A only',
  won_only_by_b: 'won by B only',
  difference: 'difference (A − B)',
  mean_difference: 'mean difference (A − B)',
  mcnemar_p: 'McNemar p',
  metric: 'compared on',
};

// The figures a summary chart draws, when the summary has them: the rate and its interval.
const FIGURES = [
  { key: 'success_rate', interval: 'ci95', title: 'Success rate', percent: true },
  { key: 'transport_rate', interval: 'ci95', title: 'Transport rate (TR)', percent: false },
  { key: 'ei', interval: 'ei_ci95', title: 'Efficiency improvement (EI) over the single agent', percent: true },
];

export function label(key) {
  if (LABELS[key]) return LABELS[key];
  return key.replace(/ci95$/, '95 % interval').replace(/_/g, ' ');
}

// The episode count as the list and the run's page both show it: finished/planned, plus the
// reference planner's episodes (e.g. transport's single agent, run beside the others for EI).
export function episodeCount(run) {
  if (run.episodes_label === 'rounds') return `${run.episodes} rounds`;
  const done = run.episodes_planned ? `${run.episodes}/${run.episodes_planned}` : `${run.episodes}`;
  return run.reference_episodes ? `${done} + ${run.reference_episodes} reference` : done;
}

function referenceBadge() {
  return h('span', { class: 'badge reference', title: 'run beside the planners as a reference (not one of them)' }, 'reference');
}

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
    const episodes = episodeCount(run);
    body.appendChild(
      h(
        'tr',
        { 'data-path': run.path, class: `status-${run.status}` },
        h('td', {}, h('a', { href: runHash('runs', run.path) }, run.path)),
        h('td', {}, run.kind === 'tuning' ? `tune ${run.scenario || ''}` : run.task || run.kind),
        h('td', {}, (run.planners || []).join(', ')),
        h('td', { class: 'episode-count' }, episodes),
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
    state.trace = [];
    state.round = null;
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
  const problems = v.problems || [];
  if (problems.length) {
    // the folder breaks its published formats: say so before showing what could be read
    body.appendChild(
      h('div', { id: 'run-problems', class: 'problems', role: 'status' },
        h('p', {}, 'Some files of this run do not fit their formats (gamellm schema); what follows is what could be read:'),
        h('ul', {}, problems.map((p) => h('li', {}, p)))),
    );
  }
  if (v.kind === 'tuning') renderTuning(body, v, state);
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
  if (typeof value === 'number' && /(rate|fraction)$/.test(key)) return pct(value);
  if (typeof value === 'object') return JSON.stringify(value);
  return num(value);
}

function plannerCell(planner, reference) {
  return reference ? [planner, ' ', referenceBadge()] : planner;
}

function summaryTable(summaries, v) {
  const keys = [];
  for (const row of summaries) for (const key of Object.keys(row)) if (key !== 'llm' && !keys.includes(key)) keys.push(key);
  const references = v.reference_planners || [];
  const columns = keys.map((key) => ({
    label: label(key),
    value: (row) => (key === 'planner' ? plannerCell(row.planner, references.includes(row.planner)) : formatCell(key, row[key])),
  }));
  columns.push({ label: 'LLM calls', value: (row) => num((row.llm || {}).calls) });
  columns.push({ label: 'tokens', value: (row) => num(((row.llm || {}).prompt_tokens || 0) + ((row.llm || {}).completion_tokens || 0)) });
  return table(summaries, columns, { id: 'summary-table' });
}

function summaryCharts(v) {
  const paper = v.paper || { figures: {} };
  const references = v.reference_planners || [];
  const out = [];
  for (const figure of FIGURES) {
    const rows = v.summaries
      .filter((row) => typeof row[figure.key] === 'number')
      .map((row) => ({ planner: row.planner, value: row[figure.key], interval: isInterval(row[figure.interval]) ? row[figure.interval] : null, reference: references.includes(row.planner) }));
    if (!rows.length) continue;
    out.push(summaryChart({ ...figure, rows, paper: paper.figures[figure.key] || null, source: paper.source || '' }));
  }
  return out;
}

function renderEpisodes(body, v) {
  if (v.summaries && v.summaries.length) {
    body.appendChild(h('h3', {}, 'Summary'));
    const charts = summaryCharts(v);
    if (charts.length) body.appendChild(h('div', { class: 'summary-charts', id: 'summary-charts' }, charts));
    body.appendChild(h('div', { class: 'table-scroll' }, summaryTable(v.summaries, v)));
  }
  if (v.paired && v.paired.length) {
    body.appendChild(h('h3', {}, 'Paired comparisons (same seeds)'));
    const keys = Object.keys(v.paired[0]);
    body.appendChild(table(v.paired, keys.map((key) => ({ label: label(key), value: (row) => formatCell(key, row[key]) })), { id: 'paired-table' }));
  }
  if (!v.summaries || v.status === 'running') {
    body.appendChild(h('h3', {}, v.summaries ? 'Episodes so far' : 'Episodes so far (the run is still being written)'));
    body.appendChild(
      table(
        v.live,
        [
          { label: 'planner', value: (r) => plannerCell(r.planner, r.reference) },
          { label: 'episodes', value: (r) => num(r.episodes) },
          { label: 'outcomes', value: (r) => Object.entries(r.outcomes).map(([k, n]) => `${k} ${n}`).join(', ') },
          { label: 'LLM calls', value: (r) => num(r.llm.calls || 0) },
        ],
        { id: 'live-table' },
      ),
    );
  }
  if (v.plots.length) {
    body.appendChild(h('h3', {}, 'Figures of the run'));
    for (const plot of v.plots) body.appendChild(h('img', { class: 'run-plot', src: fileUrl(v.path, plot), alt: plot }));
  }
  body.appendChild(h('h3', { id: 'episodes-title' }, `Episodes (${episodeCount(v)})`, h('span', { class: 'muted small-text' }, ' · click one for its plot, its trace and its decisions')));
  const columns = [
    { label: 'planner', value: (e) => plannerCell(e.planner, e.reference) },
    { label: 'episode', value: (e) => num(e.episode) },
    { label: 'seed', value: (e) => num(e.seed) },
    { label: 'outcome', value: (e) => e.outcome },
    { label: 'decisions', value: (e) => num(e.decisions) },
    { label: 'logged', value: (e) => (e.logged_decisions ? num(e.logged_decisions) : '—') },
    { label: 'plot', value: (e) => (e.plot ? '▣' : '') },
    { label: 'tokens', value: (e) => num(((e.llm || {}).prompt_tokens || 0) + ((e.llm || {}).completion_tokens || 0)) },
    { label: 'message', value: (e) => e.message || '' },
  ];
  const tbody = h('tbody');
  for (const e of v.episodes_list) {
    const selected = isSelected(e);
    tbody.appendChild(
      h(
        'tr',
        {
          'data-planner': e.planner,
          'data-episode': e.episode,
          class: `clickable${selected ? ' selected' : ''}${e.reference ? ' reference' : ''}`,
          onclick: (event) => selectEpisode(e, event.currentTarget),
        },
        columns.map((c) => h('td', {}, c.value(e))),
      ),
    );
    if (selected) tbody.appendChild(detailRow(columns.length));
  }
  body.appendChild(
    h(
      'div',
      { class: 'table-scroll tall', id: 'episodes-scroll' },
      h('table', { id: 'episodes-table', class: 'grid-table' }, h('thead', {}, h('tr', {}, columns.map((c) => h('th', {}, c.label)))), tbody),
    ),
  );
  if (state.episode) renderEpisode();
}

function isSelected(e) {
  return Boolean(state.episode && state.episode.planner === e.planner && state.episode.episode === e.episode);
}

// The selected episode opens in a row of its own, right under its row.
function detailRow(span) {
  return h('tr', { class: 'episode-detail-row', id: 'episode-detail-row' }, h('td', { colspan: span }, h('div', { id: 'episode-detail' })));
}

function selectEpisode(e, row) {
  const old = document.getElementById('episode-detail-row');
  if (old) old.remove();
  for (const other of document.querySelectorAll('#episodes-table tbody tr.selected')) other.classList.remove('selected');
  if (isSelected(e)) {
    state.episode = null; // a second click closes it
    return;
  }
  state.episode = { planner: e.planner, episode: e.episode };
  state.decision = null;
  state.decisions = [];
  state.trace = [];
  row.classList.add('selected');
  row.after(detailRow(row.children.length));
  renderEpisode();
  loadDecisions(state.episode, true);
}

async function loadDecisions(which, pickFirst) {
  try {
    const data = await api(withQuery('/api/run/decisions', { path: state.path, planner: which.planner, episode: which.episode }));
    if (!state.episode || state.episode.planner !== which.planner || state.episode.episode !== which.episode) return;
    state.decisions = data.decisions;
    state.trace = data.trace || [];
  } catch (error) {
    state.decisions = [];
    state.trace = [];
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
  node.appendChild(h('h3', {}, `${planner}, episode ${episode}${record ? `: ${record.outcome}` : ''}`, record && record.reference ? [' ', referenceBadge()] : null));
  const top = h('div', { class: 'episode-top' });
  if (record && record.plot) top.appendChild(h('img', { class: 'episode-plot', src: fileUrl(state.path, record.plot), alt: `the plot of ${planner}, episode ${episode}` }));
  if (state.trace.length) top.appendChild(traceTable(state.trace));
  else if (record && record.trace_steps) top.appendChild(h('p', { class: 'muted' }, 'Loading the decision trace…'));
  node.appendChild(top);
  if (!state.decisions.length) {
    const why = state.trace.length
      ? `No logged model decisions: ${planner} decides without a model (its trace is above).`
      : 'No logged decisions (only the LLM planners log theirs, and this run kept no trace).';
    node.appendChild(h('p', { class: 'muted', id: 'no-decisions' }, why));
    return;
  }
  node.appendChild(h('h4', {}, `Logged model decisions (${state.decisions.length})`));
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

// The joint action at every decision, as the episode record kept it (frame or tick, if given).
function traceTable(trace) {
  const agents = [];
  for (const step of trace) for (const agent of Object.keys(step.joint || {})) if (!agents.includes(agent)) agents.push(agent);
  const when = trace.some((step) => step.frame !== undefined) ? 'frame' : trace.some((step) => step.tick !== undefined) ? 'tick' : null;
  const rows = trace.map((step, i) => ({ ...step, index: i + 1 }));
  const columns = [{ label: '#', value: (r) => String(r.index) }];
  if (when) columns.push({ label: when, value: (r) => num(r[when]) });
  for (const agent of agents) columns.push({ label: agent, value: (r) => ((r.joint || {})[agent] === undefined ? '' : String(r.joint[agent])) });
  return h(
    'div',
    { class: 'trace' },
    h('h4', {}, `Decision trace (${trace.length} step${trace.length === 1 ? '' : 's'})`),
    h('div', { class: 'table-scroll trace-scroll' }, table(rows, columns, { id: 'trace-table', className: 'grid-table compact' })),
  );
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


// --scores factored: each agent's scores on its own and each interacting pair's table (a joint
// action's team score is their sum), the chosen joint action outlined in every part
function factoredParts(d) {
  const f = d.factored;
  const ci = d.chosen_index || {};
  const box = h('div', { id: 'factored-parts' });
  box.appendChild(h('h4', {}, 'Designed parts (a joint action scores their sum; the chosen one outlined)'));
  const maps = h('div', { class: 'heatmaps' });
  f.players.forEach((player, i) => {
    const chosen = ci[player] !== undefined ? { row: 0, col: ci[player] } : null;
    maps.appendChild(heatmap({ title: `${player} on its own`, rowPlayer: player, colPlayer: player, rows: ['alone'], cols: f.actions[i], matrix: [f.unary[i]], chosen }));
  });
  for (const pair of f.pairs) {
    const [a, b] = pair.players;
    const chosen = ci[a] !== undefined && ci[b] !== undefined ? { row: ci[a], col: ci[b] } : null;
    const rows = f.actions[f.players.indexOf(a)];
    const cols = f.actions[f.players.indexOf(b)];
    maps.appendChild(heatmap({ title: `${a} with ${b}`, rowPlayer: a, colPlayer: b, rows, cols, matrix: pair.scores, chosen }));
  }
  box.appendChild(maps);
  return box;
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
  if (d.factored && players.length >= 2) right.appendChild(factoredParts(d));
  right.appendChild(h('h4', {}, `The model's answer${(d.answers || []).length === 1 ? '' : 's'} (raw text)`));
  for (const answer of d.answers || []) right.appendChild(h('pre', { class: 'answer' }, answer));
  return box;
}
