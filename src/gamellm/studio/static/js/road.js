// The road and the cars in SVG: road edges (straight walls or polylines such as a ramp), lane
// centres, obstacles, every car's path with markers growing with time (as in the paper's
// figures), and the cars themselves as oriented shapes inside a circle of their collision radius,
// animated along the solution with a time slider and play/pause.

import { clear, s } from './dom.js';

const WIDTH = 1000;
const MARGIN_X = 0.25; // metres of road shown before the first and after the last position
const MARGIN_Y = 0.06;
const MAX_HEIGHT = 300;

function interp(xs, ys, x) {
  if (xs.length === 1) return ys[0];
  if (x <= xs[0]) return ys[0];
  if (x >= xs[xs.length - 1]) return ys[ys.length - 1];
  for (let i = 1; i < xs.length; i += 1) {
    if (x <= xs[i]) {
      const f = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
      return ys[i - 1] + f * (ys[i] - ys[i - 1]);
    }
  }
  return ys[ys.length - 1];
}

function edgeAt(edge, x) {
  return interp(edge.map((p) => p[0]), edge.map((p) => p[1]), x);
}

function angleLerp(a, b, f) {
  let d = b - a;
  while (d > Math.PI) d -= 2 * Math.PI;
  while (d < -Math.PI) d += 2 * Math.PI;
  return a + f * d;
}

// Both road edges at x0, x1 and every polyline corner between (constant outside a polyline).
function sampleEdges(scene, x0, x1) {
  const samples = [x0, x1];
  for (const edge of [scene.edges.lower, scene.edges.upper]) {
    for (const [x] of edge) if (x > x0 && x < x1) samples.push(x);
  }
  samples.sort((a, b) => a - b);
  return {
    samples,
    lower: samples.map((x) => edgeAt(scene.edges.lower, x)),
    upper: samples.map((x) => edgeAt(scene.edges.upper, x)),
  };
}

export class RoadView {
  constructor(svg, { slider, label, button }) {
    this.svg = svg;
    this.slider = slider;
    this.label = label;
    this.button = button;
    this.scene = null;
    this.motion = null;
    this.t = 0;
    this.duration = 0;
    this.playing = false;
    this.frame = null;
    this.cars = {};
    slider.addEventListener('input', () => {
      this.pause();
      this.setTime((Number(slider.value) / Number(slider.max)) * this.duration);
    });
    button.addEventListener('click', () => this.toggle());
  }

  // The scenario alone: the road and the cars at their start (before any round is solved).
  setScene(scene) {
    this.scene = scene;
    const players = {};
    const reach = (scene.horizon - 1) * scene.dt; // where each car would be at its own speed
    for (const p of scene.players) {
      const [x, y, heading, speed] = p.x0;
      players[p.name] = { t: [0], states: [p.x0], reach: x + speed * Math.cos(heading) * reach, y };
    }
    this.draw({ players, still: true });
  }

  // A solved (or failed) round: {players: {name: {t: [...], states: [[px, py, heading, v]]}}}.
  setMotion(motion) {
    this.draw(motion);
  }

