#!/usr/bin/env node
// The recruitment side of `hrc serve` in headless Chromium, with the
// platforms' URL parameters (docs/study.md "Running on Prolific", "Running on
// MTurk", "The monitor"):
// - Prolific: a participant who fails the attention check is sent back with
//   the screen-out code; the same account in a new session is refused; one
//   who declines is sent back with the screen-out code; one who finishes is
//   sent to the completion URL only once the final answer is in the database;
//   with every place held the next sees "full", and after the monitor's switch
//   "closed". The platform's participant id is nowhere in the database.
// - The monitor: refused without its token, its figures with it, its switch.
// - MTurk: a HIT's preview makes no participant; a worker who declines is
//   submitted to MTurk's externalSubmit by a form, with the assignment.
// The platforms' own sites are never reached: their URLs are answered here.
// Usage: node platform.test.js HRC_BINARY SOURCE_DIR [--screenshots DIR]   (ctest runs it as browser.platform)
'use strict';

const { execFileSync } = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');

const harness = require('./harness');
const { hrc, shots } = harness.screenshotArgs('node platform.test.js HRC_BINARY SOURCE_DIR [--screenshots DIR]');
const playwright = harness.requireBrowser();
const results = harness.tally();
const { fail, ok, check } = results;

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'hrc-platform-browser-'));

async function stop(proc) { proc.kill('SIGTERM'); await new Promise((r) => proc.on('exit', r)); }

// Plays a participant through the API from where they are to the final
// question (the page then answers it): each decision the first remaining task.
async function playToFinal(url, id) {
  const call = async (method, p, body) => {
    const res = await fetch(url + '/api/participants/' + id + p, {
      method, headers: { 'Content-Type': 'application/json' }, body: body ? JSON.stringify(body) : undefined,
    });
    const json = await res.json();
    if (!res.ok) throw new Error(method + ' ' + p + ': ' + res.status + ' ' + JSON.stringify(json));
    return json;
  };
  for (let guard = 0; guard < 200; guard++) {
    const st = await call('GET', '');
    if (st.phase === 'final') return;
    if (st.phase === 'attention') await call('POST', '/attention', { single: 'orange', joint: 'cyan' });
    else if (st.phase === 'practice' || st.phase === 'trial') {
      let seg = (await call('POST', '/trial', { seq: st.seq })).segment;
      while (seg.pending) seg = await call('POST', '/decide', { seq: seg.seq, step: seg.step, task: seg.remaining[0] });
    } else if (st.phase === 'preference') await call('POST', '/preference', { block: st.block, colour: 'red' });
    else if (st.phase === 'survey') {
      const likert = {};
      for (const c of st.colours) likert[c] = Array(11).fill(5);
      await call('POST', '/survey', { likert, most: 'red', least: 'blue' });
    } else throw new Error('unexpected phase ' + st.phase);
  }
  throw new Error('the participant did not reach the final question');
}

