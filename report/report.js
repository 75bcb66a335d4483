// The mlrobot report page: the 3D view (three.js), the plots (uPlot) and the summary, drawn from
// the JSON in <script id="mlrobot-data"> (src/report.cpp writes it; its layout is documented
// there and in include/mixedloop/report.hpp). This file is glue: the drawing is the libraries'.
//
// For tests and scripts: window.mlrobotReport = {data, setFrame(i), setStep(s), frame(), play(),
// pause(), dumpPlots()}; document.body's data-state is "ready" once the first frame is drawn, and
// data-frame / data-step / data-frames-drawn follow the animation. The URL fragment takes
// step=N (open at step N), play (start playing) and dump (write every plot's series, for every
// choice of its list, into <script id="mlrobot-plotted">).

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const LOOP_COLOURS = ['#d95f02', '#1b9e77', '#7570b3', '#e7298a', '#66a61e', '#e6ab02', '#a6761d'];
const POINT_COLOURS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#8c564b', '#17becf', '#bcbd22'];
const SERIES_COLOURS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b'];
const LINK_COLOUR = '#5a6778';

const data = JSON.parse(document.getElementById('mlrobot-data').textContent);
const meta = data.meta;
const model = meta.model;
const nframes = data.steps.length;
const nj = model.joints.length;
const L = meta.geometry_layout;

let frame = 0;
let playing = false;
let framesDrawn = 0;
const listeners = [];  // called with the frame index when it changes

