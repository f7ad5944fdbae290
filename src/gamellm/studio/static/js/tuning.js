// The tuning page: a person and a model tune the cars' cost parameters round by round (paper
// §3.1.1, §4.1, Figure 3). Pick or edit a scenario, state the goal, Design; watch the round,
// correct a parameter if needed, say in a sentence what should change, or accept.

import { api, ApiError, withQuery } from './api.js';
import { evolutionChart } from './charts.js';
import { clear, h, num, setText, show } from './dom.js';
import { runHash } from './links.js';
import { RoadView } from './road.js';

const WAIT_S = 15;
const CUSTOM = '__custom__';

const state = {
  live: null, // the session view from the server
  scene: null, // the scene drawn (from the session, or the scenario picked)
  shipped: new Map(), // name -> {yaml, scene}
  shownRound: null,
  motions: new Map(), // round key -> motion
  following: false,
  clicked: null, // performance.now() of the last Design / feedback / edit click
  lastKey: '',
  busySince: 0,
  timer: null,
};

let road;

function el(id) {
  return document.getElementById(id);
}

function showMessage(text) {
  setText(el('message'), text);
  show(el('message'), Boolean(text));
}

function fieldError(id, text) {
  setText(el(id), text || '');
  show(el(id), Boolean(text));
}

function clearErrors() {
  showMessage('');
  for (const id of ['goal-error', 'model-error', 'params-error', 'feedback-error']) fieldError(id, '');
  for (const cell of document.querySelectorAll('#params .invalid')) cell.classList.remove('invalid');
}

// ---------------------------------------------------------------- scenario and YAML editing

function yamlLines() {
  const count = el('yaml-text').value.split('\n').length;
  const gutter = clear(el('yaml-lines'));
  for (let i = 1; i <= count; i += 1) gutter.appendChild(h('div', { 'data-line': i }, String(i)));
  gutter.scrollTop = el('yaml-text').scrollTop;
}

function markYamlLine(line) {
  for (const node of el('yaml-lines').querySelectorAll('.bad')) node.classList.remove('bad');
  if (!line) return;
  const node = el('yaml-lines').querySelector(`[data-line="${line}"]`);
  if (node) node.classList.add('bad');
}

function yamlError(error) {
  if (!error) {
    fieldError('yaml-error', '');
    markYamlLine(null);
    return;
  }
  const line = error.detail && error.detail.line;
  // a scenario's message names its own line and column, as the command line prints it
  const located = /\(line \d+, column \d+\)/.test(error.message);
  fieldError('yaml-error', line && !located ? `line ${line}: ${error.message}` : error.message);
  markYamlLine(line);
  show(el('yaml-panel'), true);
}

async function loadShipped(name) {
  if (!state.shipped.has(name)) state.shipped.set(name, await api(`/api/scenarios/${encodeURIComponent(name)}`));
  return state.shipped.get(name);
}

async function pickScenario(name) {
  yamlError(null);
  show(el('yaml-ok'), false);
  if (name === CUSTOM) return;
  const data = await loadShipped(name);
  el('yaml-text').value = data.yaml;
  yamlLines();
  el('goal').value = data.scene.goal || '';
  if (!state.live || state.live.scenario.name !== name) previewScene(data.scene);
}

function previewScene(scene) {
  state.scene = scene;
  road.setScene(scene);
  setText(el('round-title'), `${scene.name}: no round yet`);
}

async function checkYaml() {
  yamlError(null);
  try {
    const data = await api('/api/scenarios/check', { method: 'POST', body: { yaml: el('yaml-text').value } });
    setText(el('yaml-ok'), `valid: ${data.scene.name}, ${data.scene.players.length} cars`);
    show(el('yaml-ok'), true);
    if (!el('goal').value.trim() && data.scene.goal) el('goal').value = data.scene.goal;
    previewScene(data.scene);
    return true;
  } catch (error) {
    show(el('yaml-ok'), false);
    if (error instanceof ApiError && error.status === 422) yamlError(error);
    else showMessage(error.message);
    return false;
  }
}

function usingCustom() {
  return el('scenario-select').value === CUSTOM;
}

// ---------------------------------------------------------------- starting and following a run

function formSettings() {
  const body = {
    goal: el('goal').value,
    tuner: el('tuner').value,
    model: el('model').value || null,
    rounds: Number(el('rounds').value) || 8,
  };
  if (usingCustom()) body.yaml = el('yaml-text').value;
  else body.scenario = el('scenario-select').value;
  return body;
}

