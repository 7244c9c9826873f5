// What the browser tests share: Debian's Chromium (/usr/bin/chromium) driven
// by playwright-core from tests/browser/node_modules, both installed by
// scripts/setup; a headless context on a fresh profile; and the tally of
// checks, printed as "ok: ..." and "FAIL: ..." lines.
'use strict';

const fs = require('fs');
const os = require('os');
const path = require('path');

const chromiumPath = '/usr/bin/chromium';

// Exits 1 with what to install when either is missing, before a test does any work.
function requireBrowser() {
  let playwright;
  try {
    playwright = require(path.join(__dirname, 'node_modules', 'playwright-core'));
  } catch (e) {
    console.error('FAIL: tests/browser/node_modules/playwright-core is missing: run scripts/setup (npm ci in tests/browser)');
    process.exit(1);
  }
  if (!fs.existsSync(chromiumPath)) {
    console.error('FAIL: ' + chromiumPath + ' is missing: run scripts/setup (Debian package chromium)');
    process.exit(1);
  }
  return playwright;
}

// A headless Chromium context on a new profile folder; close() closes it and
// removes the folder. No background traffic, so that a test can require that
// a page makes no request it did not ask for.
async function launch(playwright, viewport) {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'hrc-chromium-profile-'));
  const context = await playwright.chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    viewport,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  return {
    context,
    profile,
    async close() {
      await context.close();
      fs.rmSync(profile, { recursive: true, force: true });
    },
  };
}

// The command line of a test that may save screenshots: HRC_BINARY SOURCE_DIR
// [--screenshots DIR]. Exits 2 with `usage` when the first two are missing.
function screenshotArgs(usage) {
  const [hrcArg, srcArg, ...rest] = process.argv.slice(2);
  if (!hrcArg || !srcArg) {
    console.error('usage: ' + usage);
    process.exit(2);
  }
  const at = rest.indexOf('--screenshots');
  return { hrc: path.resolve(hrcArg), src: path.resolve(srcArg), shots: at >= 0 ? path.resolve(rest[at + 1]) : null };
}

// The checks' tally.
function tally() {
  const t = { failures: 0, passes: 0 };
  t.fail = (msg) => { t.failures++; console.log('FAIL: ' + msg); };
  t.ok = (msg) => { t.passes++; console.log('ok: ' + msg); };
  t.check = (cond, msg) => { if (!cond) t.fail(msg); return cond; };
  return t;
}

// `hrc serve --db DB --port 0 ARGS...`; resolves with { proc, url, token, out }
// once it has printed its start-up lines: the URL (without the final /), the
// monitor's with its token, and the consent's minutes (the last).
function startServer(hrc, db, args) {
  const { spawn } = require('child_process');
  return new Promise((resolve, reject) => {
    const proc = spawn(hrc, ['serve', '--db', db, '--port', '0', ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/(http:\/\/[^ ]+)\/monitor#([0-9a-f]{32})/);
      if (m && /the consent says .*\n/.test(out)) resolve({ proc, url: m[1], token: m[2], out });
    });
    proc.stderr.on('data', (d) => { err += d; });
    proc.on('exit', (code) => reject(new Error('hrc serve exited ' + code + ': ' + err)));
  });
}

// A CSV file of the export as objects by column; these files have no quoted
// fields with commas (ids, colours, numbers; "remaining" uses ';').
function readCsv(file) {
  const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  return lines.slice(1).map((l) => { const f = l.split(','); const o = {}; header.forEach((h, i) => { o[h] = f[i]; }); return o; });
}

// The windows the study page must fit (docs/study.md "The procedure"): a
// small laptop's, a 1366x768 laptop's inside the browser's own bars, a
// desktop's. The study and keys tests play at `windowSizes[1]`.
const windowSizes = [{ width: 1280, height: 720 }, { width: 1366, height: 657 }, { width: 1920, height: 1080 }];

// At each of windowSizes, on the screen the page shows now: every button shown,
// and every task marker of the board, lies inside the window, and the trial
// screen does not scroll (the keys study takes the arrow keys). Then back to `size`.
async function checkFits(page, results, what, size) {
  for (const s of windowSizes) {
    await page.setViewportSize(s);
    const out = await page.evaluate(() => {
      const W = document.documentElement.clientWidth, H = document.documentElement.clientHeight;
      const outside = [];
      let buttons = 0, tasks = 0;
      for (const e of document.querySelectorAll('.screen.active button, .screen.active #board g.task')) {
        const r = e.getBoundingClientRect();
        if (r.width === 0 && r.height === 0) continue;  // not shown (display: none)
        if (e.tagName === 'BUTTON') buttons++; else tasks++;
        if (r.left < 0 || r.top < 0 || r.right > W || r.bottom > H)
          outside.push(`${e.id || 'task ' + e.dataset.task} at (${r.left.toFixed(0)}, ${r.top.toFixed(0)})-(${r.right.toFixed(0)}, ${r.bottom.toFixed(0)})`);
      }
      const phase = document.body.dataset.phase;
      const scrolls = phase === 'trial' && document.documentElement.scrollHeight > H;
      return { W, H, outside, buttons, tasks, scrolls, phase };
    });
    (out.outside.length === 0 && !out.scrolls && out.buttons + out.tasks > 0 ? results.ok : results.fail)(
      `${what} fits ${s.width}x${s.height} (${out.buttons} buttons and ${out.tasks} tasks checked in ${out.W}x${out.H})` +
      (out.outside.length ? '; outside: ' + out.outside.join(', ') : '') + (out.scrolls ? '; the trial scrolls' : ''));
  }
  await page.setViewportSize(size);
}

// The consent's text as the page shows it, and as docs/study.md shows it for
// `control` (the block quote after its "<!-- consent: CONTROL -->" line), each
// with its whitespace and markdown's emphasis collapsed and the minutes as N.
async function shownConsent(page) {
  const text = await page.innerText('#screen-consent .consent-text');
  const minutes = await page.textContent('#consent-minutes');
  return text.replace(/\s+/g, ' ').trim().replace('about ' + minutes + ' minutes', 'about N minutes');
}
function documentedConsent(src, control) {
  const doc = fs.readFileSync(path.join(src, 'docs', 'study.md'), 'utf8').split('\n');
  const at = doc.indexOf('<!-- consent: ' + control + ' -->');
  if (at < 0) return null;
  const quote = [];
  for (let i = at + 1; i < doc.length && doc[i].startsWith('>'); i++) quote.push(doc[i].replace(/^> ?/, ''));
  return quote.join(' ').replace(/\*\*/g, '').replace(/\s+/g, ' ').trim();
}

module.exports = { requireBrowser, launch, tally, screenshotArgs, startServer, readCsv, windowSizes, checkFits,
                   shownConsent, documentedConsent };