function fragment() {
  const out = {};
  for (const part of location.hash.replace(/^#/, '').split('&')) {
    if (!part) continue;
    const [k, v] = part.split('=');
    out[decodeURIComponent(k)] = v === undefined ? true : decodeURIComponent(v);
  }
  return out;
}

function fmt(x) {
  if (x === null || x === undefined || Number.isNaN(x)) return '-';
  if (x === 0) return '0';
  const a = Math.abs(x);
  return a >= 1e-3 && a < 1e6 ? String(Number(x.toPrecision(6))) : x.toExponential(4);
}

/// An axis tick: 4 significant digits, exponents outside [1e-3, 1e5).
function tick(v) {
  if (v === null || v === undefined) return '';
  if (v === 0) return '0';
  const a = Math.abs(v);
  return a >= 1e-3 && a < 1e5 ? String(Number(v.toPrecision(4))) : v.toExponential(1);
}

/// The frame index of `step` (the nearest kept step).
function frameOfStep(step) {
  let best = 0;
  for (let i = 0; i < nframes; ++i)
    if (Math.abs(data.steps[i] - step) < Math.abs(data.steps[best] - step)) best = i;
  return best;
}

// ---------------------------------------------------------------------------------------------
// Header, status, summary

function header() {
  document.getElementById('title').textContent = meta.name;
  const st = meta.status;
  const status = document.getElementById('status');
  if (st.complete) {
    status.textContent = `Complete: ${st.steps_complete} of ${st.steps} steps.`;
  } else {
    status.className = 'stopped';
    status.textContent = `Stopped at step ${st.stopped_at_step}: ${st.steps_complete} of ${st.steps} steps are complete ` +
        `and shown here. ${st.why}`;
  }
  const t = meta.thinning;
  document.getElementById('source').textContent =
      `${meta.config}; mlrobot ${meta.mlrobot_version}; units: length ${meta.units.length}, angle ${meta.units.angle}; ` +
      `vectors in the ${meta.frame} frame in the tables (the view is in the base frame); ` +
      `${nframes} frames` + (t.every > 1 ? ` (${t.rule}: k = ${t.every})` : ' (every step)') + '.';
}

function summary() {
  const s = meta.summary;
  const table = document.getElementById('summary');
  table.innerHTML = '<tr><th>quantity</th><th>of</th><th>value</th><th>step</th><th></th></tr>';
  const row = (what, e) => {
    const tr = document.createElement('tr');
    const cells = [what, e.name, fmt(e.value), e.step > 0 ? String(e.step) : '-'];
    cells.forEach((c, i) => {
      const td = document.createElement('td');
      td.textContent = c;
      if (i >= 2) td.className = 'num';
      tr.appendChild(td);
    });
    const td = document.createElement('td');
    if (e.step > 0) {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = 'show';
      b.addEventListener('click', () => { pause(); setFrame(frameOfStep(e.step)); });
      td.appendChild(b);
    }
    tr.appendChild(td);
    tr.dataset.quantity = what;
    table.appendChild(tr);
  };
  for (const e of s.peak_effort) row('peak |effort|', e);
  row('smallest sigma_min / sigma_max', s.min_sigma);
  row('largest closure residual', s.max_residual);
  row('largest |wrench_imbalance|', s.max_wrench_imbalance);
  row('largest |power_residual|', s.max_power_residual);
}

// ---------------------------------------------------------------------------------------------
// The 3D view

function vertexOffset(v) { return v < 2 * nj ? 3 * v : L.link_origin + 3 * (v - 2 * nj); }

function vec(g, offset) { return new THREE.Vector3(g[offset], g[offset + 1], g[offset + 2]); }

function view() {
  const box = document.getElementById('view');
  const width = box.clientWidth, height = box.clientHeight;
  const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(width, height);
  box.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color('#ffffff');
  scene.add(new THREE.AmbientLight(0xffffff, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(1, 2, 3);
  scene.add(sun);

  // The extent of the motion: every drawn vertex and point of every frame.
  const bounds = new THREE.Box3();
  const p = new THREE.Vector3();
  for (const g of data.geometry) {
    for (let v = 0; v < 2 * nj + model.links.length; ++v) {
      const o = vertexOffset(v);
      if (g[o] !== null) bounds.expandByPoint(p.set(g[o], g[o + 1], g[o + 2]));
    }
    for (let i = 0; i < model.points.length; ++i) {
      const o = L.point + 3 * i;
      bounds.expandByPoint(p.set(g[o], g[o + 1], g[o + 2]));
    }
  }
  const centre = bounds.getCenter(new THREE.Vector3());
  const extent = bounds.getSize(new THREE.Vector3());
  const size = Math.max(extent.x, extent.y, extent.z) || 1;
  const planar = extent.z <= 1e-6 * size;

  const camera = new THREE.PerspectiveCamera(40, width / height, size * 1e-3, size * 100);
  // Planar: the extent fills the view; spatial: the bounding sphere does (seen from any side).
  const radius0 = bounds.getBoundingSphere(new THREE.Sphere()).radius || size;
  const distance = planar ? 1.05 * size / (2 * Math.tan(THREE.MathUtils.degToRad(20)))
                          : 0.75 * radius0 / Math.sin(THREE.MathUtils.degToRad(20));
  if (planar) {
    camera.up.set(0, 1, 0);
    camera.position.copy(centre).add(new THREE.Vector3(0.15, -0.25, 1).normalize().multiplyScalar(distance));
  } else {
    camera.up.set(0, 0, 1);
    camera.position.copy(centre).add(new THREE.Vector3(1, -1.4, 0.9).normalize().multiplyScalar(distance));
  }
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();
  scene.add(new THREE.AxesHelper(0.2 * size));

  // Links: a cylinder per segment, in the colour of its loop.
  const radius = 0.008 * size;
  const unitY = new THREE.Vector3(0, 1, 0);
  const cylinder = new THREE.CylinderGeometry(1, 1, 1, 12);
  const segments = model.segments.map(([a, b, link, loop]) => {
    const colour = loop >= 0 ? LOOP_COLOURS[loop % LOOP_COLOURS.length] : LINK_COLOUR;
    const mesh = new THREE.Mesh(cylinder, new THREE.MeshStandardMaterial({color: colour, roughness: 0.6}));
    const r = loop >= 0 ? 1.6 * radius : radius;
    mesh.userData = {a, b, r};
    scene.add(mesh);
    return mesh;
  });

  // Joints: spheres (larger for driven joints, in the loop's colour for loop joints), axes as arrows.
  const sphere = new THREE.SphereGeometry(1, 16, 12);
  const joints = model.joints.map((j, i) => {
    const loopIndex = model.loops.findIndex(l => l.joints.includes(i));
    const colour = j.type === 'fixed' ? '#aaaaaa' : loopIndex >= 0 ? LOOP_COLOURS[loopIndex % LOOP_COLOURS.length] : '#333333';
    const mesh = new THREE.Mesh(sphere, new THREE.MeshStandardMaterial({color: colour, roughness: 0.4}));
    mesh.scale.setScalar((j.driven ? 3.2 : 2.4) * radius);
    scene.add(mesh);
    let arrow = null;
    if (j.type !== 'fixed') {
      arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.12 * size, 0x222222,
                                    0.03 * size, 0.015 * size);
      scene.add(arrow);
    }
    return {mesh, arrow};
  });

  // Points of interest and their traces over the kept frames.
  const points = model.points.map((pt, i) => {
    const colour = POINT_COLOURS[i % POINT_COLOURS.length];
    const mesh = new THREE.Mesh(sphere, new THREE.MeshStandardMaterial({color: colour}));
    mesh.scale.setScalar(2 * radius);
    scene.add(mesh);
    const trace = new Float32Array(3 * nframes);
    data.geometry.forEach((g, f) => trace.set([g[L.point + 3 * i], g[L.point + 3 * i + 1], g[L.point + 3 * i + 2]], 3 * f));
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(trace, 3));
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({color: colour}));
    scene.add(line);
    return {mesh, line};
  });

  // Reaction forces (parent on child, at the joint's origin), scaled to the largest of the run.
  let fmax = 0;
  for (const g of data.geometry)
    for (let j = 0; j < nj; ++j) fmax = Math.max(fmax, vec(g, L.joint_force + 3 * j).length());
  const forces = model.joints.map(() => {
    const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 1, 0xc01010);
    arrow.visible = false;
    scene.add(arrow);
    return arrow;
  });

  const showForces = document.getElementById('show-forces');
  const showTraces = document.getElementById('show-traces');
  const showAxes = document.getElementById('show-axes');

  function place(f) {
    const g = data.geometry[f];
    for (const s of segments) {
      const a = vec(g, vertexOffset(s.userData.a)), b = vec(g, vertexOffset(s.userData.b));
      const d = b.clone().sub(a);
      const len = d.length();
      s.visible = len > 1e-9 * size;
      if (!s.visible) continue;
      s.position.copy(a).addScaledVector(d, 0.5);
      s.quaternion.setFromUnitVectors(unitY, d.divideScalar(len));
      s.scale.set(s.userData.r, len, s.userData.r);
    }
    joints.forEach((j, i) => {
      const o = vec(g, L.joint_origin + 3 * i);
      j.mesh.position.copy(o);
      if (j.arrow) {
        j.arrow.visible = showAxes.checked;
        j.arrow.position.copy(o);
        j.arrow.setDirection(vec(g, L.joint_axis + 3 * i).normalize());
      }
    });
    points.forEach((pt, i) => {
      pt.mesh.position.copy(vec(g, L.point + 3 * i));
      pt.line.visible = showTraces.checked;
    });
    forces.forEach((arrow, j) => {
      const force = vec(g, L.joint_force + 3 * j);
      const n = force.length();
      arrow.visible = showForces.checked && fmax > 0 && n > 1e-12 * fmax;
      if (!arrow.visible) return;
      const len = 0.3 * size * n / fmax;
      arrow.position.copy(vec(g, L.joint_origin + 3 * j));
      arrow.setDirection(force.divideScalar(n));
      arrow.setLength(len, Math.min(0.04 * size, 0.4 * len), Math.min(0.02 * size, 0.2 * len));
    });
  }

  for (const box of [showForces, showTraces, showAxes]) box.addEventListener('change', () => place(frame));
  listeners.push(place);

  const legend = document.getElementById('legend');
  model.loops.forEach((l, i) => {
    const d = document.createElement('div');
    d.innerHTML = `<span class="swatch" style="background:${LOOP_COLOURS[i % LOOP_COLOURS.length]}"></span>`;
    d.appendChild(document.createTextNode(`loop '${l.name}' (cut joint '${model.joints[l.cut_joint].name}')`));
    legend.appendChild(d);
  });
  model.points.forEach((pt, i) => {
    const d = document.createElement('div');
    d.innerHTML = `<span class="swatch" style="background:${POINT_COLOURS[i % POINT_COLOURS.length]}"></span>`;
    d.appendChild(document.createTextNode(`point '${pt.name}' on link '${model.links[pt.link].name}', and its trace`));
    legend.appendChild(d);
  });
  const note = document.createElement('div');
  note.textContent = 'larger spheres: driven joints; arrows: joint axes (z), reaction forces in red';
  legend.appendChild(note);

  place(frame);
  const render = () => { renderer.render(scene, camera); ++framesDrawn; };
  render();
  const rect = box.getBoundingClientRect();
  document.body.dataset.viewRect = [rect.left + window.scrollX, rect.top + window.scrollY, rect.width, rect.height]
      .map(Math.round).join(',');
  return render;
}

