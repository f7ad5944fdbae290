// Charts in SVG: the cost weights over tuning rounds (grouped bars, log scale: the paper's
// Figure 3, right), a designed score table as a heatmap with the chosen joint action marked, and
// a run's summary (each planner's rate with its interval, the paper's figure as a mark).

import { clear, h, num, s } from './dom.js';

// viridis, sampled: round colours and heatmap shades
const VIRIDIS = ['#440154', '#414487', '#2a788e', '#22a884', '#7ad151', '#fde725'];

function hexToRgb(hex) {
  const v = parseInt(hex.slice(1), 16);
  return [(v >> 16) & 255, (v >> 8) & 255, v & 255];
}

export function viridis(f) {
  const x = Math.max(0, Math.min(1, f)) * (VIRIDIS.length - 1);
  const i = Math.min(Math.floor(x), VIRIDIS.length - 2);
  const a = hexToRgb(VIRIDIS[i]);
  const b = hexToRgb(VIRIDIS[i + 1]);
  const c = a.map((v, j) => Math.round(v + (x - i) * (b[j] - v)));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

function superscript(n) {
  const map = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
  return String(n).split('').map((c) => map[c] || c).join('');
}

// params per round: [{player: {field: value}}]; every positive weight w_* becomes a bar group.
export function evolutionChart(svg, players, paramsPerRound) {
  clear(svg);
  const keys = [];
  for (const params of paramsPerRound) {
    for (const player of players) {
      for (const [name, value] of Object.entries(params[player] || {})) {
        if (name.startsWith('w_') && typeof value === 'number' && value > 0) {
          if (!keys.some(([p, n]) => p === player && n === name)) keys.push([player, name]);
        }
      }
    }
  }
  const W = 1000;
  const H = 260;
  const left = 56;
  const right = 12;
  const top = 26;
  const bottom = 44;
  svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
  if (!keys.length) {
    svg.appendChild(s('text', { class: 'chart-empty', x: W / 2, y: H / 2 }, 'The weights appear here round by round.'));
    return;
  }
  const values = paramsPerRound.flatMap((p) => keys.map(([pl, n]) => (p[pl] || {})[n])).filter((v) => v > 0);
  // whole decades, with room above the tallest bar
  const lo = Math.floor(Math.log10(Math.min(...values)) - 0.3); // the smallest bar shows
  const hi = Math.max(Math.floor(Math.log10(Math.max(...values))) + 1, lo + 2);
  const y = (v) => top + ((hi - Math.log10(v)) / (hi - lo)) * (H - top - bottom);
  for (let e = lo; e <= hi; e += 1) {
    svg.appendChild(s('line', { class: 'grid', x1: left, x2: W - right, y1: y(10 ** e), y2: y(10 ** e) }));
    svg.appendChild(s('text', { class: 'axis-label', x: left - 6, y: y(10 ** e) + 4, 'text-anchor': 'end' }, `10${superscript(e)}`));
  }
  const groupW = (W - left - right) / keys.length;
  const rounds = paramsPerRound.length;
  const barW = (0.8 * groupW) / Math.max(rounds, 1);
  keys.forEach(([player, name], g) => {
    const gx = left + g * groupW + 0.1 * groupW;
    paramsPerRound.forEach((params, r) => {
      const value = (params[player] || {})[name];
      if (!(value > 0)) return;
      const bar = s(
        'rect',
        {
          class: 'bar',
          'data-round': r + 1,
          'data-key': `${player}.${name}`,
          x: gx + r * barW,
          y: y(value),
          width: Math.max(1, barW - 1),
          height: Math.max(0.5, H - bottom - y(value)),
          fill: viridis(rounds > 1 ? r / (rounds - 1) : 0),
        },
        s('title', {}, `round ${r + 1}: ${player}.${name} = ${num(value)}`),
      );
      svg.appendChild(bar);
    });
    const cx = left + (g + 0.5) * groupW;
    svg.appendChild(s('text', { class: 'axis-label', x: cx, y: H - bottom + 16, 'text-anchor': 'middle' }, player));
    svg.appendChild(s('text', { class: 'axis-label', x: cx, y: H - bottom + 30, 'text-anchor': 'middle' }, name.replace(/^w_/, '')));
  });
  const legend = s('g', { class: 'legend' });
  const shown = Math.min(rounds, 12);
  for (let r = 0; r < shown; r += 1) {
    const idx = rounds > 12 ? Math.round((r * (rounds - 1)) / (shown - 1)) : r;
    const lx = left + r * 78;
    legend.appendChild(s('rect', { x: lx, y: 6, width: 12, height: 12, fill: viridis(rounds > 1 ? idx / (rounds - 1) : 0) }));
    legend.appendChild(s('text', { class: 'axis-label', x: lx + 16, y: 16 }, `round ${idx + 1}`));
  }
  svg.appendChild(legend);
}

function letters(i) {
  return String.fromCharCode(65 + (i % 26)) + (i >= 26 ? String(Math.floor(i / 26)) : '');
}

function shorten(text, n) {
  return text.length > n ? `${text.slice(0, n - 1)}…` : text;
}

// One 2-D table: rows are rowPlayer's options, columns colPlayer's; chosen = {row, col}.
export function heatmap({ title, rowPlayer, colPlayer, rows, cols, matrix, chosen }) {
  const cell = Math.max(22, Math.min(40, Math.floor(520 / Math.max(cols.length, 1))));
  const labelW = 190;
  const headH = 34;
  const W = labelW + cell * cols.length + 10;
  const H = headH + cell * rows.length + 10;
  const flat = matrix.flat().filter((v) => typeof v === 'number');
  const lo = Math.min(...flat);
  const hi = Math.max(...flat);
  const shade = (v) => viridis(hi > lo ? (v - lo) / (hi - lo) : 0.5);
  const svg = s('svg', { class: 'heatmap', viewBox: `0 0 ${W} ${H}`, width: W, height: H, role: 'img', 'aria-label': title });
  svg.appendChild(s('text', { class: 'axis-label', x: labelW - 6, y: 14, 'text-anchor': 'end' }, `${rowPlayer} ↓ / ${colPlayer} →`));
  cols.forEach((label, j) => {
    const text = s('text', { class: 'axis-label col-label', x: labelW + (j + 0.5) * cell, y: headH - 6, 'text-anchor': 'middle' }, letters(j));
    text.appendChild(s('title', {}, label));
    if (chosen && chosen.col === j) text.classList.add('chosen-label');
    svg.appendChild(text);
  });
  rows.forEach((label, i) => {
    const text = s('text', { class: 'axis-label row-label', x: labelW - 6, y: headH + (i + 0.5) * cell + 4, 'text-anchor': 'end' }, shorten(label, 30));
    text.appendChild(s('title', {}, label));
    if (chosen && chosen.row === i) text.classList.add('chosen-label');
    svg.appendChild(text);
    cols.forEach((colLabel, j) => {
      const value = (matrix[i] || [])[j];
      const isChosen = chosen && chosen.row === i && chosen.col === j;
      const rect = s('rect', {
        class: isChosen ? 'cell chosen' : 'cell',
        'data-row': i,
        'data-col': j,
        'data-value': value,
        x: labelW + j * cell,
        y: headH + i * cell,
        width: cell - 1,
        height: cell - 1,
        fill: typeof value === 'number' ? shade(value) : '#ccc',
      });
      rect.appendChild(s('title', {}, `${label} / ${colLabel}: ${num(value)}`));
      svg.appendChild(rect);
      const dark = typeof value === 'number' && hi > lo && (value - lo) / (hi - lo) > 0.6;
      svg.appendChild(
        s('text', { class: dark ? 'cell-value dark' : 'cell-value', x: labelW + (j + 0.5) * cell, y: headH + (i + 0.5) * cell + 4, 'text-anchor': 'middle' }, num(value, 2)),
      );
    });
  });
  if (chosen && chosen.row !== undefined && chosen.col !== undefined) {
    svg.appendChild(
      s('rect', { class: 'chosen-mark', x: labelW + chosen.col * cell - 1, y: headH + chosen.row * cell - 1, width: cell + 1, height: cell + 1 }),
    );
  }
  const legend = h('ol', { class: 'col-legend', type: 'A' }, cols.map((label, j) => h('li', { class: chosen && chosen.col === j ? 'chosen-label' : null }, label)));
  return h('figure', { class: 'heatmap-figure' }, h('figcaption', {}, title), svg, h('div', { class: 'small-text muted' }, `columns: ${colPlayer}'s options`), legend);
}

// One figure of a run's summary: a bar per planner with its 95 % interval as a whisker, and the
// paper's figure for that planner, where the task has one, as a dashed reference mark.
// rows: [{planner, value, interval: [lo, hi] | null, reference}]; paper: {planner: value} | null.
export function summaryChart({ key, title, rows, paper, source, percent }) {
  const W = 1000;
  const H = 250;
  const left = 60;
  const right = 16;
  const top = 16;
  const bottom = 46;
  const shown = (value) => (percent ? `${(100 * value).toFixed(1)} %` : num(value, 3));
  const marks = paper ? rows.filter((r) => typeof paper[r.planner] === 'number') : [];
  const values = rows.flatMap((r) => [r.value, ...(r.interval || [])]).concat(marks.map((r) => paper[r.planner]));
  const lo = Math.min(0, ...values);
  const hi = Math.max(1, ...values);
  const y = (v) => top + ((hi - v) / (hi - lo)) * (H - top - bottom);
  const svg = s('svg', { class: 'summary-chart', 'data-figure': key, viewBox: `0 0 ${W} ${H}`, role: 'img', 'aria-label': title });
  const step = (hi - lo) / 4;
  for (let i = 0; i <= 4; i += 1) {
    const v = lo + i * step;
    svg.appendChild(s('line', { class: 'grid', x1: left, x2: W - right, y1: y(v), y2: y(v) }));
    svg.appendChild(s('text', { class: 'axis-label', x: left - 6, y: y(v) + 4, 'text-anchor': 'end' }, shown(v)));
  }
  const slot = (W - left - right) / Math.max(rows.length, 1);
  const barW = Math.min(90, slot * 0.5);
  rows.forEach((row, i) => {
    const cx = left + (i + 0.5) * slot;
    const base = y(Math.max(lo, Math.min(0, hi)));
    const top0 = y(row.value);
    const bar = s('rect', {
      class: row.reference ? 'summary-bar reference' : 'summary-bar',
      'data-planner': row.planner,
      'data-value': row.value,
      x: cx - barW / 2,
      y: Math.min(top0, base),
      width: barW,
      height: Math.max(0.5, Math.abs(base - top0)),
    });
    bar.appendChild(s('title', {}, `${row.planner}: ${shown(row.value)}${row.interval ? `, 95 % interval ${shown(row.interval[0])} to ${shown(row.interval[1])}` : ''}`));
    svg.appendChild(bar);
    if (row.interval) {
      const [a, b] = row.interval;
      const g = s('g', { class: 'interval', 'data-planner': row.planner, 'data-lo': a, 'data-hi': b });
      g.appendChild(s('line', { x1: cx, x2: cx, y1: y(a), y2: y(b) }));
      g.appendChild(s('line', { x1: cx - 9, x2: cx + 9, y1: y(a), y2: y(a) }));
      g.appendChild(s('line', { x1: cx - 9, x2: cx + 9, y1: y(b), y2: y(b) }));
      svg.appendChild(g);
    }
    svg.appendChild(s('text', { class: 'value-label', x: cx + barW / 2 + 4, y: Math.max(top + 10, top0 + 4) }, shown(row.value)));
    if (paper && typeof paper[row.planner] === 'number') {
      const py = y(paper[row.planner]);
      const mark = s('g', { class: 'paper-mark', 'data-planner': row.planner, 'data-value': paper[row.planner] });
      mark.appendChild(s('line', { x1: cx - barW / 2 - 10, x2: cx + barW / 2 + 10, y1: py, y2: py }));
      mark.appendChild(s('polygon', { points: `${cx - barW / 2 - 16},${py - 5} ${cx - barW / 2 - 8},${py} ${cx - barW / 2 - 16},${py + 5}` }));
      mark.appendChild(s('title', {}, `${source}: ${shown(paper[row.planner])}`));
      svg.appendChild(mark);
      svg.appendChild(s('text', { class: 'paper-label', x: cx - barW / 2 - 18, y: py - 4, 'text-anchor': 'end' }, `paper ${shown(paper[row.planner])}`));
    }
    svg.appendChild(s('text', { class: 'axis-label', x: cx, y: H - bottom + 16, 'text-anchor': 'middle' }, row.planner));
    if (row.reference) svg.appendChild(s('text', { class: 'axis-label muted-label', x: cx, y: H - bottom + 30, 'text-anchor': 'middle' }, '(reference)'));
  });
  const legend = [`bars: this run · whiskers: 95 % intervals`];
  if (marks.length) legend.push(`dashed marks: ${source}`);
  else if (paper) legend.push(`${source}: none of these planners`);
  return h('figure', { class: 'summary-figure' }, h('figcaption', {}, title), svg, h('div', { class: 'small-text muted chart-legend' }, legend.join(' · ')));
}
