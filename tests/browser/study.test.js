#!/usr/bin/env node
// A whole participant session of `hrc serve` in headless Chromium (Debian's
// /usr/bin/chromium, driven by playwright-core; both from scripts/setup),
// done by clicking in the page: consent, instructions, the attention check,
// the four practice trials, 45 trials (one interrupted by a reload, which
// restarts it; one decision refused once with a 503, waited out and sent
// again), the five preference questions, the survey, the final
// question, the completion code. Then the exported data must hold exactly
// what was clicked: every chosen task in order, the preferences, every
// survey answer, the attention answers and the code. Also: no console
// errors, no request to any other origin; the consent is the choices study's
// (docs/study.md's text); every screen, and the trial screen with every
// layout, fits the three window sizes of harness.windowSizes; the restart
// notice is beside the board and goes at the first click; the title's bonus
// counts each trial's at its end.
// Usage: node study.test.js HRC_BINARY SOURCE_DIR [--screenshots DIR]   (ctest runs it as browser.study)
'use strict';

const { execFileSync } = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');

const harness = require('./harness');
const { hrc, src, shots } = harness.screenshotArgs('node study.test.js HRC_BINARY SOURCE_DIR [--screenshots DIR]');
const playwright = harness.requireBrowser();
const results = harness.tally();
const { fail, ok, check } = results;

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'hrc-study-browser-'));
const db = path.join(tmp, 'study.sqlite');

