#!/usr/bin/env node
// Opens pages made by `hrc replay` in headless Chromium (Debian's
// /usr/bin/chromium, driven by playwright-core from tests/browser/node_modules,
// both installed by scripts/setup) and checks them against the traces, which
// this script reads itself:
//   - no console errors, no page errors, no network request;
//   - at scrubbed times (step times, event times, in between) the drawn
//     positions of both agents match the trace within a pixel, and every
//     task's drawn state (pending, waiting, done and by whom) matches its events;
//   - the drawn targets match the step records; the belief bars sum to 1 and
//     mark the MAP goal; the final contested count and both error tallies equal
//     the trace's result;
//   - side by side, one clock: while playing, both panels show the same time
//     and each agent is where its own trace has it then;
//   - controls and keys (next/previous event, play/pause);
//   - a screenshot is not blank;
//   - frame times of a 60 s trial played in the browser (printed, docs/performance.md).
// Usage: node replay.test.js HRC_BINARY SOURCE_DIR [--screenshot FILE.png] [--perf-only]
// (ctest runs it as browser.replay).
'use strict';

const { execFileSync } = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');

const [hrcArg, srcArg, ...rest] = process.argv.slice(2);
if (!hrcArg || !srcArg) {
  console.error('usage: node replay.test.js HRC_BINARY SOURCE_DIR [--screenshot FILE.png]');
  process.exit(2);
}
const hrc = path.resolve(hrcArg);
const src = path.resolve(srcArg);
const shotIndex = rest.indexOf('--screenshot');
const screenshotOut = shotIndex >= 0 ? path.resolve(rest[shotIndex + 1]) : null;
const perfOnly = rest.includes('--perf-only');  // only the frame-time measurement (docs/performance.md)

const harness = require('./harness');
const playwright = harness.requireBrowser();
const results = harness.tally();
const { fail, ok, check } = results;

// ---------------------------------------------------------------------------
// The traces, read here independently of hrc's reader and the page's script.

function readTrace(file) {
  const lines = fs.readFileSync(file, 'utf8').split('\n').filter((l) => l.length);
  const recs = lines.map((l) => JSON.parse(l));
  const header = recs[0], result = recs[recs.length - 1];
  if (header.type !== 'header' || result.type !== 'result') throw new Error(file + ': no header or result record');
  const layout = header.layout;
  const index = new Map(layout.tasks.map((t, i) => [t.id, i]));
  const body = recs.slice(1, -1);
  const keys = body.filter((r) => r.type === 'step' || r.type === 'event');
  const steps = body.filter((r) => r.type === 'step');
  const events = body.filter((r) => r.type === 'event');
  return { header, layout, index, body, keys, steps, events, result: result.result };
}

// Both agents' positions at t: linear between the recorded positions around t.
function positionAt(tr, t) {
  let i = -1;
  for (let k = 0; k < tr.keys.length; k++) if (tr.keys[k].t <= t) i = k; else break;
  if (i < 0) i = 0;
  const a = tr.keys[i], b = tr.keys[Math.min(i + 1, tr.keys.length - 1)];
  const u = b.t > a.t && t > a.t ? Math.min((t - a.t) / (b.t - a.t), 1) : 0;
  const lerp = (p, q) => [p[0] + u * (q[0] - p[0]), p[1] + u * (q[1] - p[1])];
  return { human: lerp(a.human, b.human), robot: lerp(a.robot, b.robot) };
}

// Each task's state at t from the events up to t.
function taskStatesAt(tr, t) {
  const n = tr.layout.tasks.length;
  const state = Array(n).fill('pending'), by = Array(n).fill('');
  for (const e of tr.events) {
    if (e.t > t) break;
    const i = tr.index.get(e.task);
    if (e.event === 'complete') { state[i] = 'done'; by[i] = e.by; }
    else if (e.event === 'wait') { state[i] = 'waiting'; by[i] = e.by; }
    else if (e.event === 'deadlock') {
      for (let k = 0; k < n; k++) if (state[k] === 'waiting' && by[k] === 'robot') { state[k] = 'pending'; by[k] = ''; }
    }
  }
  return { state, by };
}

