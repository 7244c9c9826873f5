#!/usr/bin/env node
// The keys study of `hrc serve --control keys` in headless Chromium (Debian's
// /usr/bin/chromium, driven by playwright-core), steered with key presses:
// consent, the keys instructions, the attention check, the four practice
// trials and three main trials (one reloaded midway, which restarts it). The
// avatar must move with the keys, tasks complete, the robot move and the
// batches be acknowledged; no console errors, no request elsewhere. Then the
// export: every main trial's trajectory from trajectories.csv, replayed by
// `hrc simulate --human trajectory`, gives its row of trials.csv exactly.
// Usage: node keys.test.js HRC_BINARY SOURCE_DIR [--screenshots DIR]   (ctest runs it as browser.keys)
'use strict';

const { execFileSync } = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');

const harness = require('./harness');
const { hrc, src, shots } = harness.screenshotArgs('node keys.test.js HRC_BINARY SOURCE_DIR [--screenshots DIR]');
const playwright = harness.requireBrowser();
const results = harness.tally();
const { fail, ok, check } = results;

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'hrc-keys-browser-'));
const db = path.join(tmp, 'keys.sqlite');
const stimuli = path.join(src, 'data', 'layouts', 'paper');
const mainTrials = 3;

// Where the page draws things: the avatar's and each remaining task's position (board units).
async function board(page) {
  return page.evaluate(() => {
    const at = (g) => g.getAttribute('transform').match(/translate\(([-\d.e]+) ([-\d.e]+)\)/).slice(1).map(Number);
    const tasks = [...document.querySelectorAll('#board g.task')].map((g) => ({
      id: g.dataset.task, pos: at(g), joint: !!g.querySelector('.task-joint'), done: g.classList.contains('done') }));
    return { human: at(document.querySelector('#board g.human')), robot: at(document.querySelector('#board g.robot')), tasks };
  });
}

// Holds the arrow keys toward `to` (x right, y down on the page), releasing what it no longer needs.
async function steerToward(page, held, from, to) {
  const want = new Set();
  const dx = to[0] - from[0], dy = to[1] - from[1];
  if (dx > 0.12) want.add('ArrowRight'); else if (dx < -0.12) want.add('ArrowLeft');
  if (dy > 0.12) want.add('ArrowDown'); else if (dy < -0.12) want.add('ArrowUp');
  for (const k of [...held]) if (!want.has(k)) { await page.keyboard.up(k); held.delete(k); }
  for (const k of want) if (!held.has(k)) { await page.keyboard.down(k); held.add(k); }
}