async function main() {
  // --pilot: the page's ?speed is honoured (a real study's server runs every trial in real time).
  const { proc, url } = await harness.startServer(hrc, db, ['--pilot']);
  const size = harness.windowSizes[1];  // a laptop's window: the screenshots of docs/study.md
  const browser = await harness.launch(playwright, size);
  const context = browser.context;
  const clicked = { trials: {}, prefs: [], survey: {}, most: null, least: null, code: null };
  try {
    const page = await context.newPage();
    const problems = [];
    let expected503 = 0;  // Chromium logs every 503 as an error, the test's own too
    page.on('console', (m) => {
      if (expected503 > 0 && /status of 503/.test(m.text())) { expected503--; return; }
      if (m.type() === 'error' || m.type() === 'warning') problems.push('console ' + m.type() + ': ' + m.text());
    });
    page.on('pageerror', (e) => problems.push('page error: ' + e.message));
    page.on('request', (r) => { if (!r.url().startsWith(url + '/')) problems.push('request to ' + r.url()); });
    const shot = async (name) => { if (shots) await page.screenshot({ path: path.join(shots, name + '.png'), fullPage: true }); };
    const phase = async (name) => page.waitForFunction((p) => document.body.dataset.phase === p, name, { timeout: 30000 });
    const fits = (what) => harness.checkFits(page, results, what, size);

    await page.goto(url + '/?speed=' + (shots ? 40 : 400));
    await phase('consent');
    // The choices study's consent says what it records: the chosen tasks and their times, no positions.
    const consent = await harness.shownConsent(page);
    check(/the tasks you choose in the game, in order, and how long you take to choose each, the times of the trials/.test(consent) &&
      !/position|steer|arrow keys/.test(consent), 'the consent says the choices study records the chosen tasks and times: ' + consent);
    check(consent === harness.documentedConsent(src, 'choices'), 'the consent is the one docs/study.md shows for the choices study');
    await fits('the consent');
    await shot('1-consent');
    await page.click('#agree');
    await phase('instructions');
    await fits('the instructions');
    await shot('2-instructions');
    await page.click('#to-attention');
    await phase('attention');
    await fits('the attention check');
    await page.selectOption('#att-single', 'orange');
    await page.selectOption('#att-joint', 'cyan');
    await shot('3-attention');
    await page.click('#att-submit');

    // Trials: click a choosable task whenever the page asks, "Next" when a trial is done.
    let trialsDone = 0, reloaded = false, decisions = 0, shotTrial = false, shotPractice = false, bonusSeen = 0;
    const fitted = new Set();  // the layouts whose trial screen was checked at the three window sizes (their tasks' places)
    const rng = (() => { let s = 12345; return () => (s = (s * 1103515245 + 12345) % 2147483648) / 2147483648; })();
    for (let guard = 0; guard < 5000; guard++) {
      await page.waitForFunction(() => (document.body.dataset.phase === 'trial' &&
        (document.body.dataset.choosing === 'yes' || document.body.dataset.trialDone !== undefined)) ||
        ['preference', 'survey'].includes(document.body.dataset.phase), null, { timeout: 30000 });
      const ph = await page.evaluate(() => document.body.dataset.phase);
      if (ph === 'survey') break;
      if (ph === 'preference') {
        const block = Number(await page.getAttribute('#screen-preference', 'data-block'));
        const colour = ['red', 'blue', 'yellow'][Math.floor(rng() * 3)];
        if (block === 1) { await fits('the preference question'); await shot('7-preference'); }
        await page.check(`input[name="pref"][value="${colour}"]`);
        await page.click('#pref-submit');
        clicked.prefs.push({ block, colour });
        await page.waitForFunction((b) => document.body.dataset.phase !== 'preference' ||
          document.querySelector('#screen-preference').dataset.block !== String(b), block, { timeout: 30000 });
        continue;
      }
      const title = await page.textContent('#trial-title');
      const practice = title.startsWith('Practice');
      const number = Number(title.match(/trial (\d+) of/i)[1]);
      const key = (practice ? 'p' : 't') + number;
      if (await page.evaluate(() => document.body.dataset.trialDone !== undefined)) {
        if (!practice) {
          // The bonus so far in the title counts this trial's at once.
          const won = Number(((await page.textContent('#trial-result')).match(/Bonus for this trial: (\d+)/) || [0, 0])[1]);
          bonusSeen += won;
          check(title.endsWith(`bonus so far: ${bonusSeen} cent${bonusSeen === 1 ? '' : 's'}`),
            `trial ${number}: the title counts its bonus (${won}) at its end: ${title}`);
        }
        if (number === 1) await fits(`a finished ${practice ? 'practice' : 'main'} trial`);
        if (!practice && number === 1) await shot('6-trial-done');
        trialsDone++;
        await page.click('#next-trial');
        await page.waitForFunction(() => document.body.dataset.trialDone === undefined, null, { timeout: 30000 });
        continue;
      }
      if (!practice) check(/bonus so far: \d+ cents?$/.test(title), 'the trial title shows the bonus so far: ' + title);
      // After the reload, trial 2 says that it starts again (until the first click), beside the board.
      const restarted = !practice && number === 2 && reloaded && clicked.trials[key].length === 0;
      if (restarted) {
        const said = await page.textContent('#trial-notice');
        check(/interrupted and starts again/.test(said) && await page.isVisible('#trial-notice'), 'the restart is said: "' + said + '"');
        const [notice, ground] = await page.evaluate(() => [document.getElementById('trial-notice').getBoundingClientRect().toJSON(),
          document.querySelector('#board .ground').getBoundingClientRect().toJSON()]);
        check(notice.right <= ground.left || ground.right <= notice.left || notice.bottom <= ground.top || ground.bottom <= notice.top,
          'the restart notice does not cover the board: ' + JSON.stringify([notice, ground]));
      }
      // Every layout's board (the 4 practice layouts and the 15 stimuli), the first time it is played, at the three sizes.
      const layout = await page.$$eval('#board g.task', (gs) => gs.map((g) => g.getAttribute('transform')).join());
      if (!fitted.has(layout)) { fitted.add(layout); await fits(`${key}, asked to choose`); }
      const choosable = await page.$$eval('#board g.task.choosable', (gs) => gs.map((g) => g.dataset.task));
      check(choosable.length > 0, key + ': asked to choose, but no task is choosable');
      if (!clicked.trials[key]) clicked.trials[key] = [];
      if (practice && number === 1 && clicked.trials[key].length === 1 && !shotPractice) { await shot('4-practice-trial'); shotPractice = true; }
      if (!practice && number === 1 && clicked.trials[key].length === 2 && !shotTrial) { await shot('5-trial'); shotTrial = true; }
      // A reload in the middle of trial 2: it must restart from its beginning.
      if (!practice && number === 2 && clicked.trials[key].length === 1 && !reloaded) {
        reloaded = true;
        await page.reload();
        clicked.trials[key] = [];
        continue;
      }
      const task = choosable[Math.floor(rng() * choosable.length)];
      const before = await page.evaluate(() => document.body.dataset.step);
      // Trial 4's first click meets a full server (a 503 with Retry-After: 1, made here; cli.serve_capacity
      // checks the server's own): the page says so, waits, and sends the same decision again, and the
      // trial goes on (the export below has it in one attempt).
      const refuse = !practice && number === 4 && clicked.trials[key].length === 0;
      let decideRequests = 0;
      if (refuse) {
        expected503 = 1;
        await page.route('**/decide', (route) => (decideRequests++ === 0
          ? route.fulfill({ status: 503, headers: { 'Retry-After': '1' }, contentType: 'application/json',
            body: JSON.stringify({ error: 'the study is full at the moment: (the browser test)' }) })
          : route.continue()));
      }
      if (!practice && number === 3 && clicked.trials[key].length === 0) {
        // Trial 3's first choice by keyboard: Tab to the task (its blue focus ring), Enter.
        let focused = null;
        for (let tab = 0; tab < 12 && focused !== task; tab++) {
          await page.keyboard.press('Tab');
          focused = await page.evaluate(() => document.activeElement && document.activeElement.dataset.task);
        }
        check(focused === task, `Tab reaches the choosable task ${task} (focused: ${focused})`);
        const ring = await page.$eval(`#board g.task[data-task="${task}"] circle.body`, (c) => getComputedStyle(c).stroke);
        check(ring === 'rgb(37, 99, 235)', 'the focused task shows its ring: ' + ring);
        await page.keyboard.press('Enter');
      } else {
        await page.click(`#board g.task[data-task="${task}"]`);
      }
      clicked.trials[key].push(task);
      decisions++;
      if (restarted) {
        await page.waitForFunction(() => document.getElementById('trial-notice').textContent === '', null, { timeout: 2000 })
          .then(() => ok('the restart notice goes at the first click'), () => fail('the restart notice stays after the first click'));
      }
      if (refuse) {
        await page.waitForFunction(() => /^The study is full at the moment; this page tries again by itself/
          .test(document.getElementById('trial-notice').textContent), null, { timeout: 5000 });
        await shot('8-full');
      }
      // The next decision is due, or the trial is done (a fast animation may have passed "choosing" already).
      await page.waitForFunction((b) => document.body.dataset.step !== b || document.body.dataset.trialDone !== undefined,
        before, { timeout: 30000 });
      if (refuse) {
        await page.unroute('**/decide');
        check(decideRequests === 2, `the refused decision was sent again once (${decideRequests} decide requests)`);
        check(expected503 === 0, 'the browser saw the 503');
        const said = await page.textContent('#trial-notice') + await page.textContent('#status');
        check(!/full|starts again/.test(said), 'after the retry the notice is cleared: "' + said + '"');
      }
    }
    check(trialsDone === 49, `${trialsDone} trials finished in the page, expected 4 + 45`);
    check(reloaded, 'the reload happened');
    check(fitted.size === 4 + 15, `the trial screen was checked with every layout: ${fitted.size} of 4 + 15`);

    await phase('survey');
    await fits('the survey');
    // Continue with one Likert row of the red robot and the "least" question left: both marked, the first in view.
    for (let i = 1; i < 11; i++) await page.check(`input[name="l-red-${i}"][value="4"]`);
    await page.check('input[name="most"][value="blue"]');
    await page.click('#survey-submit');
    const marked = await page.$$eval('#screen-survey .missing', (els) => els.map((e) => e.id || e.tagName));
    const warning = await page.textContent('#survey-missing');
    // One red row, the blue and yellow tables' 11 each, and the "least" question.
    check(marked.length === 1 + 2 * 11 + 1 && marked.includes('least-options') && /\b24 are not answered/.test(warning),
      `the missing answers are marked (${marked.length}): "${warning}"`);
    check(await page.evaluate(() => document.body.dataset.phase) === 'survey', 'an incomplete survey is not sent');
    const colours = ['red', 'blue', 'yellow'];
    for (const c of colours) {
      clicked.survey[c] = [];
      for (let i = 0; i < 11; i++) {
        const v = 1 + Math.floor(rng() * 7);
        await page.check(`input[name="l-${c}-${i}"][value="${v}"]`);
        clicked.survey[c].push(v);
      }
    }
    clicked.most = 'blue'; clicked.least = 'yellow';
    await page.check('input[name="least"][value="yellow"]');
    check((await page.$$('#screen-survey .missing')).length === 0 && !(await page.isVisible('#survey-missing')),
      'answering clears the marks and the warning');
    await page.check('input[name="most"][value="blue"]');
    await page.check('input[name="least"][value="yellow"]');
    await shot('8-survey');
    await page.click('#survey-submit');
    await phase('final');
    await fits('the final question');
    await shot('9-final');
    await page.click('#final-yes');
    await phase('done');
    check((await page.textContent('#bonus')) === `Your bonus: $${(bonusSeen / 100).toFixed(2)}.`,
      `the final bonus is the trials' ${bonusSeen} cents: ${await page.textContent('#bonus')}`);
    clicked.code = (await page.textContent('#code')).trim();
    check(/site that recruited you/.test(await page.textContent('#screen-done')), 'the final screen says where the code goes');
    await shot('10-done');
    check(/^HRC-[0-9A-F]{10}$/.test(clicked.code), 'completion code ' + clicked.code);
    check(problems.length === 0, 'page problems: ' + problems.join('; '));
    ok(`a whole session by clicking: ${decisions} task clicks, ${clicked.prefs.length} preferences, 33 Likert answers, code ${clicked.code}`);
  } finally {
    await browser.close();
    proc.kill('SIGTERM');
    await new Promise((r) => proc.on('exit', r));
  }

  // What the database holds is what was clicked.
  const out = path.join(tmp, 'export');
  execFileSync(hrc, ['study', 'export', '--db', db, '--out', out]);
  const people = harness.readCsv(path.join(out, 'participants.csv'));
  check(people.length === 1, 'one participant');
  const me = people[0];
  check(me.completed === '1' && me.completion_code === clicked.code, 'participants.csv: ' + JSON.stringify(me));
  check(me.attention_colours_ok === '1' && me.attention_final === '1', 'attention answers: ' + JSON.stringify(me));
  const colourOf = {};
  for (const kv of me.colours.split(';')) { const [robot, colour] = kv.split('='); colourOf[robot] = colour; }
  const trials = harness.readCsv(path.join(out, 'trials.csv'));
  check(trials.length === 45, trials.length + ' trials exported');
  const choices = harness.readCsv(path.join(out, 'choices.csv'));
  // Trials in order: trial k's decisions are the clicks of "t" + k.
  let k = 0, mismatches = 0;
  for (const t of trials) {
    k++;
    const chosen = choices.filter((c) => c.seed === t.seed && c.layout === t.layout).map((c) => c.chosen);
    const want = clicked.trials['t' + k] || [];
    if (JSON.stringify(chosen) !== JSON.stringify(want)) {
      mismatches++;
      fail(`trial ${k}: database has ${chosen}, the page clicked ${want}`);
    }
  }
  check(mismatches === 0, 'every trial\'s decisions are the clicks');
  // Each click's response time, as the page measured it (the test clicks at once, so a little over 0).
  const timed = choices.filter((c) => c.response_ms !== '' && Number(c.response_ms) >= 0 && Number(c.response_ms) < 60000);
  check(choices.length > 0 && timed.length === choices.length,
    `${timed.length} of ${choices.length} decisions have a response time`);
  // Every attempt is in the export: trial 2 was reloaded once, the others ran once, at the page's speed.
  const speedAsked = String(shots ? 40 : 400);
  for (let i = 0; i < trials.length; i++) {
    const t = trials[i], want = i === 1 ? ['2', 'reload'] : ['1', ''];
    check(t.attempts === want[0] && t.restarts === want[1] && t.speed === speedAsked,
      `trial ${i + 1}: attempts ${t.attempts}, restarts "${t.restarts}", speed ${t.speed}; expected ${want[0]}, "${want[1]}", ${speedAsked}`);
  }
  check(Number(me.session_seconds) > 0 && Number(me.finished) - Number(me.consented) === Number(me.session_seconds),
    'the session\'s times: ' + JSON.stringify(me));
  const prefs = harness.readCsv(path.join(out, 'preferences.csv'));
  for (const p of clicked.prefs) {
    const rows = prefs.filter((r) => Number(r.block) === p.block);
    const chosen = rows.filter((r) => r.chosen === '1');
    check(rows.length === 3 && chosen.length === 1 && chosen[0].colour === p.colour,
      `preference ${p.block}: clicked ${p.colour}, database ${JSON.stringify(chosen)}`);
  }
  check(prefs.length === 15, prefs.length + ' preference rows');
  const survey = harness.readCsv(path.join(out, 'survey.csv'));
  const order = [['fluency', 1], ['fluency', 2], ['contribution', 1], ['contribution', 2], ['contribution', 3], ['trust', 1],
    ['trust', 2], ['capability', 1], ['capability', 2], ['perceptiveness', 1], ['perceptiveness', 2]];
  for (const c of ['red', 'blue', 'yellow']) {
    order.forEach(([scale, item], i) => {
      const row = survey.find((r) => r.colour === c && r.scale === scale && r.item === String(item));
      check(row && Number(row.response) === clicked.survey[c][i], `survey ${c} ${scale} ${item}: ${row && row.response} vs ${clicked.survey[c][i]}`);
    });
    const most = survey.find((r) => r.colour === c && r.item === 'most');
    const least = survey.find((r) => r.colour === c && r.item === 'least');
    check(most && most.response === (c === clicked.most ? '1' : '0'), 'most ' + c);
    check(least && least.response === (c === clicked.least ? '1' : '0'), 'least ' + c);
  }
  // The robots' colours in the exports are the participant's.
  for (const r of prefs) check(colourOf[r.robot] === r.colour, 'preference colour ' + JSON.stringify(r));
  ok('the database holds what was clicked (decisions, preferences, survey, attention, code)');
}

main().then(() => {
  fs.rmSync(tmp, { recursive: true, force: true });
  if (results.failures) { console.log(results.failures + ' failure(s)'); process.exit(1); }
  console.log('all study browser tests passed');
}, (e) => {
  console.log('FAIL: ' + (e && e.stack || e));
  process.exit(1);
});