function sameRun(live, form) {
  if (!live) return false;
  const scenarioSame = form.yaml !== undefined ? live.scenario_yaml === form.yaml : !live.scenario_yaml && live.scenario.name === form.scenario;
  return (
    scenarioSame &&
    live.goal === form.goal.split(/\s+/).filter(Boolean).join(' ') &&
    live.tuner === form.tuner &&
    (live.tuner === 'baseline' || !form.model || live.model === form.model)
  );
}

function showApiError(error) {
  if (!(error instanceof ApiError)) {
    showMessage(String(error));
    return;
  }
  const field = error.field || '';
  if (field === 'yaml') yamlError(error);
  else if (field === 'goal') fieldError('goal-error', error.message);
  else if (field === 'model') fieldError('model-error', error.message);
  else if (field === 'text') fieldError('feedback-error', error.message);
  else showMessage(error.message);
}

async function design(fresh = false) {
  clearErrors();
  state.clicked = performance.now();
  const form = formSettings();
  try {
    let live = state.live;
    const ended = live && ['met', 'accepted', 'stopped'].includes(live.status);
    if (fresh || !live || ended || !sameRun(live, form)) {
      live = await api('/api/tuning', { method: 'POST', body: form });
      state.motions.clear();
      state.shownRound = null;
      setLive(live);
      history.replaceState(null, '', runHash('tune', live.path));
    }
    const view = await api(`/api/tuning/${live.id}/design`, { method: 'POST', body: { rounds: form.rounds } });
    setLive(view);
    follow();
  } catch (error) {
    showApiError(error);
  }
}

async function follow() {
  if (state.following || !state.live) return;
  state.following = true;
  try {
    while (state.live && state.live.busy) {
      const { id, version, records_version: known } = state.live;
      const view = await api(withQuery(`/api/tuning/${id}`, { since: version, wait: WAIT_S, known }));
      setLive(view);
    }
  } catch (error) {
    showApiError(error);
  } finally {
    state.following = false;
  }
}

export async function openRun(path) {
  clearErrors();
  try {
    const view = await api('/api/tuning/open', { method: 'POST', body: { path } });
    state.motions.clear();
    state.shownRound = null;
    fillForm(view);
    setLive(view);
    follow();
  } catch (error) {
    showApiError(error);
  }
}

function fillForm(view) {
  const select = el('scenario-select');
  if (view.scenario_yaml !== null) {
    select.value = CUSTOM;
    el('yaml-text').value = view.scenario_yaml;
    yamlLines();
  } else {
    select.value = view.scenario.name;
    loadShipped(view.scenario.name)
      .then((data) => {
        el('yaml-text').value = data.yaml;
        yamlLines();
      })
      .catch(() => {});
  }
  el('goal').value = view.goal;
  el('tuner').value = view.tuner;
  if (view.model) el('model').value = view.model;
  el('rounds').value = view.rounds;
}

// ---------------------------------------------------------------- rendering a session view

function setLive(incoming) {
  // A view without rounds (null) means "the rounds you have": keep them.
  const previous = state.live;
  const view = { ...incoming };
  const sameRun = previous && previous.id === view.id;
  if (view.records === null && sameRun) {
    view.records = previous.records;
    view.motion = previous.motion;
    view.scenario = previous.scenario;
  }
  const roundsChanged = !sameRun || previous.records_version !== view.records_version || !previous.records;
  state.live = view;
  state.scene = view.scenario;
  renderProgress();
  renderRun();
  if (roundsChanged) {
    const records = view.records;
    const last = records[records.length - 1];
    const key = last ? `${records.length}:${JSON.stringify(last.params)}:${last.solve.solve_ms}` : '';
    if (key !== state.lastKey) {
      state.lastKey = key;
      state.shownRound = last ? last.round : null;
      renderRound();
    } else if (!last) {
      road.setScene(view.scenario);
    }
    evolutionChart(el('evolution'), view.scenario.players.map((p) => p.name), records.map((r) => r.params));
  }
  renderControls();
}