function stepAt(tr, t) {
  let s = tr.steps[0];
  for (const x of tr.steps) if (x.t <= t) s = x; else break;
  return s;
}

// The error rate the engine reports, recounted from the step records.
function errorTally(tr) {
  let counted = 0, errors = 0, beliefErrors = 0;
  tr.steps.forEach((s, k) => {
    if (k === 0 || !s.belief || s.human_target === '' || s.human_waiting) return;
    const ids = tr.layout.tasks.map((x) => x.id);
    let best = null;
    for (const id of ids) if (id in s.belief && (best === null || s.belief[id] > s.belief[best])) best = id;
    counted++;
    if (best !== s.human_target) errors++;
    if (s.belief[s.human_target] < 0.5) beliefErrors++;
  });
  return { counted, errors, beliefErrors };
}

// The page's script parses on its own (the source is kept lintable, apart from the page).
execFileSync(process.execPath, ['--check', path.join(src, 'apps/hrc/replay/replay.js')]);

// ---------------------------------------------------------------------------
// Making the pages.

const work = fs.mkdtempSync(path.join(os.tmpdir(), 'hrc-replay-test-'));
function run(args, opts = {}) {
  return execFileSync(hrc, args, { cwd: src, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'], ...opts });
}
const layoutFile = path.join(src, 'data/layouts/paper/candidate-012.json');
const longLayout = path.join(src, 'tests/fixtures/replay/sixty-seconds.json');
const seed = '7';
const traceA = path.join(work, 'bayesian.jsonl'), traceB = path.join(work, 'reactive.jsonl');
const traceLong = path.join(work, 'long.jsonl');
run(['simulate', layoutFile, '--robot', 'bayesian', '--seed', seed, '--trace', traceA]);
run(['simulate', layoutFile, '--robot', 'reactive', '--seed', seed, '--trace', traceB]);
run(['simulate', longLayout, '--robot', 'bayesian', '--seed', '3', '--trace', traceLong]);
const pair = path.join(work, 'pair.html'), single = path.join(work, 'single.html'), long = path.join(work, 'long.html');
run(['replay', traceA, traceB, '--out', pair]);
run(['replay', traceB, '--out', single]);
const t0 = process.hrtime.bigint();
run(['replay', traceLong, '--out', long]);
const writeMs = Number(process.hrtime.bigint() - t0) / 1e6;
const A = readTrace(traceA), B = readTrace(traceB), LONG = readTrace(traceLong);

// ---------------------------------------------------------------------------
// In the browser.

async function main() {
  const browser = await harness.launch(playwright, { width: 1600, height: 1000 });
  const context = browser.context;
  profileDir = browser.profile;
  try {
    if (!perfOnly) {
      await checkPage(context, pair, [A, B], true);
      await checkPage(context, single, [B], false);
    }
    await perfPage(context, long, LONG);
  } finally {
    await browser.close();
  }
}

async function open(context, file) {
  const page = await context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') problems.push('console ' + m.type() + ': ' + m.text()); });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  const url = 'file://' + file;
  page.on('request', (r) => { if (r.url() !== url) problems.push('request to ' + r.url()); });
  await page.goto(url);
  await page.waitForFunction(() => window.hrcReplay !== undefined, null, { timeout: 10000 });
  return { page, problems };
}

// The affine map from layout to screen coordinates, fitted to the drawn task
// markers: x' = ax x + bx, y' = ay y + by.
async function screenFrame(page, panel, tr) {
  const centers = await page.evaluate((p) => [...document.querySelectorAll('#p' + p + '-field .task .mark')].map((e) => {
    const r = e.getBoundingClientRect();
    return [r.x + r.width / 2, r.y + r.height / 2];
  }), panel);
  const pts = tr.layout.tasks.map((t) => t.pos);
  const fit1 = (xs, ys) => {
    const n = xs.length, mx = xs.reduce((a, b) => a + b) / n, my = ys.reduce((a, b) => a + b) / n;
    let sxy = 0, sxx = 0;
    for (let i = 0; i < n; i++) { sxy += (xs[i] - mx) * (ys[i] - my); sxx += (xs[i] - mx) ** 2; }
    const a = sxy / sxx;
    return [a, my - a * mx];
  };
  const [ax, bx] = fit1(pts.map((p) => p[0]), centers.map((c) => c[0]));
  const [ay, by] = fit1(pts.map((p) => p[1]), centers.map((c) => c[1]));
  let worst = 0;
  pts.forEach((p, i) => { worst = Math.max(worst, Math.hypot(ax * p[0] + bx - centers[i][0], ay * p[1] + by - centers[i][1])); });
  return { ax, bx, ay, by, worst, screen: (p) => [ax * p[0] + bx, ay * p[1] + by] };
}

async function drawn(page, panels) {
  return page.evaluate((n) => {
    const c = (sel) => { const r = document.querySelector(sel).getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; };
    const out = { t: window.hrcReplay.time(), panels: [] };
    for (let p = 0; p < n; p++) {
      const tasks = [...document.querySelectorAll('#p' + p + '-field .task')].map((g) => [g.getAttribute('data-state'), g.getAttribute('data-by')]);
      const vis = (sel) => document.querySelector(sel).getAttribute('visibility') !== 'hidden';
      const target = (sel) => vis(sel) ? c(sel) : null;
      const rows = [...document.querySelectorAll('#panel' + p + ' .brow')].map((r) => {
        const bar = r.querySelector('.bar'), track = r.querySelector('.track');
        return { p: Number(bar.getAttribute('data-p')), frac: bar.getBoundingClientRect().width / track.getBoundingClientRect().width, map: r.classList.contains('map') };
      });
      out.panels.push({
        human: c('#p' + p + '-human circle'), robot: c('#p' + p + '-robot rect'), tasks,
        targetH: target('#panel' + p + ' .target-h'), targetR: target('#panel' + p + ' .target-r'),
        clock: document.querySelector('#panel' + p + ' .fclock').textContent, rows,
        contested: Number(document.querySelector('#panel' + p + ' .counts').getAttribute('data-contested')),
        tally: (() => { const e = document.querySelector('#panel' + p + ' .belief .note[data-errors]'); return e ? [Number(e.getAttribute('data-errors')), Number(e.getAttribute('data-counted')), Number(e.getAttribute('data-belief-errors'))] : null; })(),
      });
    }
    return out;
  }, panels);
}

function comparePositions(label, frames, traces, d) {
  let worst = 0;
  traces.forEach((tr, p) => {
    const expected = positionAt(tr, Math.min(d.t, tr.keys[tr.keys.length - 1].t));
    for (const agent of ['human', 'robot']) {
      const [ex, ey] = frames[p].screen(expected[agent]);
      const [gx, gy] = d.panels[p][agent];
      const err = Math.hypot(ex - gx, ey - gy);
      worst = Math.max(worst, err);
      check(err <= 1, label + ': panel ' + p + ' ' + agent + ' drawn at (' + gx.toFixed(1) + ', ' + gy.toFixed(1) + '), the trace has (' +
        ex.toFixed(1) + ', ' + ey.toFixed(1) + ') at t = ' + d.t);
    }
  });
  return worst;
}

async function checkPage(context, file, traces, sideBySide) {
  const name = path.basename(file);
  const { page, problems } = await open(context, file);
  const n = await page.evaluate(() => window.hrcReplay.panels);
  check(n === traces.length, name + ': ' + n + ' panels for ' + traces.length + ' traces');
  const frames = [];
  for (let p = 0; p < traces.length; p++) {
    const f = await screenFrame(page, p, traces[p]);
    check(f.worst < 0.5, name + ': panel ' + p + ' tasks are not drawn on one affine map of the layout (worst ' + f.worst.toFixed(2) + ' px)');
    check(f.ax > 0 && f.ay < 0 && Math.abs(f.ax + f.ay) < 1e-6 * f.ax, name + ': panel ' + p + ' is not y-up with equal scales');
    frames.push(f);
  }

  // Scrubbed times: step times through the trial, event times, and in between.
  const first = traces[0];
  const times = [0];
  for (let k = 1; k <= 8; k++) times.push(first.steps[Math.floor((k * (first.steps.length - 1)) / 9)].t);
  const evs = first.events.filter((e) => e.t > 0);
  for (let k = 0; k < 5 && evs.length; k++) times.push(evs[Math.floor((k * evs.length) / 5)].t);
  for (let k = 0; k < 4; k++) times.push(first.steps[Math.floor(first.steps.length * (k + 0.5) / 4)].t + 0.37 * first.header.settings.dt);
  times.push(1e9);  // past the end: clamped
  let worstPos = 0, belief = 0;
  for (const t of times) {
    await page.evaluate((x) => window.hrcReplay.seek(x), t);
    const d = await drawn(page, traces.length);
    worstPos = Math.max(worstPos, comparePositions(name + ' t=' + t, frames, traces, d));
    traces.forEach((tr, p) => {
      const ts = Math.min(d.t, tr.keys[tr.keys.length - 1].t);
      const exp = taskStatesAt(tr, ts);
      d.panels[p].tasks.forEach(([state, by], i) => {
        check(state === exp.state[i] && by === exp.by[i], name + ' t=' + d.t + ': panel ' + p + ' task ' + tr.layout.tasks[i].id +
          ' drawn ' + state + '/' + by + ', the trace has ' + exp.state[i] + '/' + exp.by[i]);
      });
      const s = stepAt(tr, ts);
      // Targets: at a step time the step record is the last record of its instant.
      if (s.t === ts) {
        for (const [key, drawnTarget] of [['human_target', d.panels[p].targetH], ['robot_target', d.panels[p].targetR]]) {
          const id = s[key];
          if (id === '') check(drawnTarget === null, name + ' t=' + ts + ': panel ' + p + ' draws a ' + key + ', the step has none');
          else {
            const want = frames[p].screen(tr.layout.tasks[tr.index.get(id)].pos);
            check(drawnTarget && Math.hypot(drawnTarget[0] - want[0], drawnTarget[1] - want[1]) <= 1,
              name + ' t=' + ts + ': panel ' + p + ' ' + key + ' is not drawn at ' + id);
          }
        }
      }
      if (s.belief) {
        const rows = d.panels[p].rows;
        const sum = rows.reduce((a, r) => a + r.p, 0), widths = rows.reduce((a, r) => a + r.frac, 0);
        check(Math.abs(sum - 1) < 1e-9, name + ' t=' + ts + ': belief bars sum to ' + sum);
        check(Math.abs(widths - 1) < 0.02, name + ' t=' + ts + ': belief bar widths sum to ' + widths + ' of the track');
        tr.layout.tasks.forEach((task, i) => {
          const want = s.belief[task.id] || 0;
          check(Math.abs(rows[i].p - want) < 1e-12, name + ' t=' + ts + ': belief of ' + task.id + ' is ' + rows[i].p + ', the step has ' + want);
        });
        let best = -1;
        tr.layout.tasks.forEach((task, i) => { const v = s.belief[task.id] || 0; if (v > 0 && (best < 0 || v > (s.belief[tr.layout.tasks[best].id] || 0))) best = i; });
        check(rows.filter((r) => r.map).length === 1 && rows[best].map, name + ' t=' + ts + ': the MAP goal is not the one marked');
        belief++;
      }
    });
  }
  ok(name + ': agents within ' + worstPos.toFixed(3) + ' px of the trace and task states, targets' +
     (belief ? ', belief bars' : '') + ' as the trace at ' + times.length + ' scrubbed times');

  // The end: counters equal the result.
  await page.evaluate(() => window.hrcReplay.seek(window.hrcReplay.duration));
  const end = await drawn(page, traces.length);
  traces.forEach((tr, p) => {
    check(end.panels[p].contested === tr.result.contested, name + ': panel ' + p + ' counts ' + end.panels[p].contested + ' contested tasks, the result ' + tr.result.contested);
    if (tr.result.error_rate !== null) {
      const tally = errorTally(tr);
      check(Math.abs(tally.errors / tally.counted - tr.result.error_rate) < 1e-12, name + ': the steps give an error rate of ' + tally.errors / tally.counted + ', the result ' + tr.result.error_rate);
      check(Math.abs(tally.beliefErrors / tally.counted - tr.result.error_rate_belief) < 1e-12, name + ': the steps give a belief error rate of ' + tally.beliefErrors / tally.counted + ', the result ' + tr.result.error_rate_belief);
      check(end.panels[p].tally && end.panels[p].tally[0] === tally.errors && end.panels[p].tally[1] === tally.counted &&
        end.panels[p].tally[2] === tally.beliefErrors,
        name + ': panel ' + p + ' tallies ' + end.panels[p].tally + ' wrong/scored/below-half steps, the trace ' + tally.errors + '/' + tally.counted + '/' + tally.beliefErrors);
    }
  });
  ok(name + ': contested counts and both error tallies equal the results');

  // Controls: next/previous event by button and key, play/pause by key.
  const allTimes = [...new Set(traces.flatMap((tr) => tr.body.filter((r) => r.type !== 'step').map((r) => r.t)))].sort((a, b) => a - b);
  await page.evaluate(() => window.hrcReplay.seek(0));
  await page.click('#next');
  const firstNext = allTimes.find((t) => t > 1e-9);
  check(await page.evaluate(() => window.hrcReplay.time()) === firstNext, name + ': next event from 0 is not at ' + firstNext);
  await page.keyboard.press('ArrowRight');
  const second = allTimes.find((t) => t > firstNext + 1e-9);
  check(await page.evaluate(() => window.hrcReplay.time()) === second, name + ': the Right key does not go to the next event at ' + second);
  await page.keyboard.press('ArrowLeft');
  check(await page.evaluate(() => window.hrcReplay.time()) === firstNext, name + ': the Left key does not go back to ' + firstNext);
  await page.keyboard.press('Space');
  check(await page.evaluate(() => window.hrcReplay.isPlaying()), name + ': Space does not start playing');
  await page.keyboard.press('Space');
  check(!(await page.evaluate(() => window.hrcReplay.isPlaying())), name + ': Space does not pause');
  ok(name + ': next/previous event by button and keys, play/pause by key');

  if (sideBySide) {
    // Playing: one clock for both panels, each agent where its own trace is then.
    await page.evaluate(() => { window.hrcReplay.seek(0); window.hrcReplay.setSpeed(4); window.hrcReplay.play(); });
    let samples = 0;
    for (let k = 0; k < 4; k++) {
      await page.waitForTimeout(400);
      const d = await drawn(page, traces.length);
      if (d.t <= 0) continue;
      check(d.panels.every((x) => x.clock === d.panels[0].clock), name + ': while playing the panels show ' + d.panels.map((x) => x.clock).join(' and '));
      comparePositions(name + ' playing', frames, traces, d);
      samples++;
    }
    await page.evaluate(() => window.hrcReplay.pause());
    check(samples >= 3, name + ': the clock did not advance while playing');
    ok(name + ': side by side in sync while playing (' + samples + ' samples at 4x)');
  }

  // A screenshot that is not blank, at an instant where the bayesian robot's MAP goal is wrong.
  const bayes = traces.findIndex((tr) => tr.header.settings.robot === 'bayesian');
  let shotT = traces[0].result.completion_time / 2;
  if (bayes >= 0) {
    const tr = traces[bayes];
    // The last such step: most of the trial is drawn by then.
    const wrong = tr.steps.filter((s, k) => k > 0 && s.belief && s.human_target !== '' && !s.human_waiting &&
      Object.keys(s.belief).reduce((a, b) => (s.belief[b] > s.belief[a] ? b : a)) !== s.human_target);
    if (wrong.length) shotT = wrong[wrong.length - 1].t;
  }
  await page.evaluate((x) => { window.hrcReplay.setSpeed(1); window.hrcReplay.seek(x); }, shotT);
  const png = await page.screenshot({ fullPage: false });
  const field = await page.evaluate(() => { const r = document.getElementById('p0-field').getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; });
  const stats = await imageStats(context, png, field);
  check(stats.colors > 50 && stats.inked > 0.02, name + ': the screenshot looks blank (' + stats.colors + ' colours, ' + (100 * stats.inked).toFixed(1) + '% not background)');
  // In the field: the human's blue, the robot's purple, tasks' orange and green.
  for (const [colour, n] of Object.entries(stats.field))
    check(n >= 40, name + ': the screenshot\'s field has only ' + n + ' pixels of the ' + colour + ' colour');
  ok(name + ': screenshot has ' + stats.colors + ' colours, ' + (100 * stats.inked).toFixed(0) + '% of it drawn, the field ' +
     Object.entries(stats.field).map(([c, n]) => n + ' ' + c).join(', ') + ' pixels');
  if (sideBySide && screenshotOut) {
    const bottom = await page.evaluate(() => document.getElementById('panels').getBoundingClientRect().bottom);
    const vp = page.viewportSize();
    fs.writeFileSync(screenshotOut, await page.screenshot({ clip: { x: 0, y: 0, width: vp.width, height: Math.min(vp.height, Math.ceil(bottom)) } }));
    console.log('wrote ' + screenshotOut + ' (t = ' + shotT.toFixed(2) + ' s)');
  }

  check(problems.length === 0, name + ': ' + problems.join('; '));
  if (!problems.length) ok(name + ': no console errors, no page errors, no network requests');
  await page.close();
}

// Colours and the share of pixels that are not the page background, decoded
// by the browser itself.
async function imageStats(context, png, field) {
  const page = await context.newPage();
  const stats = await page.evaluate(async ([b64, box]) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const px = g.getImageData(0, 0, c.width, c.height).data;
    const colors = new Set();
    let inked = 0;
    for (let i = 0; i < px.length; i += 4) {
      colors.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
      if (!(px[i] > 240 && px[i + 1] > 240 && px[i + 2] > 240)) inked++;
    }
    const ref = { 'human blue': [0x1e, 0x88, 0xe5], 'robot purple': [0x7b, 0x1f, 0xa2], 'single-task orange': [0xff, 0x98, 0x00], 'joint-task green': [0x4c, 0xaf, 0x50] };
    const field = Object.fromEntries(Object.keys(ref).map((k) => [k, 0]));
    const [x0, y0, w, h] = box.map(Math.round);
    for (let y = Math.max(y0, 0); y < Math.min(y0 + h, c.height); y++)
      for (let x = Math.max(x0, 0); x < Math.min(x0 + w, c.width); x++) {
        const i = 4 * (y * c.width + x);
        for (const [k, [r, gg, b]] of Object.entries(ref))
          if (Math.abs(px[i] - r) + Math.abs(px[i + 1] - gg) + Math.abs(px[i + 2] - b) < 24) field[k]++;
      }
    return { colors: colors.size, inked: inked / (px.length / 4), field };
  }, [png.toString('base64'), field]);
  await page.close();
  return stats;
}

// CPU time [ms] used so far by the Chromium processes of this test (their
// command lines name its profile folder): user + system, from /proc.
let profileDir = null;
function chromiumCpu() {
  let ticks = 0;
  for (const pid of fs.readdirSync('/proc').filter((d) => /^[0-9]+$/.test(d))) {
    try {
      if (!fs.readFileSync('/proc/' + pid + '/cmdline', 'utf8').includes(profileDir)) continue;
      const stat = fs.readFileSync('/proc/' + pid + '/stat', 'utf8');
      const fields = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
      ticks += Number(fields[11]) + Number(fields[12]);  // utime, stime
    } catch (e) { /* gone */ }
  }
  return ticks * 10;  // USER_HZ is 100 on Linux
}

// Frame times of a 60 s trial: played at 1x for a few seconds (requestAnimationFrame
// intervals and the time each frame's rendering took), and every step scrubbed.
async function perfPage(context, file, tr) {
  const name = path.basename(file);
  const { page, problems } = await open(context, file);
  const steps = tr.steps.length;
  // The main thread's busy time (script, style, layout, paint recording) from
  // Chromium's own counters, over the same 5 s.
  const cdp = await context.newCDPSession(page);
  await cdp.send('Performance.enable');
  const metric = async () => Object.fromEntries((await cdp.send('Performance.getMetrics')).metrics.map((m) => [m.name, m.value]));
  await page.evaluate(() => { window.hrcReplay.seek(0); window.hrcReplay.setSpeed(1); window.hrcReplay.resetFrames(); });
  const before = await metric(), cpuBefore = chromiumCpu();
  await page.evaluate(() => window.hrcReplay.play());
  await page.waitForTimeout(5000);
  const f = await page.evaluate(() => { window.hrcReplay.pause(); return window.hrcReplay.frames(); });
  const after = await metric(), cpuAfter = chromiumCpu();
  // Every step scrubbed to: the script's render, then the style and layout it causes.
  const scrub = await page.evaluate((times) => times.map((t) => {
    const t0 = performance.now();
    window.hrcReplay.renderOnce(t);
    document.getElementById('panels').getBoundingClientRect();
    return performance.now() - t0;
  }), tr.steps.map((s) => s.t));
  const q = (xs, p) => { const s = [...xs].sort((a, b) => a - b); return s[Math.min(s.length - 1, Math.floor(p * s.length))]; };
  const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
  check(f.intervals.length > 30, name + ': only ' + f.intervals.length + ' frames in 5 s of playing');
  const intervals = f.intervals.slice(5);  // the first frames include start-up
  const frames = f.intervals.length;
  const busy = (k) => (1000 * (after[k] - before[k])) / frames;
  const load = os.loadavg()[0].toFixed(1);
  console.log('perf: ' + name + ': ' + steps + ' steps, ' + tr.result.completion_time.toFixed(1) + ' s trial, page ' +
    (fs.statSync(file).size / 1024).toFixed(0) + ' KiB written by hrc replay in ' + writeMs.toFixed(0) + ' ms (load average ' + load + ')');
  console.log('perf: playing at 1x for 5 s: ' + frames + ' frames, interval mean ' + mean(intervals).toFixed(1) +
    ' ms, median ' + q(intervals, 0.5).toFixed(1) + ' ms, p95 ' + q(intervals, 0.95).toFixed(1) + ' ms (' + (1000 / mean(intervals)).toFixed(1) + ' fps)');
  console.log('perf: per frame while playing: script render mean ' + mean(f.renders).toFixed(2) + ' ms, p95 ' + q(f.renders, 0.95).toFixed(2) +
    ' ms; main thread busy ' + busy('TaskDuration').toFixed(2) + ' ms (script ' + busy('ScriptDuration').toFixed(2) + ', style ' +
    busy('RecalcStyleDuration').toFixed(2) + ', layout ' + busy('LayoutDuration').toFixed(2) + ')');
  console.log('perf: CPU time of all Chromium processes while playing: ' + ((cpuAfter - cpuBefore) / frames).toFixed(2) +
    ' ms per frame (' + (cpuAfter - cpuBefore).toFixed(0) + ' ms over ' + frames + ' frames; 10 ms ticks)');
  console.log('perf: scrubbing to each of the ' + steps + ' steps (render + style + layout): mean ' + mean(scrub).toFixed(2) + ' ms, p95 ' +
    q(scrub, 0.95).toFixed(2) + ' ms, max ' + Math.max(...scrub).toFixed(2) + ' ms');
  check(problems.length === 0, name + ': ' + problems.join('; '));
  ok(name + ': played and scrubbed (' + steps + ' steps)');
  await page.close();
}

main().then(() => {
  fs.rmSync(work, { recursive: true, force: true });
  console.log(results.passes + ' passed, ' + results.failures + ' failed');
  process.exit(results.failures ? 1 : 0);
}, (e) => {
  console.log('FAIL: ' + (e && e.stack ? e.stack : e));
  console.log(results.passes + ' passed, ' + (results.failures + 1) + ' failed');
  process.exit(1);
});