// ---------------------------------------------------------------------------------------------
// Plots

function unitOf(table, column, row) {
  const len = meta.units.length;
  const theta = table === 'joints' && data.meta.tables.joints.labels[row][1] === 'theta';
  const units = {
    q: theta ? meta.units.angle : len, qd: theta ? 'rad/s' : `${len}/s`, qdd: theta ? 'rad/s^2' : `${len}/s^2`,
    '': len, v: `${len}/s`, a: `${len}/s^2`, w: 'rad/s', alpha: 'rad/s^2', f: 'force', m: 'force ' + len,
    residual: len, time: 's',
  };
  return units[column] !== undefined ? units[column] : '';
}

/// The columns of a table grouped into plots: x, y, z components of one vector (x / y / z,
/// vx / vy / vz, alpha_x / alpha_y / alpha_z, fx / fy / fz) share a plot, every other column has
/// its own; `time` is the x axis, not a plot.
function plotGroups(columns, codes) {
  const groups = [];
  const taken = new Set();
  for (const c of columns) {
    if (taken.has(c) || c === 'time' || (codes && c in codes)) continue;  // a text column: not a plot
    const m = /^(.*?)(_?)([xyz])$/.exec(c);
    if (m) {
      const parts = ['x', 'y', 'z'].map(a => m[1] + m[2] + a);
      if (parts.every(p => columns.includes(p))) {
        parts.forEach(p => taken.add(p));
        groups.push({key: m[1], columns: parts});
        continue;
      }
    }
    taken.add(c);
    groups.push({key: c, columns: [c]});
  }
  return groups;
}

