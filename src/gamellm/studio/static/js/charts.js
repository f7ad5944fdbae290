// Two charts in SVG: the cost weights over tuning rounds (grouped bars, log scale: the paper's
// Figure 3, right) and a designed score table as a heatmap with the chosen joint action marked.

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