async function main() {
  // --pilot: the page's ?speed runs the trials faster (and the server's clock check with it).
  const { proc, url } = await harness.startServer(hrc, db, ['--pilot', '--control', 'keys']);
  const browser = await harness.launch(playwright, { width: 1100, height: 900 });
  try {
    const page = await browser.context.newPage();
    const problems = [];
    page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') problems.push('console ' + m.type() + ': ' + m.text()); });
    page.on('pageerror', (e) => problems.push('page error: ' + e.message));
    page.on('request', (r) => { if (!r.url().startsWith(url + '/')) problems.push('request to ' + r.url()); });
    const shot = async (name) => { if (shots) await page.screenshot({ path: path.join(shots, name + '.png'), fullPage: true }); };
    const phase = async (name) => page.waitForFunction((p) => document.body.dataset.phase === p, name, { timeout: 30000 });

    await page.goto(url + '/?speed=' + (shots ? 2 : 6));
    await phase('consent');
    await page.click('#agree');
    await phase('instructions');
    check(await page.isVisible('text=arrow keys'), 'the instructions say to steer with the arrow keys');
    check(!(await page.isVisible('text=click the task')), 'the instructions do not say to click a task');
    check(await page.isVisible('text=It runs all the time'), 'the instructions say the timer runs all the time');
    await shot('keys-1-instructions');
    await page.click('#to-attention');
    await phase('attention');
    await page.selectOption('#att-single', 'orange');
    await page.selectOption('#att-joint', 'cyan');
    await page.click('#att-submit');

    let done = 0, reloaded = false, moved = false, robotMoved = false, shotTrial = false;
    const held = new Set();
    for (let guard = 0; guard < 200000 && done < 4 + mainTrials; guard++) {
      await page.waitForFunction(() => document.body.dataset.phase === 'trial', null, { timeout: 30000 });
      if (await page.evaluate(() => document.body.dataset.trialDone !== undefined)) {
        for (const k of [...held]) { await page.keyboard.up(k); held.delete(k); }
        const result = await page.textContent('#trial-result');
        check(/All tasks done in \d+\.\d s/.test(result), 'a trial ends with its time: ' + result);
        done++;
        if (done === 4 + mainTrials) break;
        await page.click('#next-trial');
        await page.waitForFunction(() => document.body.dataset.trialDone === undefined, null, { timeout: 30000 });
        continue;
      }
      const title = await page.textContent('#trial-title');
      const b = await board(page);
      if (!b.human.every(Number.isFinite)) continue;
      const start = b.human;
      // The nearest task not done; on a joint one the avatar stays inside its circle.
      const left = b.tasks.filter((t) => !t.done);
      if (!left.length) continue;
      left.sort((p, q) => Math.hypot(p.pos[0] - b.human[0], p.pos[1] - b.human[1]) - Math.hypot(q.pos[0] - b.human[0], q.pos[1] - b.human[1]));
      await steerToward(page, held, b.human, left[0].pos);
      await page.waitForTimeout(15);
      const after = await board(page);
      if (Math.hypot(after.human[0] - start[0], after.human[1] - start[1]) > 1e-3) moved = true;
      if (Math.hypot(after.robot[0] - b.robot[0], after.robot[1] - b.robot[1]) > 1e-3) robotMoved = true;
      // Trial 2, midway: a reload restarts it (a new attempt); once.
      if (!reloaded && /^Trial 2 of/.test(title) && b.tasks.some((t) => t.done)) {
        for (const k of [...held]) { await page.keyboard.up(k); held.delete(k); }
        reloaded = true;
        await page.reload();
        await page.waitForFunction(() => document.body.dataset.phase === 'trial' && document.body.dataset.batches !== undefined, null, { timeout: 30000 });
        const said = await page.textContent('#status');
        check(/interrupted and starts again/.test(said), 'the restart is said: "' + said + '"');
        check((await board(page)).tasks.every((t) => !t.done), 'the restarted trial has all its tasks again');
        continue;
      }
      if (!shotTrial && /^Trial 1 of/.test(title) && b.tasks.some((t) => t.done) && shots) {
        shotTrial = true;
        await shot('keys-2-trial');
      }
    }
    check(done === 4 + mainTrials, `played ${done} trials by steering (4 practice, ${mainTrials} main)`);
    check(moved, 'the avatar moves with the keys');
    check(robotMoved, 'the robot moves');
    check(reloaded, 'a trial was reloaded midway');
    check(Number(await page.evaluate(() => document.body.dataset.batches)) > 5, 'the batches were acknowledged');
    if (shots) await shot('keys-3-trial-done');
    check(problems.length === 0, 'no console errors or foreign requests: ' + problems.join('; '));
    ok('steered through practice and trials');
  } finally {
    await browser.close();
    proc.kill('SIGTERM');
  }

  // The export, and every main trial replayed from its trajectory.
  const out = path.join(tmp, 'export');
  execFileSync(hrc, ['study', 'export', '--db', db, '--out', out]);
  const trials = harness.readCsv(path.join(out, 'trials.csv'));
  const samples = harness.readCsv(path.join(out, 'trajectories.csv'));
  check(trials.length === mainTrials, `trials.csv has the ${mainTrials} main trials: ${trials.length}`);
  const attempts = harness.readCsv(path.join(out, 'trials.csv')).map((t) => t.attempts);
  check(attempts.includes('2'), 'the reloaded trial took two attempts: ' + attempts.join(','));
  for (let i = 0; i < trials.length; i++) {
    const row = trials[i];
    const mine = samples.filter((s) => s.trial === String(i + 1));
    check(mine.length > 10 && mine[0].t === '0', `trial ${i + 1}: ${mine.length} samples from t = 0`);
    const file = path.join(tmp, `trial-${i + 1}.csv`);
    fs.writeFileSync(file, 't,x,y\n' + mine.map((s) => `${s.t},${s.x},${s.y}`).join('\n') + '\n');
    const result = JSON.parse(execFileSync(hrc, ['simulate', path.join(stimuli, row.layout + '.json'), '--robot', row.robot,
      '--human', 'trajectory', '--trajectory', file], { encoding: 'utf8' }));
    for (const k of ['completion_time', 'robot_single', 'human_single', 'contested', 'replans', 'error_rate'])
      check(String(result[k] === null ? '' : result[k]) === row[k],
        `trial ${i + 1} (${row.robot}) replayed: ${k} ${result[k]}, the study's ${row[k]}`);
  }
  ok('the exported trajectories replay exactly');
  const choices = harness.readCsv(path.join(out, 'choices.csv'));
  check(choices.length >= mainTrials, 'choices.csv holds the steering participant\'s choices: ' + choices.length);
}

main().then(() => {
  fs.rmSync(tmp, { recursive: true, force: true });
  console.log(`browser.keys: ${results.passes} passed, ${results.failures} failed`);
  process.exit(results.failures ? 1 : 0);
}).catch((e) => {
  console.log('FAIL: ' + (e && e.stack || e));
  process.exit(1);
});