/// The x values of the plots: the time column where the tables have one, else the step.
const xAxis = (() => {
  const t = meta.tables.joints.number_columns.indexOf('time');
  if (t < 0) return {label: 'step', values: data.steps.slice()};
  const cols = meta.tables.joints.number_columns.length;
  return {label: 'time (s)', values: data.tables.joints.map(v => v[t]), column: t, cols};
})();

/// The series of column `c` of row `r` of `table` over the kept frames.
function series(table, r, c) {
  const cols = meta.tables[table].number_columns.length;
  return data.tables[table].map(v => v[r * cols + c]);
}

const plots = [];  // every uPlot instance shown, with what it holds

/// A card's own plots: `mine` is emptied (its plots destroyed and dropped from `plots`), or gets
/// one more (shown in `plots` too).
function dropPlots(mine) {
  for (const p of mine) { p.u.destroy(); plots.splice(plots.indexOf(p), 1); }
  mine.length = 0;
}
function keepPlot(mine, entry) {
  mine.push(entry);
  plots.push(entry);
}

function stepMarker(u) {
  const x = u.valToPos(xAxis.values[frame], 'x', true);
  const ctx = u.ctx;
  ctx.save();
  ctx.strokeStyle = 'rgba(200, 30, 30, 0.7)';
  ctx.lineWidth = 1.5 * (window.devicePixelRatio || 1);
  ctx.beginPath();
  ctx.moveTo(x, u.bbox.top);
  ctx.lineTo(x, u.bbox.top + u.bbox.height);
  ctx.stroke();
  ctx.restore();
}

function makePlot(target, title, names, ys, opts) {
  const width = Math.max(300, Math.floor((document.getElementById('plots').clientWidth - 40) / 3));
  const u = new uPlot({
    title, width, height: 200,
    scales: {x: {time: false}, y: opts.log ? {distr: 3} : {}},
    series: [{label: xAxis.label}].concat(names.map((n, i) => ({
      label: n, stroke: opts.colours ? opts.colours[i] : SERIES_COLOURS[i % SERIES_COLOURS.length], width: 1.5,
      dash: opts.dashed && opts.dashed[i] ? [6, 4] : undefined,
      points: {show: nframes <= 60},
    }))),
    axes: [{label: xAxis.label}, {size: 64, values: (self, ticks) => ticks.map(tick)}],
    hooks: {draw: [stepMarker]},
    legend: {live: true},
  }, [xAxis.values].concat(ys), target);
  u.over.addEventListener('click', () => {
    const idx = u.cursor.idx;
    if (idx !== null && idx !== undefined) { pause(); setFrame(idx); }
  });
  return u;
}