function renderProgress() {
  // One status line, always in its place (the page does not shift when a job ends).
  const live = state.live;
  const node = el('progress');
  if (state.timer) clearInterval(state.timer);
  state.timer = null;
  if (!live || !live.busy) {
    node.classList.remove('busy');
    node.dataset.busy = 'false';
    setText(node, idleText(live));
    showMessage(live && live.error ? live.error : '');
    return;
  }
  node.classList.add('busy');
  node.dataset.busy = 'true';
  const received = performance.now();
  const paint = () => {
    const b = live.busy;
    const seconds = b.elapsed_s + (performance.now() - received) / 1000;
    const tokens = b.calls ? ` · ${b.tokens} tokens in ${b.calls} call${b.calls === 1 ? '' : 's'}` : '';
    setText(node, `Round ${live.records.length + (b.job === 'edit' ? 0 : 1)} · ${b.stage} · ${seconds.toFixed(1)} s${tokens}`);
  };
  paint();
  state.timer = setInterval(paint, 100);
}

function idleText(live) {
  if (!live) return 'Ready: pick a scenario, state the goal, then Design.';
  if (live.pending) return `Round ${live.pending} is ready: correct a value, give feedback, or accept.`;
  if (live.status === 'running') return 'Ready: Design plays the next round.';
  if (live.status === 'exhausted') return 'The round cap is reached: raise it and Design to go on.';
  if (live.status === 'failed') return 'The last round failed (see the message): Design tries again.';
  return `The run has ended: ${live.status}. Design starts a new run.`;
}

function renderRun() {
  const live = state.live;
  const status = live.status === 'running' ? (live.pending ? `round ${live.pending} waits for your feedback` : 'open') : live.status;
  const model = live.tuner === 'llm' ? ` · model ${live.model}` : '';
  setText(el('run-info'), `run ${live.path} · tuner ${live.tuner}${model} · ${live.records.length}/${live.rounds} rounds · ${status}${live.message ? ` (${live.message})` : ''}`);
  const strip = clear(el('round-strip'));
  for (const record of live.records) {
    const met = record.check ? record.check.ok : record.solve.success;
    const flags = record.flags || [];
    strip.appendChild(
      h(
        'button',
        {
          type: 'button',
          class: `round-chip${met ? ' met' : ''}${flags.length ? ' flagged' : ''}${record.round === state.shownRound ? ' current' : ''}`,
          'data-round': record.round,
          title: flags.length ? flags.map((f) => f.text).join('\n') : record.summary_text,
          onclick: () => {
            state.shownRound = record.round;
            renderRound();
            renderRun();
            renderControls();
          },
        },
        String(record.round),
        record.edit ? '✎' : '',
        flags.length ? ' ⚠' : '',
      ),
    );
  }
}

function shownRecord() {
  const live = state.live;
  if (!live || state.shownRound === null) return null;
  return live.records.find((r) => r.round === state.shownRound) || null;
}

async function renderRound() {
  const record = shownRecord();
  if (!record) {
    clearRoundDetails();
    return;
  }
  const live = state.live;
  const verdict = record.check ? (record.check.ok ? 'expectation met' : 'expectation not met') : '';
  const solved = record.solve.success ? 'solved' : `not solved (${record.solve.status})`;
  setText(el('round-title'), `Round ${record.round} of ${live.rounds} · ${solved}${verdict ? ` · ${verdict}` : ''}`);
  setText(el('description'), record.description || (live.tuner === 'baseline' ? 'The baseline tuner writes no description.' : '—'));
  el('description').classList.toggle('muted', !record.description);
  const s = record.solve;
  setText(
    el('solve-status'),
    `${s.success ? '✓' : '✗'} ${s.status}: ${s.message} · ${num(s.solve_ms, 1)} ms · max violation ${num(s.max_violation)}${s.warm_started ? ' · warm-started from an earlier round' : ''}`,
  );
  el('solve-status').className = s.success ? 'ok-text' : 'bad-text';
  setText(el('behaviour'), record.summary_text);
  el('behaviour').classList.remove('muted');
  renderCheck(record);
  renderFlags(record);
  renderParams(record);
  const key = `${record.round}:${JSON.stringify(record.params)}:${s.solve_ms}`;
  const sent = live.motion; // the server sends the last round's trajectories with the view
  if (sent && sent.round === record.round && record === live.records[live.records.length - 1]) {
    state.motions.set(key, sent);
  }
  let motion = state.motions.get(key);
  if (!motion) {
    try {
      motion = await api(`/api/tuning/${live.id}/rounds/${record.round}`);
    } catch (error) {
      showApiError(error);
      return;
    }
    state.motions.set(key, motion);
  }
  if (shownRecord() !== record) return;
  road.setMotion(motion);
  el('road').dataset.round = String(record.round);
  if (state.clicked !== null) {
    // Design (or feedback, or an edit) to the round on screen: measured after the next frame.
    const clicked = state.clicked;
    state.clicked = null;
    requestAnimationFrame(() => {
      document.body.dataset.drawMs = String(Math.round(performance.now() - clicked));
      document.body.dataset.drawnRound = String(record.round);
    });
  }
}