async function prolific(browser) {
  const db = path.join(tmp, 'prolific.sqlite');
  const { proc, url, token, out } = await harness.startServer(hrc, db, ['--platform', 'prolific', '--completion-code', 'C0MPLETE',
    '--screen-out-code', 'SCREENOUT', '--attention-screen-out', '--participants', '2']);
  check(/the consent says about \d+ minutes \(estimated from the design/.test(out), 'the start-up line says the consent\'s minutes: ' + out);
  const context = browser.context;
  const problems = [];
  // Prolific's site is answered here, and what the page sent it kept.
  const arrivals = [];
  await context.route('https://app.prolific.com/**', (route) => {
    arrivals.push(route.request().url());
    route.fulfill({ status: 200, contentType: 'text/html', body: '<!DOCTYPE html><title>Prolific</title><p>back on Prolific</p>' });
  });
  const open = async (pid, session, name) => {
    const page = await context.newPage();
    page.on('pageerror', (e) => problems.push(name + ': page error: ' + e.message));
    page.on('console', (m) => {
      // A refused request is the browser's console error by design (the 409 of a repeat); any other is a problem.
      if ((m.type() === 'error' || m.type() === 'warning') && !/status of 409/.test(m.text())) problems.push(name + ': console: ' + m.text());
    });
    await page.goto(`${url}/?PROLIFIC_PID=${pid}&STUDY_ID=study1&SESSION_ID=${session}&speed=400`);
    return page;
  };
  const phase = (page, name) => page.waitForFunction((p) => document.body.dataset.phase === p, name, { timeout: 30000 });
  const shot = async (page, name) => { if (shots) await page.screenshot({ path: path.join(shots, name + '.png'), fullPage: true }); };
  try {
    // 1. A wrong answer to the attention check: screened out, back to Prolific with the screen-out code.
    const a = await open('aaaaaaaaaaaaaaaaaaaaaaa1', 'sa', 'screened');
    await phase(a, 'consent');
    const minutes = await a.textContent('#consent-minutes');
    check(/^\d+$/.test(minutes) && Number(minutes) >= 20 && Number(minutes) <= 60, 'the consent states the minutes: ' + minutes);
    await a.click('#agree');
    await phase(a, 'instructions');
    await a.click('#to-attention');
    await a.selectOption('#att-single', 'red');
    await a.selectOption('#att-joint', 'cyan');
    await a.click('#att-submit');
    await phase(a, 'screened-out');
    await shot(a, 'platform-screened-out');
    await a.waitForURL('https://app.prolific.com/**', { timeout: 10000 });
    check(a.url() === 'https://app.prolific.com/submissions/complete?cc=SCREENOUT', 'screened out to ' + a.url());

    // 2. The same Prolific account, a new session, in another browser (this
    // one's storage cleared; in the same browser the page would go on with
    // its participant): refused with a clear page.
    const wipe = await context.newPage();
    await wipe.goto(url + '/api/participants/none');
    await wipe.evaluate(() => localStorage.clear());
    await wipe.close();
    const again = await open('aaaaaaaaaaaaaaaaaaaaaaa1', 'sa2', 'repeat');
    await phase(again, 'refused');
    const said = await again.textContent('#refused-text');
    check(/already taken part/.test(said), 'a repeat participant is told: ' + said);
    await shot(again, 'platform-repeat');
    await again.close();

    // 3. Declines the consent: back with the screen-out code.
    const d = await open('ddddddddddddddddddddddd4', 'sd', 'declined');
    await phase(d, 'consent');
    await d.click('#decline');
    await d.waitForURL('https://app.prolific.com/**', { timeout: 10000 });
    check(d.url() === 'https://app.prolific.com/submissions/complete?cc=SCREENOUT', 'declined to ' + d.url());

    // 4. Finishes: the page answers the final question, then goes to the completion URL.
    const f = await open('fffffffffffffffffffffff6', 'sf', 'finisher');
    await phase(f, 'consent');
    await f.click('#agree');
    await phase(f, 'instructions');
    const id = await f.evaluate(() => new URLSearchParams(location.search).get('p'));
    await playToFinal(url, id);
    await f.reload();
    await phase(f, 'final');
    await f.click('#final-yes');
    await phase(f, 'done');
    check(await f.isVisible('#screen-done .returning'), 'the final screen says the page returns to the platform');
    await shot(f, 'platform-done');
    await f.waitForURL('https://app.prolific.com/**', { timeout: 10000 });
    check(f.url() === 'https://app.prolific.com/submissions/complete?cc=C0MPLETE', 'completed to ' + f.url());
    // The redirect came from the answer to the final question, which is committed before it is sent.
    const exported = path.join(tmp, 'prolific-export');
    execFileSync(hrc, ['study', 'export', '--db', db, '--out', exported]);
    const people = harness.readCsv(path.join(exported, 'participants.csv'));
    const done = people.filter((p) => p.completed === '1');
    check(done.length === 1 && done[0].completion_code === 'C0MPLETE' && done[0].platform_session === 'sf',
      'the finisher in participants.csv: ' + JSON.stringify(done));

    // 5. Two places: one is held by a player, the other finished; the next sees "full".
    const p = await open('ppppppppppppppppppppppp7', 'sp', 'player');
    await phase(p, 'consent');
    await p.click('#agree');
    await phase(p, 'instructions');
    const q = await open('qqqqqqqqqqqqqqqqqqqqqqq8', 'sq', 'waiting');
    await phase(q, 'full');
    await shot(q, 'platform-full');

    // 6. The monitor: nothing without the token; its figures with it; its switch closes enrolment.
    const refused = await fetch(url + '/api/monitor');
    check(refused.status === 403, 'the monitor\'s API without the token: ' + refused.status);
    const m = await context.newPage();
    m.on('dialog', (dialog) => dialog.accept());
    await m.goto(url + '/monitor');
    await m.waitForFunction(() => !document.getElementById('error').classList.contains('hidden'), null, { timeout: 10000 });
    check(/#TOKEN/.test(await m.textContent('#error')), 'the monitor without its token says how to open it');
    await m.goto(url + '/monitor#' + token);
    await m.waitForFunction(() => document.body.dataset.loaded === 'yes', null, { timeout: 10000 });
    const cell = (table, row) => m.$eval(`#${table}`, (t, r) => {
      const tr = [...t.querySelectorAll('tr')].find((x) => x.cells[0].textContent.startsWith(r));
      return tr ? tr.cells[1].textContent : null;
    }, row);
    check(await cell('enrolment-table', 'finished') === '1 of 2', 'monitor: finished ' + await cell('enrolment-table', 'finished'));
    check(await cell('enrolment-table', 'playing now') === '1', 'monitor: playing ' + await cell('enrolment-table', 'playing now'));
    check(await cell('enrolment-table', 'screened out') === '1', 'monitor: screened out');
    check(await cell('attention', 'failed') === '1', 'monitor: attention failures');
    check(/^\$\d+\.\d\d$/.test(await cell('money', 'bonuses owed')), 'monitor: bonuses owed ' + await cell('money', 'bonuses owed'));
    check(/min \(1 finished\)/.test(await cell('money', 'median session')), 'monitor: median session ' + await cell('money', 'median session'));
    check((await m.textContent('#enrolment-status')).startsWith('full'), 'monitor: enrolment ' + await m.textContent('#enrolment-status'));
    if (shots) await m.screenshot({ path: path.join(shots, 'monitor.png'), fullPage: true });
    await m.click('#enrolment-switch');
    await m.waitForFunction(() => document.getElementById('enrolment-status').textContent === 'closed', null, { timeout: 10000 });
    const late = await open('lllllllllllllllllllllll9', 'sl', 'late');
    await phase(late, 'closed');
    check(/not taking new participants/.test(await late.textContent('#screen-closed')), 'after the switch a newcomer sees "closed"');
    ok('Prolific: screened out, a repeat refused, declined, finished and returned, full, the monitor, closed');

    // The platform's participant ids are nowhere in the database's files.
    await stop(proc);
    let bytes = '';
    for (const f2 of fs.readdirSync(tmp).filter((n) => n.startsWith('prolific.sqlite'))) bytes += fs.readFileSync(path.join(tmp, f2), 'latin1');
    const leaked = ['aaaaaaaaaaaaaaaaaaaaaaa1', 'fffffffffffffffffffffff6', 'ppppppppppppppppppppppp7'].filter((x) => bytes.includes(x));
    check(leaked.length === 0 && bytes.includes('sf'), 'no platform participant id in the database: ' + leaked);
    check(problems.length === 0, 'page problems: ' + problems.join('; '));
    check(arrivals.length === 3, 'three arrivals on Prolific: ' + arrivals.join(' '));
  } finally {
    if (proc.exitCode === null) await stop(proc);
  }
}

async function mturk(browser) {
  const db = path.join(tmp, 'mturk.sqlite');
  const { proc, url } = await harness.startServer(hrc, db, ['--platform', 'mturk', '--screen-out-code', 'DECLINED']);
  const context = browser.context;
  const submitted = [];
  await context.route('https://workersandbox.mturk.com/**', (route) => {
    submitted.push({ url: route.request().url(), method: route.request().method(), body: route.request().postData() });
    route.fulfill({ status: 200, contentType: 'text/html', body: '<!DOCTYPE html><title>MTurk</title><p>submitted</p>' });
  });
  try {
    const page = await context.newPage();
    await page.goto(url + '/?assignmentId=ASSIGNMENT_ID_NOT_AVAILABLE&hitId=H1');
    await page.waitForFunction(() => document.body.dataset.phase === 'preview', null, { timeout: 10000 });
    const csp = (await page.request.get(url + '/')).headers()['content-security-policy'];
    check(/frame-ancestors https:\/\/www\.mturk\.com https:\/\/workersandbox\.mturk\.com/.test(csp),
      'MTurk may frame the page: ' + csp);
    await page.goto(url + '/?workerId=W1EXAMPLE&assignmentId=ASSIGN1&hitId=H1&turkSubmitTo=https%3A%2F%2Fworkersandbox.mturk.com');
    await page.waitForFunction(() => document.body.dataset.phase === 'consent', null, { timeout: 10000 });
    await page.click('#decline');
    await page.waitForURL('https://workersandbox.mturk.com/**', { timeout: 10000 });
    check(submitted.length === 1 && submitted[0].method === 'POST' &&
      submitted[0].url === 'https://workersandbox.mturk.com/mturk/externalSubmit' &&
      /assignmentId=ASSIGN1/.test(submitted[0].body) && /completion_code=DECLINED/.test(submitted[0].body),
    'the assignment is submitted to MTurk: ' + JSON.stringify(submitted));
    ok('MTurk: a preview makes no participant; a decline is submitted with its assignment');
  } finally {
    await stop(proc);
  }
  const out = path.join(tmp, 'mturk-export');
  execFileSync(hrc, ['study', 'export', '--db', db, '--out', out]);
  check(harness.readCsv(path.join(out, 'participants.csv')).length === 0, 'MTurk: the decline and the preview are no participants');
}

async function main() {
  const browser = await harness.launch(playwright, { width: 1100, height: 800 });
  try {
    await prolific(browser);
    await mturk(browser);
  } catch (e) {
    fail(e.stack || String(e));
  } finally {
    await browser.close();
  }
  fs.rmSync(tmp, { recursive: true, force: true });
  console.log(results.failures === 0 ? 'browser platform test passed' : `${results.failures} failure(s)`);
  process.exit(results.failures === 0 ? 0 : 1);
}

main();