/// A card: a list of the table's rows (a joint, a point, a link, a loop) and a plot per group of
/// its columns for the row picked.
function tableCard(table, heading, rowText) {
  const t = meta.tables[table];
  if (t.labels.length === 0) return;
  const card = document.createElement('div');
  card.className = 'card';
  card.dataset.table = table;
  const head = document.createElement('div');
  head.className = 'card-head';
  const h = document.createElement('h3');
  h.textContent = heading;
  const select = document.createElement('select');
  select.dataset.table = table;
  t.labels.forEach((labels, r) => {
    const o = document.createElement('option');
    o.value = String(r);
    o.textContent = rowText(labels, r);
    select.appendChild(o);
  });
  head.append(h, select);
  const body = document.createElement('div');
  body.className = 'card-plots';
  card.append(head, body);
  document.getElementById('plots').appendChild(card);
  const mine = [];
  const draw = () => {
    dropPlots(mine);
    const r = Number(select.value);
    for (const g of plotGroups(t.number_columns, t.codes)) {
      const cols = g.columns.map(c => t.number_columns.indexOf(c));
      const ys = cols.map(c => series(table, r, c));
      const names = g.columns.slice();
      const opts = {};
      if (g.key === 'sigma_min') {
        ys.push(ys[0].map(() => meta.dead_point_tolerance));
        names.push('dead-point tolerance');
        opts.log = ys[0].every(v => v === null || v > 0);
        opts.colours = [SERIES_COLOURS[0], '#c01010'];
        opts.dashed = [false, true];
      }
      if (ys.every(s => s.every(v => v === null))) continue;  // an empty column (a fixed joint's effort)
      const unit = unitOf(table, g.key, r);
      let title = (g.columns.length > 1 ? (g.key || 'position') : g.key) + (unit ? ` (${unit})` : '');
      if (g.key === 'sigma_min') title = 'sigma_min / sigma_max' + (opts.log ? ' (log scale)' : '');
      const div = document.createElement('div');
      body.appendChild(div);
      const u = makePlot(div, title, names, ys, opts);
      keepPlot(mine, {u, table, row: r, label: t.labels[r], columns: g.columns, names});
    }
  };
  select.addEventListener('change', draw);
  draw();
  return {select, draw};
}

function effortCard() {
  const t = meta.tables.reactions;
  const c = t.number_columns.indexOf('effort'), cs = t.number_columns.indexOf('effort_s');
  const names = [], ys = [];
  model.joints.forEach((j, r) => {
    if (!j.driven) return;
    if (j.type === 'cylindrical') {
      names.push(`${j.name} (torque)`, `${j.name} (force)`);
      ys.push(series('reactions', r, c), series('reactions', r, cs));
    } else {
      names.push(j.name);
      ys.push(series('reactions', r, c));
    }
  });
  if (names.length === 0) return;
  const card = document.createElement('div');
  card.className = 'card';
  card.dataset.table = 'efforts';
  const h = document.createElement('h3');
  h.textContent = 'Efforts of the driven joints (reactions.csv, effort: torque of a revolute joint, force of a prismatic one)';
  const body = document.createElement('div');
  body.className = 'card-plots';
  card.append(h, body);
  document.getElementById('plots').appendChild(card);
  const div = document.createElement('div');
  body.appendChild(div);
  const u = makePlot(div, 'effort of each driven joint', names, ys, {});
  plots.push({u, table: 'reactions', row: null, label: null, columns: ['effort'], names});
}