function clearRoundDetails() {
  for (const id of ['description', 'behaviour', 'solve-status']) {
    setText(el(id), '—');
    el(id).className = id === 'solve-status' ? 'muted' : 'text-block muted';
  }
  clear(el('check'));
  renderFlags(null);
  clear(el('params'));
  setText(el('edit-note'), '');
  if (state.scene) previewScene(state.scene);
}

// What in the tuner's answer does not hold together (stage 2 against stage 1, parameters
// unchanged after feedback): the server flags it, the round shows it above the road.
function renderFlags(record) {
  const list = clear(el('round-flags'));
  const flags = (record && record.flags) || [];
  for (const flag of flags) {
    list.appendChild(h('li', { class: `flag ${flag.kind}`, 'data-kind': flag.kind, 'data-player': flag.player || '' }, `⚠ ${flag.text}`));
  }
  show(list, flags.length > 0);
}

function renderCheck(record) {
  const list = clear(el('check'));
  if (!record.check) {
    list.appendChild(h('li', { class: 'muted' }, 'This scenario has no expect: block; you judge the round.'));
    return;
  }
  for (const c of record.check.conditions || []) {
    list.appendChild(h('li', { class: c.ok ? 'ok' : 'bad', 'data-condition': c.name }, `${c.ok ? '✓' : '✗'} ${c.text}`));
  }
}

function renderParams(record) {
  const scene = state.live.scenario;
  const table = clear(el('params'));
  const editable = state.live.pending === record.round && !state.live.busy;
  table.appendChild(h('thead', {}, h('tr', {}, h('th', {}, 'player'), scene.fields.map((f) => h('th', { title: boundText(scene, f) }, f)))));
  const body = h('tbody');
  for (const player of scene.players.map((p) => p.name)) {
    const values = record.params[player] || {};
    const row = h('tr', {}, h('th', {}, player));
    for (const field of scene.fields) {
      const value = values[field];
      let input;
      if (field === 'target_lane') {
        input = h('select', { 'data-player': player, 'data-field': field, disabled: !editable }, scene.lane_names.map((lane) => h('option', { value: lane }, lane)));
        input.value = value === undefined ? '' : value;
      } else {
        input = h('input', {
          type: 'text',
          inputmode: 'decimal',
          size: 6,
          'data-player': player,
          'data-field': field,
          value: value === undefined ? '' : String(value), // exact: unchanged cells go back as they came
          placeholder: scene.required.includes(field) ? 'required' : 'default',
          disabled: !editable,
          title: boundText(scene, field),
        });
      }
      input.dataset.original = input.value;
      input.addEventListener('input', onParamInput);
      input.addEventListener('change', onParamInput);
      const edited = record.edit && record.edit.changes.some((c) => c.player === player && c.field === field);
      row.appendChild(h('td', { class: edited ? 'edited' : null }, input));
    }
    body.appendChild(row);
  }
  table.appendChild(body);
  const note = record.edit
    ? `Corrected by a person: ${record.edit.changes.map((c) => `${c.player}.${c.field} ${num(c.from)} → ${num(c.to)}`).join(', ')}`
    : '';
  setText(el('edit-note'), note);
  el('resolve').disabled = true;
}

function boundText(scene, field) {
  if (field === 'target_lane') return `one of ${scene.lane_names.join(', ')}`;
  const b = scene.bounds[field];
  return b ? `${b[0]} to ${b[1]}${scene.required.includes(field) ? '' : ' (optional)'}` : '';
}

function onParamInput(event) {
  const input = event.target;
  input.parentElement.classList.toggle('changed', input.value !== input.dataset.original);
  input.parentElement.classList.remove('invalid');
  const any = [...document.querySelectorAll('#params [data-field]')].some((i) => i.value !== i.dataset.original);
  el('resolve').disabled = !any || !state.live || state.live.busy;
}

function collectParams() {
  const params = {};
  for (const input of document.querySelectorAll('#params [data-field]')) {
    const { player, field } = input.dataset;
    params[player] = params[player] || {};
    const text = input.value.trim();
    if (field === 'target_lane') params[player][field] = text;
    else if (text === '') continue; // an optional field left empty takes the default
    else params[player][field] = Number.isFinite(Number(text)) ? Number(text) : text;
  }
  return params;
}