  draw(motion) {
    this.pause();
    this.motion = motion;
    const scene = this.scene;
    const names = scene.players.map((p) => p.name).filter((n) => motion.players[n]);
    const all = names.flatMap((n) => motion.players[n].states);
    if (!all.length) {
      clear(this.svg);
      return;
    }
    const xs = all.map((st) => st[0]);
    if (motion.still) xs.push(...names.map((n) => motion.players[n].reach));
    const x0 = Math.min(...xs) - MARGIN_X;
    let x1 = Math.max(...xs) + MARGIN_X;
    let edges = sampleEdges(scene, x0, x1);
    const ys = [...edges.lower, ...edges.upper, ...all.map((st) => st[1])];
    const y0 = Math.min(...ys) - MARGIN_Y;
    const y1 = Math.max(...ys) + MARGIN_Y;
    // one scale for x and y (cars keep their shape), the road at most MAX_HEIGHT tall: a short
    // stretch of road is widened to fill the width
    let k = WIDTH / (x1 - x0);
    if ((y1 - y0) * k > MAX_HEIGHT) {
      k = MAX_HEIGHT / (y1 - y0);
      x1 = x0 + WIDTH / k;
      edges = sampleEdges(scene, x0, x1);
    }
    const { samples, lower, upper } = edges;
    const height = Math.max(60, Math.round((y1 - y0) * k));
    this.k = k;
    this.px = (x) => (x - x0) * k;
    this.py = (y) => (y1 - y) * k;
    const { px, py } = this;
    const svg = clear(this.svg);
    svg.setAttribute('viewBox', `0 0 ${WIDTH} ${height}`);
    svg.dataset.still = motion.still ? 'true' : 'false';

    const outline = [
      ...samples.map((x, i) => `${px(x)},${py(upper[i])}`),
      ...samples.map((x, i) => `${px(x)},${py(lower[i])}`).reverse(),
    ];
    svg.appendChild(s('polygon', { class: 'road-surface', points: outline.join(' ') }));
    for (const [which, line] of [['lower', lower], ['upper', upper]]) {
      const points = samples.map((x, i) => `${px(x)},${py(line[i])}`).join(' ');
      svg.appendChild(s('polyline', { class: 'road-edge', 'data-edge': which, points }));
    }
    for (const lane of scene.lanes) {
      svg.appendChild(s('line', { class: 'lane', x1: 0, x2: WIDTH, y1: py(lane.y), y2: py(lane.y) }));
      svg.appendChild(s('text', { class: 'lane-label', x: 4, y: py(lane.y) - 3 }, lane.name));
    }
    for (const o of scene.obstacles) {
      svg.appendChild(s('circle', { class: 'obstacle', cx: px(o.x), cy: py(o.y), r: o.radius * k }));
    }
    const overlay = s('g', { class: 'paths' });
    const carsLayer = s('g', { class: 'cars' });
    svg.append(overlay, carsLayer);
    this.cars = {};
    let duration = 0;
    for (const spec of scene.players) {
      const data = motion.players[spec.name];
      if (!data) continue;
      const n = data.states.length;
      duration = Math.max(duration, data.t.length ? data.t[data.t.length - 1] : 0);
      if (n > 1) {
        const points = data.states.map((st) => `${px(st[0])},${py(st[1])}`).join(' ');
        overlay.appendChild(
          s('polyline', { class: 'path', stroke: spec.color, 'data-player': spec.name, points }),
        );
        data.states.forEach((st, i) => {
          const f = i / (n - 1);
          overlay.appendChild(
            s('circle', {
              class: 'path-dot',
              cx: px(st[0]),
              cy: py(st[1]),
              r: 1.2 + 3.5 * f,
              fill: spec.color,
              'fill-opacity': 0.25 + 0.6 * f,
            }),
          );
        });
      }
      const r = spec.radius * k;
      const body = [
        [-0.75 * r, -0.42 * r],
        [0.45 * r, -0.42 * r],
        [0.8 * r, 0],
        [0.45 * r, 0.42 * r],
        [-0.75 * r, 0.42 * r],
      ];
      const shape = s(
        'g',
        { class: 'car-shape' },
        s('circle', { class: 'car-radius', r, stroke: spec.color, fill: spec.color }),
        s('polygon', { class: 'car-body', fill: spec.color, points: body.map((p) => p.join(',')).join(' ') }),
      );
      const label = s('text', { class: 'car-label', x: 0, y: -r - 3 }, spec.name);
      const car = s('g', { class: 'car', 'data-player': spec.name }, shape, label);
      carsLayer.appendChild(car);
      this.cars[spec.name] = { car, shape, data };
    }
    this.duration = duration;
    const animated = duration > 0;
    this.slider.disabled = !animated;
    this.button.disabled = !animated;
    this.setTime(0);
  }

  stateAt(data, t) {
    const { states } = data;
    const times = data.t;
    if (states.length === 1 || t <= times[0]) return states[0];
    const last = states.length - 1;
    if (t >= times[last]) return states[last];
    let i = 1;
    while (i < last && times[i] < t) i += 1;
    const f = (t - times[i - 1]) / (times[i] - times[i - 1]);
    const a = states[i - 1];
    const b = states[i];
    return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), angleLerp(a[2], b[2], f), a[3] + f * (b[3] - a[3])];
  }

  setTime(t) {
    this.t = Math.max(0, Math.min(t, this.duration));
    for (const { car, shape, data } of Object.values(this.cars)) {
      const [x, y, heading, speed] = this.stateAt(data, this.t);
      car.setAttribute('transform', `translate(${this.px(x).toFixed(2)} ${this.py(y).toFixed(2)})`);
      shape.setAttribute('transform', `rotate(${((-heading * 180) / Math.PI).toFixed(2)})`);
      car.dataset.x = x.toFixed(4);
      car.dataset.y = y.toFixed(4);
      car.dataset.speed = speed.toFixed(3);
    }
    this.svg.dataset.t = this.t.toFixed(3);
    if (this.duration > 0) this.slider.value = String(Math.round((this.t / this.duration) * Number(this.slider.max)));
    this.label.textContent = `t = ${this.t.toFixed(2)} s`;
  }

  toggle() {
    if (this.playing) this.pause();
    else this.play();
  }

  play() {
    if (this.duration <= 0) return;
    if (this.t >= this.duration) this.setTime(0);
    this.playing = true;
    this.button.textContent = 'Pause';
    let last = performance.now();
    const tick = (now) => {
      if (!this.playing) return;
      this.setTime(this.t + (now - last) / 1000);
      last = now;
      if (this.t >= this.duration) {
        this.pause();
        return;
      }
      this.frame = requestAnimationFrame(tick);
    };
    this.frame = requestAnimationFrame(tick);
  }

  pause() {
    this.playing = false;
    if (this.frame !== null) cancelAnimationFrame(this.frame);
    this.frame = null;
    this.button.textContent = 'Play';
  }
}
