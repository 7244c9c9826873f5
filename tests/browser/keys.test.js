#!/usr/bin/env node
// The keys study of `hrc serve --control keys` in headless Chromium (Debian's
// /usr/bin/chromium, driven by playwright-core), steered with key presses:
// consent, the keys instructions, the attention check, the four practice
// trials and three main trials (two reloaded midway, which restarts them). The
// avatar must move with the keys, tasks complete, the robot move and the
// batches be acknowledged; no console errors, no request elsewhere; the
// consent is the keys study's (docs/study.md's text); the screens fit the three
// window sizes of harness.windowSizes; each attempt starts with its ready cue;
// the restart notice is beside the board and goes at the first move, or by
// itself; the title's bonus counts each trial's at its end. Then the export:
// every main trial's trajectory from trajectories.csv, replayed by
// `hrc simulate --human trajectory`, gives its row of trials.csv exactly, its
// first sample after the start comes at once (the cue is in no trial time), and
// it has at most 60 samples a second.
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
const speed = shots ? 2 : 6;  // the page's ?speed (a pilot server)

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

// Whether two boxes (getBoundingClientRect's) overlap.
const overlap = (a, b) => a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom;

async function main() {
  // --pilot: the page's ?speed runs the trials faster (and the server's clock check with it).
  const { proc, url } = await harness.startServer(hrc, db, ['--pilot', '--control', 'keys']);
  const size = harness.windowSizes[1];  // a laptop's window: the screenshots of docs/study.md
  const browser = await harness.launch(playwright, size);
  try {
    const page = await browser.context.newPage();
    const problems = [];
    page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') problems.push('console ' + m.type() + ': ' + m.text()); });
    page.on('pageerror', (e) => problems.push('page error: ' + e.message));
    page.on('request', (r) => { if (!r.url().startsWith(url + '/')) problems.push('request to ' + r.url()); });
    const shot = async (name) => { if (shots) await page.screenshot({ path: path.join(shots, name + '.png'), fullPage: true }); };
    const phase = async (name) => page.waitForFunction((p) => document.body.dataset.phase === p, name, { timeout: 30000 });
    const fits = (what) => harness.checkFits(page, results, what, size);
    // Every change of the ready cue, with the timer, the batches sent and the
    // attempt at that moment: the cue is shorter than the test's polling at a
    // pilot's speed (1/6 s here).
    await page.addInitScript(() => {
      window.cueLog = [];
      document.addEventListener('DOMContentLoaded', () => new MutationObserver(() => {
        const d = document.body.dataset;
        window.cueLog.push({ cue: d.cue || '', timer: document.getElementById('timer').textContent, batches: d.batches,
          attempt: d.trial, at: performance.now() });
      }).observe(document.body, { attributes: true, attributeFilter: ['data-cue'] }));
    });

    await page.goto(url + '/?speed=' + speed);
    await phase('consent');
    // The keys study's consent says what it records: the avatar's position over time, not choices.
    const consent = await harness.shownConsent(page);
    check(/the position of your avatar on the map over time, about 60 times a second/.test(consent) &&
      /steer your avatar/.test(consent) && !/choose which task|tasks you choose/.test(consent),
      'the consent says the keys study records the avatar\'s position 60 times a second: ' + consent);
    check(consent === harness.documentedConsent(src, 'keys'), 'the consent is the one docs/study.md shows for the keys study');
    await fits('the consent');
    await page.click('#agree');
    await phase('instructions');
    check(await page.isVisible('#screen-instructions >> text=arrow keys'), 'the instructions say to steer with the arrow keys');
    check(!(await page.isVisible('#screen-instructions >> text=click the task')), 'the instructions do not say to click a task');
    check(await page.isVisible('#screen-instructions >> text=It runs all the time'), 'the instructions say the timer runs all the time');
    await fits('the instructions');
    await shot('keys-1-instructions');
    await page.click('#to-attention');
    await phase('attention');
    await fits('the attention check');
    await page.selectOption('#att-single', 'orange');
    await page.selectOption('#att-joint', 'cyan');
    await page.click('#att-submit');

    let done = 0, reloads = 0, moved = false, robotMoved = false, shotTrial = false, attempt = null, bonusSeen = 0;
    let restartAt = null;  // a restart just shown: when [ms], whether its notice is yet to be checked, whether to wait for it to go
    const held = new Set();
    const release = async () => { for (const k of [...held]) { await page.keyboard.up(k); held.delete(k); } };
    for (let guard = 0; guard < 200000 && done < 4 + mainTrials; guard++) {
      await page.waitForFunction(() => document.body.dataset.phase === 'trial', null, { timeout: 30000 });
      const title = await page.textContent('#trial-title');
      if (await page.evaluate(() => document.body.dataset.trialDone !== undefined)) {
        await release();
        const result = await page.textContent('#trial-result');
        check(/All tasks done in \d+\.\d s/.test(result), 'a trial ends with its time: ' + result);
        if (!/^Practice/.test(title)) {
          // The bonus so far in the title counts this trial's at once (the title read again: the
          // one above may be from just before the trial ended).
          const titleAtEnd = await page.textContent('#trial-title');
          const won = Number((result.match(/Bonus for this trial: (\d+)/) || [0, 0])[1]);
          bonusSeen += won;
          check(titleAtEnd.endsWith(`bonus so far: ${bonusSeen} cent${bonusSeen === 1 ? '' : 's'}`),
            `the title counts the trial's bonus (${won}) at its end: ${titleAtEnd}`);
        }
        if (done === 0 || done === 4) await fits(`a finished ${done ? 'main' : 'practice'} trial`);
        done++;
        if (done === 4 + mainTrials) break;
        await page.click('#next-trial');
        await page.waitForFunction(() => document.body.dataset.trialDone === undefined, null, { timeout: 30000 });
        continue;
      }
      // A new attempt on the screen: "Ready…" first, the timer at 0.0 and nothing sent, then after the
      // cue's 1/speed s "Go!", the timer from 0, and the cue gone.
      const now = await page.evaluate(() => document.body.dataset.trial);
      if (now !== attempt) {
        attempt = now;
        await release();
        // A restart (during its cue, before the robot moves) has all its tasks again.
        if (restartAt) check((await board(page)).tasks.every((t) => !t.done), 'the restarted trial has all its tasks again');
        await page.waitForFunction((a) => window.cueLog.some((e) => e.attempt === a && e.cue === ''), attempt, { timeout: 5000 });
        const log = (await page.evaluate(() => window.cueLog)).filter((e) => e.attempt === attempt);
        const ready = 1000 / speed;  // [ms] the server's `ready`: 1 s at speed 1
        const went = log.length === 3 ? log[1].at - log[0].at : NaN;
        check(log.length === 3 && log[0].cue === 'Ready…' && log[0].timer === '0.0' && log[0].batches === '0' &&
          log[1].cue === 'Go!' && went > ready - 20 && went < ready + 200 && Number(log[1].timer) < 0.5 && log[2].cue === '',
          `attempt ${attempt}: "Ready…" at 0.0 s with nothing sent, "Go!" ${went.toFixed(0)} ms later (the cue's ${ready.toFixed(0)}), ` +
          'the timer from 0: ' + JSON.stringify(log));
        if (done < 5) await fits(`trial ${done + 1}`);
        continue;
      }
      if (restartAt) {
        // The restart is said beside the board, never over it, until the first move or a few seconds.
        const boxes = await page.evaluate(() => [document.getElementById('trial-notice').getBoundingClientRect().toJSON(),
          document.querySelector('#board .ground').getBoundingClientRect().toJSON(), document.getElementById('trial-notice').textContent]);
        if (restartAt.check) {
          restartAt.check = false;
          check(/interrupted and starts again/.test(boxes[2]), 'the restart is said: "' + boxes[2] + '"');
          check(boxes[0].height > 0 && !overlap(boxes[0], boxes[1]), 'the restart notice does not cover the board: ' + JSON.stringify(boxes.slice(0, 2)));
        }
        if (restartAt.wait) {
          // The second restart: no key pressed, the notice goes by itself after a few seconds.
          await page.waitForFunction(() => document.getElementById('trial-notice').textContent === '', null, { timeout: 8000 });
          const after = Date.now() - restartAt.ms;
          check(after > 3000 && after < 7000, `the restart notice goes by itself after a few seconds: ${after} ms`);
          restartAt = null;
          continue;
        }
      }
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
      if (restartAt && held.size) {
        // The first restart: the first move takes the notice away.
        await page.waitForFunction(() => document.getElementById('trial-notice').textContent === '', null, { timeout: 2000 })
          .then(() => ok('the restart notice goes at the first move'), () => fail('the restart notice stays after the first move'));
        restartAt = null;
      }
      // Trials 2 and 3, midway: a reload restarts the trial (a new attempt); once each.
      if (reloads < 2 && new RegExp('^Trial ' + (2 + reloads) + ' of').test(title) && b.tasks.some((t) => t.done)) {
        await release();
        reloads++;
        await page.reload();
        await page.waitForFunction(() => document.body.dataset.phase === 'trial' && document.body.dataset.batches !== undefined, null, { timeout: 30000 });
        restartAt = { ms: Date.now(), check: true, wait: reloads === 2 };
        continue;
      }
      if (!shotTrial && /^Trial 1 of/.test(title) && b.tasks.some((t) => t.done)) {
        shotTrial = true;
        await release();
        await fits('a main trial being played');
        await shot('keys-2-trial');
      }
    }
    check(done === 4 + mainTrials, `played ${done} trials by steering (4 practice, ${mainTrials} main)`);
    check(moved, 'the avatar moves with the keys');
    check(robotMoved, 'the robot moves');
    check(reloads === 2, 'two trials were reloaded midway');
    check(Number(await page.evaluate(() => document.body.dataset.batches)) > 5, 'the batches were acknowledged');
    if (shots) await shot('keys-3-trial-done');
    // The keys study's question screens (the test plays 3 of its 45 main trials, so it meets none of
    // them): the page shows each for this participant from the server's own state, its phase changed.
    const stateUrl = url + '/api/participants/*';
    for (const asked of ['preference', 'survey', 'final']) {
      await page.route(stateUrl, async (route) => {
        if (route.request().method() !== 'GET') return route.continue();
        const real = await (await route.fetch()).json();
        return route.fulfill({ json: { ...real, phase: asked, block: 1 } });
      });
      await page.reload();
      await phase(asked);
      check(await page.evaluate(() => document.body.dataset.control) === 'keys', 'the page is the keys study\'s');
      await fits(`the keys study's ${asked} screen`);
      await page.unroute(stateUrl);
    }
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
  check(attempts.join(',') === '1,2,2', 'the reloaded trials took two attempts: ' + attempts.join(','));
  for (let i = 0; i < trials.length; i++) {
    const row = trials[i];
    const mine = samples.filter((s) => s.trial === String(i + 1));
    check(mine.length > 10 && mine[0].t === '0', `trial ${i + 1}: ${mine.length} samples from t = 0`);
    // The ready cue is in no trial time: the page's first sample comes a frame after its timer started.
    check(Number(mine[1].t) < 0.5, `trial ${i + 1}: the first sample after the start at t = ${mine[1].t}`);
    // About 60 a second, as the consent says, and no more: one in each 1/60 s of the page's clock.
    // Counted to the trial's end: the page sends on until the answer that ended it arrives.
    const wall = Number(row.completion_time) / speed;  // [s]
    const within = mine.filter((s) => Number(s.t) <= Number(row.completion_time));
    check(within.length - 1 <= 60 * wall + 1,
      `trial ${i + 1}: ${within.length - 1} samples in ${wall.toFixed(2)} s of wall time, at most 60 a second`);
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