/// The thesis's comparison (mlrobot compare): per actuator of either robot, its effort in the
/// mixed-loop robot and in the open-loop equivalent over the frames, and a table of peak and RMS
/// efforts over every complete step.
function compareCard() {
  const c = meta.compare;
  if (!c || c.actuators.length === 0) return null;
  const card = document.createElement('div');
  card.className = 'card';
  card.dataset.table = 'compare';
  const head = document.createElement('div');
  head.className = 'card-head';
  const h = document.createElement('h3');
  h.textContent = 'Comparison with the open-loop robot (mlrobot compare): the same motion, each loop removed and ' +
                  'the joints it drove actuated directly' +
                  (c.dropped_links.length ? `; links dropped: ${c.dropped_links.join(', ')} (mass ${fmt(c.dropped_mass)})` : '');
  const select = document.createElement('select');
  select.dataset.table = 'compare';
  c.actuators.forEach((a, i) => {
    const o = document.createElement('option');
    o.value = String(i);
    o.textContent = `${a.name} (${a.correspondence}; ${a.mixed && a.open ? 'both robots' : a.mixed ? 'mixed-loop robot' : 'open-loop robot'})`;
    select.appendChild(o);
  });
  head.append(h, select);
  const table = document.createElement('table');
  table.className = 'compare';
  const cell = (tag, text) => { const e = document.createElement(tag); e.textContent = text; return e; };
  const tr0 = document.createElement('tr');
  for (const t of ['actuator', 'compared as', 'mixed-loop peak |effort| (step)', 'mixed-loop RMS',
                   'open-loop peak |effort| (step)', 'open-loop RMS'])
    tr0.appendChild(cell('th', t));
  table.appendChild(tr0);
  const peak = s => (s ? `${fmt(s.peak)} (${s.peak_step})` : '\u2014');
  for (const a of c.actuators) {
    const tr = document.createElement('tr');
    for (const t of [a.name, a.correspondence, peak(a.summary_mixed), a.summary_mixed ? fmt(a.summary_mixed.rms) : '\u2014',
                     peak(a.summary_open), a.summary_open ? fmt(a.summary_open.rms) : '\u2014'])
      tr.appendChild(cell('td', t));
    table.appendChild(tr);
  }
  const body = document.createElement('div');
  body.className = 'card-plots';
  card.append(head, table, body);
  document.getElementById('plots').appendChild(card);
  const mine = [];
  const draw = () => {
    dropPlots(mine);
    const i = Number(select.value);
    const names = [], ys = [], dashed = [];
    if (c.actuators[i].mixed) { names.push('mixed-loop robot'); ys.push(data.compare_mixed.map(v => v[i])); dashed.push(false); }
    if (c.actuators[i].open) { names.push('open-loop robot'); ys.push(data.compare_open.map(v => v[i])); dashed.push(true); }
    const div = document.createElement('div');
    body.appendChild(div);
    const u = makePlot(div, `effort of ${c.actuators[i].name} in each robot`, names, ys, {dashed});
    keepPlot(mine, {u, table: 'compare', row: i, label: [c.actuators[i].name, c.actuators[i].correspondence],
                    columns: ['effort_mixed', 'effort_open'], names});
  };
  select.addEventListener('change', draw);
  draw();
  return {select, draw};
}

let cards = [];

function allPlots() {
  effortCard();
  const compare = compareCard();
  const joint = name => model.joints.find(j => j.name === name);
  cards = [
    tableCard('joints', 'Joint variables, rates and accelerations (joints.csv)', (l) => {
      const j = joint(l[0]);
      return `${l[0]} ${l[1]} (${j && j.driven ? 'driven' : 'unknown'})`;
    }),
    tableCard('reactions', 'Reactions: force and moment of the parent on the child, and the effort (reactions.csv)',
              (l) => { const j = joint(l[0]); return `${l[0]} (${j ? j.type : ''}${j && j.driven ? ', driven' : ''})`; }),
    tableCard('points', 'Points of interest: position, velocity, acceleration (points.csv)', (l) => `${l[0]} on link ${l[1]}`),
    tableCard('links', 'Links: angular velocity and acceleration (links.csv)', (l) => l[0]),
    tableCard('solver', 'Solver: iterations, closure residual, sigma_min / sigma_max of the loop Jacobian, ' +
              'the dynamics self-checks (solver.csv)', (l) => (l[0] === '' ? '(no loop)' : `loop ${l[0]}`)),
    compare,
  ].filter(c => c);
}

/// Every card's plots for every choice of its list, as the plots hold them (uPlot's data).
function dumpPlots() {
  const out = [];
  const take = () => {
    for (const p of plots)
      if (!out.some(o => o.u === p.u)) out.push({u: p.u, table: p.table, row: p.row, label: p.label, names: p.names,
                                                x: Array.from(p.u.data[0]), ys: p.u.data.slice(1).map(a => Array.from(a))});
  };
  take();
  for (const c of cards) {
    const keep = c.select.value;
    for (const o of c.select.options) {
      c.select.value = o.value;
      c.draw();
      take();
    }
    c.select.value = keep;
    c.draw();
  }
  // -0 as "-0": JSON.stringify would write 0, and the numbers are compared bit for bit.
  const json = JSON.stringify({x_label: xAxis.label, plots: out.map(({u, ...rest}) => rest)},
                              (k, v) => (Object.is(v, -0) ? '-0' : v));
  document.getElementById('mlrobot-plotted').textContent = json;
  return json;
}

