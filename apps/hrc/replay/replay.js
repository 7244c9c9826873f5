// The hrc replay page's script (docs/trace.md). It reads the trial data that
// `hrc replay` put into #hrc-data, builds the field and the panels, and
// animates them on one clock. No network, no libraries.
//
// Model: positions come from keyframes (every step and event record carries
// both agents' positions, exact at its time) interpolated linearly; the
// discrete state (targets, waits, task states, the robot's plan, counters)
// is a snapshot after each event or re-plan record; the belief is the last
// step record's. Rendering at time t looks these up by binary search, and
// touches the DOM's discrete parts only when the snapshot or step changes,
// so a frame costs a few attribute writes per panel.
'use strict';

// Never a page that silently shows nothing: an error is shown on the page
// (and stays an uncaught error in the console).
window.addEventListener('error', (e) => {
  const box = document.getElementById('error');
  box.hidden = false;
  box.textContent = 'hrc replay: this page cannot show the trial: ' + e.message;
});

(function () {
  const SVGNS = 'http://www.w3.org/2000/svg';
  const EPS = 1e-9;

  function el(name, attrs, parent) {
    const e = document.createElementNS(SVGNS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function html(tag, cls, parent, text) {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
  const fmt = (x) => x.toFixed(2);
  const pct = (p) => (100 * p).toFixed(p >= 0.995 || p < 0.005 ? 0 : 1) + '%';

  // The last index i with a[i] <= x (-1 if none); a sorted ascending.
  function lastAtOrBefore(a, x) {
    let lo = 0, hi = a.length - 1, ans = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (a[mid] <= x) { ans = mid; lo = mid + 1; } else { hi = mid - 1; }
    }
    return ans;
  }

  const data = JSON.parse(document.getElementById('hrc-data').textContent);
  const layout = data.layout;
  const tasks = layout.tasks;
  const nt = tasks.length;
  const ids = tasks.map((t) => t.id);
  const taskName = (i) => (i >= 0 ? ids[i] : '-');
  const who = { human: 'H', robot: 'R', both: 'H+R' };

  // ---- the field's frame: the square [lo, hi]^2 holding every point, y up.
  const S = 48;  // SVG user units per layout unit
  let lo = 0, hi = 10;
  const fit = (x, y) => { lo = Math.min(lo, x, y); hi = Math.max(hi, x, y); };
  fit(layout.human[0], layout.human[1]);
  fit(layout.robot[0], layout.robot[1]);
  for (const t of tasks) fit(t.pos[0], t.pos[1]);
  for (const tr of data.traces)
    for (const arr of [tr.keys.h, tr.keys.r])
      for (let i = 0; i < arr.length; i += 2) fit(arr[i], arr[i + 1]);
  lo = Math.floor(lo); hi = Math.ceil(hi);
  const M = { left: 34, top: 26, right: 14, bottom: 28 };
  const side = (hi - lo) * S;
  const W = M.left + side + M.right, H = M.top + side + M.bottom;
  const X = (x) => M.left + (x - lo) * S;
  const Y = (y) => M.top + (hi - y) * S;
  const R = 0.28 * S;  // marker radius

  // ---- one trace's model -------------------------------------------------
  function buildModel(tr) {
    const m = { tr };
    const kt = Float64Array.from(tr.keys.t);
    const K = kt.length;
    const hx = new Float64Array(K), hy = new Float64Array(K), rx = new Float64Array(K), ry = new Float64Array(K);
    const hc = new Float64Array(K), rc = new Float64Array(K);  // cumulative path length [user units]
    for (let i = 0; i < K; i++) {
      hx[i] = X(tr.keys.h[2 * i]); hy[i] = Y(tr.keys.h[2 * i + 1]);
      rx[i] = X(tr.keys.r[2 * i]); ry[i] = Y(tr.keys.r[2 * i + 1]);
      if (i > 0) {
        hc[i] = hc[i - 1] + Math.hypot(hx[i] - hx[i - 1], hy[i] - hy[i - 1]);
        rc[i] = rc[i - 1] + Math.hypot(rx[i] - rx[i - 1], ry[i] - ry[i - 1]);
      }
    }
    Object.assign(m, { kt, K, hx, hy, rx, ry, hc, rc });
    m.end = Math.max(kt[K - 1], tr.result.completion_time || 0);

    // Steps and the belief.
    const st = Float64Array.from(tr.steps.t);
    m.st = st;
    m.belief = tr.steps.belief;  // null: this robot keeps none
    m.stepHT = tr.steps.ht; m.stepHW = tr.steps.hw;
    if (m.belief) {
      // MAP goal per step (first of the largest, layout order, as the robot's
      // map_goal), whether it is wrong (the human moves to another task), and
      // the running tallies the two error rates are made of (steps after t = 0;
      // docs/model.md §7.1): the MAP goal wrong, the target's probability below 0.5.
      const ns = st.length;
      m.map = new Int32Array(ns); m.wrong = new Uint8Array(ns);
      m.counted = new Int32Array(ns); m.errors = new Int32Array(ns); m.beliefErrors = new Int32Array(ns);
      for (let k = 0; k < ns; k++) {
        const b = m.belief[k];
        let best = -1;
        for (let g = 0; g < b.length; g++) if (b[g] > 0 && (best < 0 || b[g] > b[best])) best = g;
        m.map[k] = best;
        const moving = tr.steps.ht[k] >= 0 && !tr.steps.hw[k];
        const counts = k > 0 && moving;
        m.wrong[k] = moving && best !== tr.steps.ht[k] ? 1 : 0;
        m.counted[k] = (k > 0 ? m.counted[k - 1] : 0) + (counts ? 1 : 0);
        m.errors[k] = (k > 0 ? m.errors[k - 1] : 0) + (counts && m.wrong[k] ? 1 : 0);
        m.beliefErrors[k] = (k > 0 ? m.beliefErrors[k - 1] : 0) + (counts && b[tr.steps.ht[k]] < 0.5 ? 1 : 0);
      }
    }

    // Snapshots of the discrete state after each event / re-plan record.
    // Task state: 0 pending, 1 the human waits on it, 2 the robot waits, 3
    // done by the human, 4 by the robot, 5 by both.
    const s = {
      hT: -1, rT: -1, hW: false, rW: false, task: new Uint8Array(nt), doneAt: new Float64Array(nt).fill(NaN),
      planR: [], planH: [], contested: 0, completed: 0, replans: 0, picks: 0, log: 0, lastHumanAt: -1,
    };
    const snapT = [0], snaps = [clone(s)];
    const log = [];  // {t, cls, text}
    function clone(x) {
      return Object.assign({}, x, { task: x.task.slice(), doneAt: x.doneAt.slice() });
    }
    const firstUndone = (seq) => { for (const t of seq) if (s.task[t] < 3) return t; return -1; };
    const seqText = (seq) => { const left = seq.filter((t) => s.task[t] < 3).map(taskName); return left.length ? left.join(' \u2192 ') : 'nothing'; };
    for (const rec of tr.records) {
      const t = rec[0], kind = rec[1];
      let cls = 'k-' + kind, text = '';
      if (kind === 'replan') {
        const [, , hf, status, hseq, rseq, makespan, reason, counted] = rec;
        const before = firstUndone(s.planH);
        if (counted) s.replans++;
        let why;
        switch (reason) {
          case 'initial': why = 'initial plan'; break;
          case 'start': why = 'at the start'; break;
          case 'human_arrived': why = 'H arrived at ' + taskName(s.lastHumanAt); break;
          case 'human_picked': why = 'H picked ' + taskName(hf); break;
          case 'tasks_completed': why = 'its sequence ran out'; break;
          case 'deadlock': why = 'deadlock'; break;
          case 'step': {
            const k = lastAtOrBefore(st, t + EPS);
            const b = m.belief && k >= 0 ? m.belief[k] : null;
            why = 'MAP goal ' + taskName(hf) + (b ? ' (' + pct(b[hf]) + ')' : '') + ' over planned ' + taskName(before) +
                  (b && before >= 0 ? ' (' + pct(b[before]) + ')' : '');
            break;
          }
          default: why = reason;
        }
        if (status === 'infeasible') {
          text = (counted ? 're-plan' : 'plan') + ' (' + why + '): infeasible, plan kept';
        } else {
          s.planR = rseq; s.planH = hseq;
          if (!s.rW && rseq.length === 0) s.rT = -1;  // the engine stops a robot given nothing
          text = (counted ? 're-plan' : 'plan') + ' (' + why + '): R ' + seqText(rseq) + ' \u00b7 H ' + seqText(hseq) +
                 (makespan !== null ? ' \u00b7 ends ' + fmt(makespan) + ' s' : '');
        }
      } else {
        const task = rec[2], by = rec[3];
        switch (kind) {
          case 'human_target':
            s.hT = task; s.hW = false; s.picks++;
            text = 'H picks ' + taskName(task);
            break;
          case 'robot_target':
            s.rT = task; s.rW = false;
            text = 'R heads for ' + taskName(task);
            break;
          case 'wait':
            if (by === 'human') { s.hW = true; s.task[task] = 1; s.lastHumanAt = task; } else { s.rW = true; s.task[task] = 2; }
            text = who[by] + ' waits at ' + taskName(task) + ' for ' + (by === 'human' ? 'R' : 'H');
            break;
          case 'complete': {
            const single = !tasks[task].joint;
            let contested = false;
            if (single && by === 'both') contested = true;
            if (single && by === 'human' && s.rT === task && !s.rW) contested = true;
            if (single && by === 'robot' && s.hT === task && !s.hW) contested = true;
            if (contested) { s.contested++; cls += ' k-contested'; }
            s.task[task] = by === 'human' ? 3 : by === 'robot' ? 4 : 5;
            s.doneAt[task] = t;
            s.completed++;
            if (by !== 'robot') s.lastHumanAt = task;
            if (s.hT === task) { s.hT = -1; s.hW = false; }
            if (s.rT === task) { s.rT = -1; s.rW = false; }
            text = who[by] + (by === 'both' ? ' complete ' : ' completes ') + taskName(task) +
                   (tasks[task].joint ? ' (joint)' : '');
            break;
          }
          case 'vanished':
            text = 'R took ' + taskName(task) + ', the human\u2019s target';
            break;
          case 'deadlock':
            for (let i = 0; i < nt; i++) if (s.task[i] === 2) s.task[i] = 0;
            text = 'deadlock: H waits at ' + taskName(task) + ', R at ' + taskName(s.rT) + '; R gives way';
            s.rW = false; s.rT = -1;
            break;
          default:
            text = kind + ' ' + taskName(task);
        }
      }
      log.push({ t, cls, text });
      s.log = log.length;
      snapT.push(t);
      snaps.push(clone(s));
    }
    m.snapT = Float64Array.from(snapT);
    m.snaps = snaps;
    m.log = log;

    // The human's movements: from each pick to its arrival, or to the moment
    // its target was taken or it picked again.
    m.segs = [];  // [t0, t1, task]
    let open = null;
    for (const rec of tr.records) {
      const kind = rec[1];
      if (kind === 'human_target') {
        if (open) { open[1] = rec[0]; m.segs.push(open); }
        open = [rec[0], Infinity, rec[2]];
      } else if (open && rec[2] === open[2] &&
                 (kind === 'complete' || kind === 'vanished' || (kind === 'wait' && rec[3] === 'human'))) {
        open[1] = rec[0]; m.segs.push(open); open = null;
      }
    }
    if (open) { open[1] = m.end; m.segs.push(open); }
    m.segStart = Float64Array.from(m.segs.map((x) => x[0]));
    return m;
  }

  // Position at time t from keyframes: the last key at or before t and the next one.
  function interp(m, xs, ys, cum, t) {
    const i = lastAtOrBefore(m.kt, t);
    if (i < 0) return [xs[0], ys[0], 0];
    if (i >= m.K - 1) return [xs[m.K - 1], ys[m.K - 1], cum[m.K - 1]];
    const t0 = m.kt[i], t1 = m.kt[i + 1];
    const u = t1 > t0 ? (t - t0) / (t1 - t0) : 1;
    return [xs[i] + u * (xs[i + 1] - xs[i]), ys[i] + u * (ys[i + 1] - ys[i]), cum[i] + u * (cum[i + 1] - cum[i])];
  }

  // Greedy label placement around markers (as hrc layouts svg does): the
  // first of eight spots that hits no marker, no earlier label, and stays in
  // the plot; else the least overlap.
  function placeLabels(items) {
    const boxes = [];
    const overlap = (a, b) => {
      const w = Math.min(a[2], b[2]) - Math.max(a[0], b[0]), h = Math.min(a[3], b[3]) - Math.max(a[1], b[1]);
      return w > 0 && h > 0 ? w * h : 0;
    };
    const add = (x, y, r) => boxes.push([x - r, y - r, x + r, y + r]);
    for (const t of tasks) add(X(t.pos[0]), Y(t.pos[1]), t.joint ? R * 1.25 : R);
    add(X(layout.human[0]), Y(layout.human[1]), R);
    add(X(layout.robot[0]), Y(layout.robot[1]), R);
    const bounds = [M.left, M.top, M.left + side, M.top + side];
    return items.map((it) => {
      const w = it.w, h = it.h, g = R + 3, d = R + 1, x = it.x, y = it.y;
      const spots = [
        [x + g, y - h / 2], [x + d, y - d - h], [x - w / 2, y - g - h], [x - w / 2, y + g],
        [x + d, y + d], [x - g - w, y - h / 2], [x - d - w, y - d - h], [x - d - w, y + d],
      ];
      let best = -1, chosen = null;
      for (const [x0, y0] of spots) {
        const b = [x0, y0, x0 + w, y0 + h];
        let cost = 0;
        for (const o of boxes) cost += overlap(b, o);
        if (b[0] < bounds[0] || b[2] > bounds[2] || b[1] < bounds[1] || b[3] > bounds[3]) cost += 4 * w * h;
        if (best < 0 || cost < best) { best = cost; chosen = b; }
        if (cost === 0) break;
      }
      boxes.push(chosen);
      return chosen;
    });
  }

  // ---- one panel's DOM ---------------------------------------------------
  function buildPanel(m, index, parent) {
    const tr = m.tr, res = tr.result;
    const p = { m, index };
    const sec = html('section', 'panel', parent);
    sec.id = 'panel' + index;
    const h2 = html('h2', '', sec);
    html('span', 'robot', h2, tr.robot + ' robot');
    html('span', 'sub', h2, tr.file + ' \u00b7 ' + tr.settings.human.model + ' human \u00b7 seed ' + tr.seed + ' \u00b7 ' +
         (res.status === 'ok' ? 'done at ' + fmt(res.completion_time) + ' s' : 'failed at ' + fmt(res.completion_time) + ' s') +
         ' \u00b7 ' + res.replans + ' re-plans');

    const svg = el('svg', { class: 'field', viewBox: '0 0 ' + W + ' ' + H, role: 'img',
      'aria-label': 'the field: tasks and both agents' }, sec);
    svg.id = 'p' + index + '-field';
    // grid, border, ticks
    const grid = el('g', { class: 'grid' }, svg);
    for (let g = lo; g <= hi; g++) {
      el('line', { x1: X(g), y1: Y(lo), x2: X(g), y2: Y(hi) }, grid);
      el('line', { x1: X(lo), y1: Y(g), x2: X(hi), y2: Y(g) }, grid);
    }
    el('rect', { class: 'border', x: X(lo), y: Y(hi), width: side, height: side }, svg);
    const every = hi - lo > 20 ? 5 : hi - lo > 10 ? 2 : 1;
    for (let g = lo; g <= hi; g++) {
      if (g % every !== 0) continue;  // ticks on multiples of `every`
      el('text', { class: 'tick', x: X(g), y: Y(lo) + 16, 'text-anchor': 'middle' }, svg).textContent = g;
      el('text', { class: 'tick', x: M.left - 6, y: Y(g) + 4, 'text-anchor': 'end' }, svg).textContent = g;
    }
    p.fclock = el('text', { class: 'fclock', x: M.left, y: 17 }, svg);
    // starts
    el('circle', { class: 'start h', cx: X(layout.human[0]), cy: Y(layout.human[1]), r: R }, svg);
    el('rect', { class: 'start r', x: X(layout.robot[0]) - R, y: Y(layout.robot[1]) - R, width: 2 * R, height: 2 * R }, svg);
    // belief halos
    p.halos = [];
    if (m.belief) {
      const g = el('g', {}, svg);
      for (const t of tasks) p.halos.push(el('circle', { class: 'halo', cx: X(t.pos[0]), cy: Y(t.pos[1]), r: 0 }, g));
    }
    // trails: the whole paths, revealed up to now by their dash pattern
    const pathD = (xs, ys) => {
      let d = 'M' + xs[0].toFixed(2) + ' ' + ys[0].toFixed(2);
      for (let i = 1; i < m.K; i++) d += 'L' + xs[i].toFixed(2) + ' ' + ys[i].toFixed(2);
      return d;
    };
    p.ahead = el('path', { class: 'ahead-h', d: 'M0 0' }, svg);
    p.trailR = el('path', { class: 'trail-r', d: pathD(m.rx, m.ry) }, svg);
    p.trailH = el('path', { class: 'trail-h', d: pathD(m.hx, m.hy) }, svg);
    p.totalH = m.hc[m.K - 1] + 10; p.totalR = m.rc[m.K - 1] + 10;
    p.planLine = el('polyline', { class: 'plan-r', points: '' }, svg);
    p.aim = el('line', { class: 'aim-r', x1: 0, y1: 0, x2: 0, y2: 0, visibility: 'hidden' }, svg);
    // tasks
    const font = 13, lh = 15;
    const items = tasks.map((t) => ({ x: X(t.pos[0]), y: Y(t.pos[1]), w: Math.max(t.id.length * 0.62 * font, 11 * 0.6 * 11), h: 2 * lh }));
    const spots = placeLabels(items);
    p.tasks = [];
    tasks.forEach((t, i) => {
      const x = X(t.pos[0]), y = Y(t.pos[1]);
      const g = el('g', { class: 'task ' + (t.joint ? 'joint' : 'single'), 'data-id': t.id, 'data-state': 'pending', 'data-by': '' }, svg);
      g.id = 'p' + index + '-task-' + i;
      if (t.joint) {
        const d = R * 1.25;
        el('polygon', { class: 'mark', points: [x, y - d, x + d, y, x, y + d, x - d, y].join(' ') }, g);
      } else {
        el('circle', { class: 'mark', cx: x, cy: y, r: R }, g);
      }
      el('circle', { class: 'ring', cx: x, cy: y, r: R * 1.65 }, g);
      el('path', { class: 'check', d: 'M' + (x - R * 0.5) + ' ' + y + 'l' + R * 0.35 + ' ' + R * 0.4 + 'l' + R * 0.7 + ' ' + -R * 0.8 }, g);
      const b = spots[i];
      el('text', { class: 'tlabel', x: b[0], y: b[1] + font * 0.95 }, g).textContent = t.id;
      const done = el('text', { class: 'tdone', x: b[0], y: b[1] + font * 0.95 + lh }, g);
      p.tasks.push({ g, done });
    });
    p.targetH = el('circle', { class: 'target-h', r: R * 1.5, cx: 0, cy: 0, visibility: 'hidden' }, svg);
    p.targetR = el('circle', { class: 'target-r', r: R * 1.9, cx: 0, cy: 0, visibility: 'hidden' }, svg);
    p.badges = [];
    p.badgeLayer = el('g', {}, svg);
    // agents on top
    p.robot = el('g', { class: 'agent robot', id: 'p' + index + '-robot' }, svg);
    el('rect', { x: -R, y: -R, width: 2 * R, height: 2 * R, fill: 'var(--robot)' }, p.robot);
    el('text', { x: 0, y: 4.5 }, p.robot).textContent = 'R';
    p.human = el('g', { class: 'agent human', id: 'p' + index + '-human' }, svg);
    el('circle', { r: R, fill: 'var(--human)' }, p.human);
    el('text', { x: 0, y: 4.5 }, p.human).textContent = 'H';

    // the side column
    const sideDiv = html('div', 'side', sec);
    const status = html('div', 'status', sideDiv);
    p.sH = html('div', 'h', status); p.sR = html('div', 'r', status);
    p.sPlan = html('div', 'plan', status); p.sCounts = html('div', 'counts', status);
    p.sEnd = html('div', 'end', status);
    const bel = html('div', 'belief', sideDiv);
    html('h3', '', bel, 'Belief over the human\u2019s goal');
    p.rows = [];
    if (m.belief) {
      tasks.forEach((t, i) => {
        const row = html('div', 'brow', bel);
        row.id = 'p' + index + '-belief-' + i;
        html('span', 'id', row, t.id);
        const track = html('span', 'track', row);
        const bar = html('span', 'bar', track);
        const pc = html('span', 'pct', row, '');
        p.rows.push({ row, bar, pc, track });
      });
      p.mapLine = html('div', 'mapline', bel);
      p.tally = html('div', 'note tally', bel);
    } else {
      html('div', 'note', bel, 'The ' + tr.robot + ' robot keeps no belief: only the bayesian robot infers the human\u2019s goal from its motion.');
    }
    html('h3', '', sideDiv, 'Events');
    p.logEl = html('ol', 'log', sideDiv);
    p.logEl.id = 'p' + index + '-log';
    p.items = m.log.map((e) => {
      const li = html('li', e.cls + ' future', p.logEl);
      html('span', 't', li, fmt(e.t));
      li.appendChild(document.createTextNode(e.text));
      li.title = fmt(e.t) + ' s: ' + e.text;
      li.addEventListener('click', () => { pause(); seek(e.t); });
      return li;
    });
    p.shownLog = 0;  // items [0, shownLog) are past
    p.snap = -2; p.step = -2;
    return p;
  }

  function setVis(e, on) { e.setAttribute('visibility', on ? 'visible' : 'hidden'); }

  function renderDiscrete(p, s, t) {
    const m = p.m;
    // tasks
    for (let i = 0; i < nt; i++) {
      const st = s.task[i], g = p.tasks[i].g;
      const state = st === 0 ? 'pending' : st <= 2 ? 'waiting' : 'done';
      const by = st === 1 || st === 3 ? 'human' : st === 2 || st === 4 ? 'robot' : st === 5 ? 'both' : '';
      if (g.getAttribute('data-state') !== state) g.setAttribute('data-state', state);
      if (g.getAttribute('data-by') !== by) g.setAttribute('data-by', by);
      const txt = st >= 3 ? who[by] + ' ' + fmt(s.doneAt[i]) + ' s' : st >= 1 ? who[by] + ' waits' : '';
      const d = p.tasks[i].done;
      if (d.textContent !== txt) {
        d.textContent = txt;
        d.setAttribute('fill', by === 'human' ? 'var(--human-dark)' : by === 'robot' ? 'var(--robot-dark)' : by === 'both' ? 'var(--both)' : '#555');
      }
    }
    // targets
    const tpos = (i) => [X(tasks[i].pos[0]), Y(tasks[i].pos[1])];
    setVis(p.targetH, s.hT >= 0);
    if (s.hT >= 0) { const [x, y] = tpos(s.hT); p.targetH.setAttribute('cx', x); p.targetH.setAttribute('cy', y); }
    setVis(p.targetR, s.rT >= 0);
    if (s.rT >= 0) { const [x, y] = tpos(s.rT); p.targetR.setAttribute('cx', x); p.targetR.setAttribute('cy', y); }
    // the robot's plan: its remaining sequence, numbered
    const seq = s.planR.filter((i) => s.task[i] < 3);
    p.planLine.setAttribute('points', seq.map((i) => tpos(i).map((v) => v.toFixed(1)).join(',')).join(' '));
    while (p.badges.length < seq.length) {
      const g = el('g', { class: 'badge' }, p.badgeLayer);
      el('circle', { r: 8 }, g);
      el('text', { y: 4 }, g);
      p.badges.push(g);
    }
    p.badges.forEach((b, k) => {
      if (k < seq.length) {
        const [x, y] = tpos(seq[k]);
        b.setAttribute('transform', 'translate(' + (x - R - 6).toFixed(1) + ',' + (y - R - 6).toFixed(1) + ')');
        b.lastChild.textContent = k + 1;
        setVis(b, true);
      } else setVis(b, false);
    });
    // status lines
    const remaining = nt - s.completed;
    p.sH.textContent = 'H: ' + (remaining === 0 ? 'done' : s.hW ? 'waits at ' + taskName(s.hT) + ' for R' : s.hT >= 0 ? 'heading for ' + taskName(s.hT) : 'no target');
    p.sR.textContent = 'R: ' + (remaining === 0 ? 'done' : s.rW ? 'waits at ' + taskName(s.rT) + ' for H' : s.rT >= 0 ? 'heading for ' + taskName(s.rT) : 'idle');
    const hseq = s.planH.filter((i) => s.task[i] < 3).map(taskName);
    p.sPlan.textContent = remaining === 0 ? '' : 'plan: R ' + (seq.length ? seq.map(taskName).join(' \u2192 ') : 'nothing') +
      ' \u00b7 expects H: ' + (hseq.length ? hseq.join(' \u2192 ') : 'nothing');
    p.sCounts.textContent = 'done ' + s.completed + '/' + nt + ' \u00b7 contested ' + s.contested + ' \u00b7 re-plans ' + s.replans;
    p.sCounts.setAttribute('data-contested', s.contested);
    const res = m.tr.result;
    p.sEnd.textContent = t >= m.end - EPS ? (res.status === 'ok' ? 'All tasks done at ' + fmt(res.completion_time) + ' s' : 'Failed: not done by ' + fmt(res.completion_time) + ' s') : '';
    // the log: past items plain, the latest highlighted, future items faded
    const n = s.log;
    if (n !== p.shownLog) {
      if (p.shownLog > 0) p.items[p.shownLog - 1].classList.remove('now');
      if (n > p.shownLog) for (let k = p.shownLog; k < n; k++) p.items[k].classList.remove('future');
      else for (let k = n; k < p.shownLog; k++) p.items[k].classList.add('future');
      p.shownLog = n;
      if (n > 0) {
        const li = p.items[n - 1];
        li.classList.add('now');
        const box = p.logEl;
        if (li.offsetTop < box.scrollTop || li.offsetTop + li.offsetHeight > box.scrollTop + box.clientHeight)
          box.scrollTop = li.offsetTop - box.clientHeight / 2;
      }
    }
  }

  function renderBelief(p, k) {
    const m = p.m;
    if (!m.belief) return;
    const b = m.belief[Math.max(k, 0)];
    const map = m.map[Math.max(k, 0)], wrong = m.wrong[Math.max(k, 0)];
    const target = m.stepHT[Math.max(k, 0)];
    for (let g = 0; g < nt; g++) {
      const r = p.rows[g], v = b[g];
      r.bar.style.width = (100 * v) + '%';
      r.bar.setAttribute('data-p', v);
      r.pc.textContent = v > 0 ? pct(v) : 'done';
      r.row.className = 'brow' + (g === map ? ' map' : '') + (g === map && wrong ? ' wrong' : '') +
        (g === target ? ' target' : '') + (v === 0 ? ' done' : '');
      const halo = p.halos[g];
      halo.setAttribute('r', (Math.sqrt(v) * 0.95 * S).toFixed(2));
      halo.setAttribute('class', 'halo' + (g === map ? ' map' : '') + (g === map && wrong ? ' wrong' : ''));
    }
    const moving = target >= 0 && !m.stepHW[Math.max(k, 0)];
    p.mapLine.className = 'mapline' + (wrong ? ' wrong' : '');
    p.mapLine.textContent = map < 0 ? '' : !moving ? 'MAP goal ' + taskName(map) + ' (the human is not moving: not scored)'
      : wrong ? 'MAP goal ' + taskName(map) + ' is wrong: the human heads for ' + taskName(target)
      : 'MAP goal ' + taskName(map) + ' = the human\u2019s target';
    const c = m.counted[Math.max(k, 0)], e = m.errors[Math.max(k, 0)], be = m.beliefErrors[Math.max(k, 0)];
    const share = (n) => c ? ' (' + (100 * n / c).toFixed(1) + '%)' : '';
    p.tally.textContent = 'Of ' + c + ' scored steps so far: MAP wrong at ' + e + share(e) +
      ', target below 50% at ' + be + share(be);
    p.tally.setAttribute('data-errors', e); p.tally.setAttribute('data-counted', c);
    p.tally.setAttribute('data-belief-errors', be);
  }

  function renderPanel(p, t) {
    const m = p.m;
    const [hx, hy, hl] = interp(m, m.hx, m.hy, m.hc, t);
    const [rx, ry, rl] = interp(m, m.rx, m.ry, m.rc, t);
    p.human.setAttribute('transform', 'translate(' + hx.toFixed(3) + ',' + hy.toFixed(3) + ')');
    p.robot.setAttribute('transform', 'translate(' + rx.toFixed(3) + ',' + ry.toFixed(3) + ')');
    p.trailH.setAttribute('stroke-dasharray', hl.toFixed(2) + ' ' + p.totalH.toFixed(0));
    p.trailR.setAttribute('stroke-dasharray', rl.toFixed(2) + ' ' + p.totalR.toFixed(0));
    p.fclock.textContent = 't = ' + fmt(Math.min(t, m.end)) + ' s';
    const si = lastAtOrBefore(m.snapT, t);
    const s = m.snaps[Math.max(si, 0)];
    if (si !== p.snap) { renderDiscrete(p, s, t); p.snap = si; p.endShown = undefined; }
    const ended = t >= m.end - EPS;
    if (ended !== p.endShown) { renderDiscrete(p, s, t); p.endShown = ended; }
    // the robot's aim at its target
    if (s.rT >= 0 && !s.rW) {
      p.aim.setAttribute('x1', rx.toFixed(2)); p.aim.setAttribute('y1', ry.toFixed(2));
      p.aim.setAttribute('x2', X(tasks[s.rT].pos[0])); p.aim.setAttribute('y2', Y(tasks[s.rT].pos[1]));
      setVis(p.aim, true);
    } else setVis(p.aim, false);
    // the human's current movement, drawn ahead to its end
    const sg = lastAtOrBefore(m.segStart, t);
    const seg = sg >= 0 && t < m.segs[sg][1] - EPS ? sg : -1;
    if (seg !== p.seg) {
      p.seg = seg;
      if (seg < 0) p.ahead.setAttribute('d', 'M0 0');
      else {
        const [t0, t1] = m.segs[seg];
        const a = Math.max(lastAtOrBefore(m.kt, t0), 0), b = Math.max(lastAtOrBefore(m.kt, t1), 0);
        let d = 'M' + m.hx[a].toFixed(2) + ' ' + m.hy[a].toFixed(2);
        for (let i = a + 1; i <= b; i++) d += 'L' + m.hx[i].toFixed(2) + ' ' + m.hy[i].toFixed(2);
        p.ahead.setAttribute('d', d);
      }
    }
    const k = lastAtOrBefore(m.st, t);
    if (k !== p.step) { renderBelief(p, k); p.step = k; }
  }

  // ---- the page ----------------------------------------------------------
  const models = data.traces.map(buildModel);
  const duration = Math.max(...models.map((m) => m.end));
  const dt = Math.min(...models.map((m) => m.tr.dt));
  const eventTimes = [...new Set(models.flatMap((m) => m.log.map((e) => e.t)))].sort((a, b) => a - b);

  const titleEl = document.getElementById('title');
  titleEl.textContent = 'Trial replay: ' + layout.name;
  const sub = html('span', 'sub', titleEl, nt + ' tasks \u00b7 ' + models.map((m) => m.tr.robot).join(' vs ') + ' \u00b7 ' + data.generator);
  sub.title = 'trace format ' + data.format;
  buildLegend(document.getElementById('legend'));
  const panelsEl = document.getElementById('panels');
  const panels = models.map((m, i) => buildPanel(m, i, panelsEl));

  const playBtn = document.getElementById('play');
  const slider = document.getElementById('slider');
  const clock = document.getElementById('clock');
  const speedSel = document.getElementById('speed');
  slider.max = duration;
  let now = 0, playing = false, speed = 1, lastFrame = null;
  const perf = { intervals: [], renders: [] };

  function render() {
    const t0 = performance.now();
    for (const p of panels) renderPanel(p, now);
    slider.value = now;
    clock.textContent = fmt(now) + ' s / ' + fmt(duration) + ' s';
    return performance.now() - t0;
  }
  function seek(t) { now = Math.min(Math.max(t, 0), duration); render(); }
  function frame(ts) {
    if (!playing) return;
    if (lastFrame !== null) {
      const elapsed = (ts - lastFrame) / 1000;
      perf.intervals.push(ts - lastFrame);
      now = Math.min(now + elapsed * speed, duration);
    }
    lastFrame = ts;
    perf.renders.push(render());
    if (now >= duration) { pause(); return; }
    requestAnimationFrame(frame);
  }
  function play() {
    if (playing) return;
    if (now >= duration - EPS) now = 0;
    playing = true; lastFrame = null;
    playBtn.classList.add('playing'); playBtn.setAttribute('aria-label', 'pause');
    requestAnimationFrame(frame);
  }
  function pause() {
    playing = false;
    playBtn.classList.remove('playing'); playBtn.setAttribute('aria-label', 'play');
  }
  const toggle = () => (playing ? pause() : play());
  function nextEvent() { const i = lastAtOrBefore(eventTimes, now + EPS) + 1; if (i < eventTimes.length) seek(eventTimes[i]); }
  function prevEvent() { const i = lastAtOrBefore(eventTimes, now - EPS); seek(i >= 0 ? eventTimes[i] : 0); }
  function setSpeed(v) { speed = v; speedSel.value = String(v); }
  function stepSpeed(dir) {
    const opts = [...speedSel.options].map((o) => Number(o.value));
    const i = Math.min(Math.max(opts.indexOf(speed) + dir, 0), opts.length - 1);
    setSpeed(opts[i]);
  }

  // Buttons give the focus back, so that Space never also "clicks" the last one used.
  const onClick = (id, f) => document.getElementById(id).addEventListener('click', (e) => { e.currentTarget.blur(); f(); });
  onClick('play', toggle);
  onClick('next', () => { pause(); nextEvent(); });
  onClick('prev', () => { pause(); prevEvent(); });
  speedSel.addEventListener('change', () => { speed = Number(speedSel.value); });
  slider.addEventListener('input', () => seek(Number(slider.value)));
  document.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    let used = true;
    switch (e.key) {
      case ' ': case 'k': toggle(); break;
      case 'ArrowRight': pause(); nextEvent(); break;
      case 'ArrowLeft': pause(); prevEvent(); break;
      case '.': pause(); seek(Math.round(now / dt + 1e-6) * dt + dt); break;
      case ',': pause(); seek(Math.round(now / dt - 1e-6) * dt - dt); break;
      case '+': case '=': stepSpeed(1); break;
      case '-': case '_': stepSpeed(-1); break;
      case 'Home': pause(); seek(0); break;
      case 'End': pause(); seek(duration); break;
      default: used = false;
    }
    if (used) e.preventDefault();
  });

  function buildLegend(box) {
    const item = (svgInner, text) => {
      const span = html('span', '', box);
      const s = el('svg', { viewBox: '-11 -8 22 16' }, span);
      s.innerHTML = svgInner;
      span.appendChild(document.createTextNode(text));
    };
    item('<circle r="6" fill="#1e88e5"/>', 'human (H), its trail and path ahead');
    item('<rect x="-6" y="-6" width="12" height="12" fill="#7b1fa2"/>', 'robot (R), its trail and aim');
    item('<circle r="5" fill="#ff9800" stroke="#e65100" stroke-width="1.5"/>', 'single task');
    item('<polygon points="0,-6 6,0 0,6 -6,0" fill="#4caf50" stroke="#1b5e20" stroke-width="1.5"/>', 'joint task');
    item('<circle r="6" fill="none" stroke="#ffb300" stroke-width="2.5" stroke-dasharray="3 2"/>', 'waited on');
    item('<circle r="5" fill="#e0e0e0" stroke="#9e9e9e"/><path d="M-3 0l2 2.5 4-5" stroke="#1565c0" stroke-width="2" fill="none"/>', 'done (by H blue, R purple, both green)');
    item('<circle r="5" fill="none" stroke="#1e88e5" stroke-width="1.5" stroke-dasharray="3 2"/>', 'start positions (dashed)');
    item('<circle r="6" fill="none" stroke="#1e88e5" stroke-width="2"/>', 'human\u2019s target');
    item('<circle r="6" fill="none" stroke="#7b1fa2" stroke-width="2" stroke-dasharray="3 2"/>', 'robot\u2019s target');
    item('<circle r="6" fill="#fff" stroke="#7b1fa2" stroke-width="1.5"/><text y="3.5" font-size="9" font-weight="700" fill="#7b1fa2" text-anchor="middle">1</text>', 'robot\u2019s plan, in order');
    if (models.some((m) => m.belief))
      item('<circle r="6" fill="#1e88e5" fill-opacity="0.2" stroke="#1e88e5"/>', 'belief (area); \u2605 MAP goal, red when wrong');
  }

  render();
  // For tests and for anyone driving the page from the console.
  window.hrcReplay = {
    seek, play, pause, setSpeed, nextEvent, prevEvent,
    isPlaying: () => playing,
    time: () => now,
    duration,
    panels: panels.length,
    eventTimes: () => eventTimes.slice(),
    frames: () => ({ intervals: perf.intervals.slice(), renders: perf.renders.slice() }),
    resetFrames: () => { perf.intervals.length = 0; perf.renders.length = 0; },
    renderOnce: (t) => { now = Math.min(Math.max(t, 0), duration); return render(); },
  };
})();