async function resolveEdit() {
  clearErrors();
  state.clicked = performance.now();
  try {
    const view = await api(`/api/tuning/${state.live.id}/edit`, { method: 'POST', body: { params: collectParams() } });
    setLive(view);
    follow();
  } catch (error) {
    if (error instanceof ApiError && error.status === 422) {
      fieldError('params-error', error.message);
      const [player, field] = (error.field || '').split('.');
      const input = document.querySelector(`#params [data-player="${CSS.escape(player || '')}"][data-field="${CSS.escape(field || '')}"]`);
      if (input) input.parentElement.classList.add('invalid');
    } else {
      showApiError(error);
    }
  }
}

async function sendVerdict(decision) {
  clearErrors();
  const text = el('feedback-text').value;
  if (decision === 'retry') state.clicked = performance.now();
  try {
    const view = await api(`/api/tuning/${state.live.id}/feedback`, { method: 'POST', body: { decision, text, design_next: true } });
    el('feedback-text').value = '';
    setLive(view);
    follow();
  } catch (error) {
    showApiError(error);
  }
}

function renderControls() {
  const live = state.live;
  const record = shownRecord();
  const busy = Boolean(live && live.busy);
  const canFeedback = Boolean(live && live.can_feedback && record && record.round === live.pending);
  el('send-feedback').disabled = !canFeedback;
  el('accept').disabled = !canFeedback;
  el('stop').disabled = !canFeedback;
  el('use-check').disabled = !(canFeedback && record.check);
  el('feedback-text').disabled = !canFeedback;
  el('design').disabled = busy || Boolean(live && live.pending);
  el('design').title = live && live.pending ? `give feedback on round ${live.pending} first` : '';
  el('new-run').disabled = busy;
  if (busy) el('resolve').disabled = true;
  for (const input of document.querySelectorAll('#params [data-field]')) input.disabled = !canFeedback;
}

// ---------------------------------------------------------------- wiring

export async function initTuning() {
  road = new RoadView(el('road'), { slider: el('time'), label: el('time-label'), button: el('play') });
  const config = await api('/api/config');
  // The models are the server's choice (gamellm studio --model): the page picks among them.
  const models = el('model');
  for (const spec of config.models || []) {
    const hint = spec.startsWith('null:') ? 'answers from the schema alone; contacts no model' : 'started with --model';
    models.appendChild(h('option', { value: spec, title: hint }, spec));
  }
  models.value = config.model || '';
  const { scenarios } = await api('/api/scenarios');
  const select = el('scenario-select');
  for (const sc of scenarios) select.appendChild(h('option', { value: sc.name, title: sc.goal || '' }, sc.name));
  select.appendChild(h('option', { value: CUSTOM }, 'Custom YAML…'));
  const first = scenarios.find((sc) => sc.name === 'tune_force_overtake') || scenarios[0];
  select.value = first.name;
  select.addEventListener('change', () => pickScenario(select.value).catch(showApiError));
  el('yaml-toggle').addEventListener('click', () => show(el('yaml-panel'), el('yaml-panel').hidden));
  el('yaml-text').addEventListener('input', () => {
    select.value = CUSTOM;
    yamlLines();
  });
  el('yaml-text').addEventListener('scroll', () => {
    el('yaml-lines').scrollTop = el('yaml-text').scrollTop;
  });
  el('yaml-check').addEventListener('click', checkYaml);
  el('yaml-file').addEventListener('change', async (event) => {
    const file = event.target.files[0];
    if (!file) return;
    if (file.size > 200000) {
      yamlError(new ApiError(413, `${file.name}: larger than 200 KB`));
      return;
    }
    el('yaml-text').value = await file.text();
    select.value = CUSTOM;
    yamlLines();
    show(el('yaml-panel'), true);
    checkYaml();
  });
  el('design').addEventListener('click', () => design(false));
  el('new-run').addEventListener('click', () => design(true));
  el('resolve').addEventListener('click', resolveEdit);
  el('send-feedback').addEventListener('click', () => sendVerdict('retry'));
  el('accept').addEventListener('click', () => sendVerdict('accept'));
  el('stop').addEventListener('click', () => sendVerdict('stop'));
  el('use-check').addEventListener('click', () => {
    const record = shownRecord();
    if (record && record.check) el('feedback-text').value = record.check.feedback;
  });
  await pickScenario(first.name);
}

export function tuneRoute(path) {
  if (path && (!state.live || state.live.path !== path)) openRun(path);
}