// ---------------------------------------------------------------------------------------------
// Animation

function setFrame(f) {
  frame = Math.max(0, Math.min(nframes - 1, f | 0));
  document.getElementById('slider').value = String(frame);
  document.getElementById('step-label').textContent =
      `step ${data.steps[frame]}` + (xAxis.column !== undefined ? `, t = ${fmt(xAxis.values[frame])} s` : '') +
      ` (frame ${frame + 1} of ${nframes})`;
  document.body.dataset.frame = String(frame);
  document.body.dataset.step = String(data.steps[frame]);
  for (const l of listeners) l(frame);
  // The plots' step markers: at once when paused, a few times a second while playing (redrawing
  // every plot on every frame of a long run would slow the animation down).
  const now = performance.now();
  if (!playing || now - lastPlotRedraw > 250) {
    lastPlotRedraw = now;
    for (const p of plots) p.u.redraw(false, false);
  }
}

let lastPlotRedraw = -Infinity;

function setStep(step) { setFrame(frameOfStep(step)); }

function play() {
  if (nframes < 2) return;
  playing = true;
  document.getElementById('play').textContent = 'Pause';
}

function pause() {
  const was = playing;
  playing = false;
  document.getElementById('play').textContent = 'Play';
  if (was) setFrame(frame);
}

export function start() {
  header();
  summary();
  window.mlrobotReport = {data, setFrame: () => {}, setStep: () => {}, frame: () => 0, play: () => {},
                          pause: () => {}, dumpPlots: () => '{"plots": []}'};
  if (nframes === 0) {  // a run that stopped on step 1: nothing to draw or plot
    document.getElementById('mechanism').hidden = true;
    document.getElementById('plots-section').hidden = true;
    document.body.dataset.state = 'ready';
    return;
  }
  // Without WebGL the plots and the summary still work; the view says why it is missing.
  let render = () => {};
  try {
    render = view();
  } catch (e) {
    const box = document.getElementById('view');
    box.textContent = `The 3D view could not start (${e && e.message ? e.message : e}); the plots and the summary do not need it.`;
    document.body.dataset.viewError = String(e && e.message ? e.message : e);
  }
  allPlots();
  const slider = document.getElementById('slider');
  slider.max = String(nframes - 1);
  slider.addEventListener('input', () => { pause(); setFrame(Number(slider.value)); });
  const speed = document.getElementById('speed');
  const base = Math.min(60, Math.max(2, Math.round(nframes / 10)));  // the run in about 10 s
  for (const k of [0.25, 0.5, 1, 2, 4]) {
    const o = document.createElement('option');
    o.value = String(base * k);
    o.textContent = `${base * k} frames/s`;
    if (k === 1) o.selected = true;
    speed.appendChild(o);
  }
  document.getElementById('play').addEventListener('click', () => (playing ? pause() : play()));

  let last = null, carry = 0;
  const tick = (now) => {
    if (playing && last !== null) {
      carry += (now - last) / 1000 * Number(speed.value);
      if (carry >= 1) {
        const n = Math.floor(carry);
        carry -= n;
        setFrame((frame + n) % nframes);
      }
    }
    last = now;
    render();
    document.body.dataset.framesDrawn = String(framesDrawn);
    requestAnimationFrame(tick);
  };

  const f = fragment();
  setFrame(f.step !== undefined ? frameOfStep(Number(f.step)) : 0);
  render();
  window.mlrobotReport = {data, setFrame, setStep, frame: () => frame, play, pause, dumpPlots};
  if (f.dump) dumpPlots();
  if (f.play) play();
  window.addEventListener('hashchange', () => {
    const g = fragment();
    if (g.step !== undefined) { pause(); setStep(Number(g.step)); }
    if (g.play) play();
  });
  document.body.dataset.state = 'ready';
  requestAnimationFrame(tick);
}
