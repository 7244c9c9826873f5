// The study page of `hrc serve` (docs/study.md). The server runs every trial
// with hrc's engine and robots; this page shows the screens, sends the
// participant's answers and clicks, and animates the motion the server returns.
'use strict';

(function () {
  const params = new URLSearchParams(location.search);
  // Animation speed: 1 is real time (the paper's). Larger values are for
  // piloting and tests, and only a pilot server (hrc serve --pilot) runs them.
  const askedSpeed = Math.max(0.1, Math.min(1000, Number(params.get('speed')) || 1));
  let speed = 1;
  let recovering = false;  // the next trial start recovers a trial this page was running
  const colourFill = { red: '#dc2626', blue: '#2563eb', yellow: '#eab308', gray: '#9ca3af' };
  const svgNS = 'http://www.w3.org/2000/svg';
  // The recruiting platform's ids in the address (docs/study.md "Running on
  // Prolific", "Running on MTurk"); the server reads those of its platform.
  const platformParams = {};
  for (const k of ['PROLIFIC_PID', 'STUDY_ID', 'SESSION_ID', 'workerId', 'assignmentId', 'hitId', 'turkSubmitTo'])
    if (params.get(k)) platformParams[k] = params.get(k);
  // One stored participant per platform account, so that two people on one browser are two participants.
  const storageKey = 'hrc-participant' + (platformParams.PROLIFIC_PID || platformParams.workerId
    ? ':' + (platformParams.PROLIFIC_PID || platformParams.workerId) : '');
  let participant = params.get('p') || readStored();
  let current = null;  // the last state from the server
  let trial = null;    // the running trial
  let fullRetry = null;  // the next look for a free place, while the study is full

  function readStored() { try { return localStorage.getItem(storageKey); } catch (e) { return null; } }
  function store(id) { try { localStorage.setItem(storageKey, id); } catch (e) { /* private mode: the URL keeps it */ } }
  const $ = (id) => document.getElementById(id);

  function show(name) {
    const said = statusText();  // what the page says goes on saying on the next screen, in that screen's place
    for (const s of document.querySelectorAll('.screen')) s.classList.toggle('active', s.id === 'screen-' + name);
    document.body.dataset.phase = name;
    status(said);
    window.scrollTo(0, 0);
  }
  // What the page says about the study itself (a restart, a lost connection, a
  // full server): on the trial screen in the panel beside the board, so that it
  // never covers a task; elsewhere at the top of the window.
  function statusBox() { return document.body.dataset.phase === 'trial' ? $('trial-notice') : $('status'); }
  function status(text) {
    const box = statusBox();
    for (const b of [$('status'), $('trial-notice')]) b.textContent = b === box ? text || '' : '';
    $('status').classList.toggle('hidden', !$('status').textContent);
  }
  function statusText() { return statusBox().textContent; }

  class HttpError extends Error { constructor(code, message) { super(message); this.code = code; } }
  const fullText = 'The study is full at the moment; this page tries again by itself in a few seconds (or try again in a minute).';
  async function api(method, path, body) {
    for (let waited = false; ; waited = true) {
      let res;
      try {
        res = await fetch('/api/participants' + path, {
          method, headers: body ? { 'Content-Type': 'application/json' } : {},
          body: body ? JSON.stringify(body) : undefined, cache: 'no-store',
        });
      } catch (e) { throw new HttpError(0, 'connection lost'); }
      let json = null;
      try { json = await res.json(); } catch (e) { /* handled below */ }
      // A 503 (every connection of the server in use) is refused before the
      // request is looked at: nothing happened, so the same request goes again
      // after its Retry-After, and a trial goes on where it was.
      if (res.status === 503) {
        status(fullText);
        const after = Number(res.headers.get('Retry-After'));
        await new Promise((r) => setTimeout(r, 1000 * (after > 0 ? Math.min(after, 60) : 3)));
        continue;
      }
      if (waited && statusText() === fullText) status('');
      if (!res.ok) throw new HttpError(res.status, (json && json.error) || res.statusText);
      return json;
    }
  }
  const act = (action, body) => api('POST', '/' + participant + '/' + action, body);

  // Every failure ends here: a lost connection is retried; anything else
  // re-reads the state, which resumes where the participant is (an
  // interrupted trial restarts from its beginning).
  async function recover(err) {
    if (trial) recovering = true;
    if (err && err.code === 0) status('The connection to the study was lost; retrying…');
    for (let wait = 1000; ; wait = Math.min(wait * 2, 10000)) {
      try { await load(); status(''); return; } catch (e) {
        if (e.code === 404) { status('This study session is unknown; please contact the researcher.'); return; }
        status(e.code === 429 ? 'Many people are starting the study at this moment; please wait, it will begin shortly…'
          : 'The connection to the study was lost; retrying…');
        await new Promise((r) => setTimeout(r, wait));
      }
    }
  }
  function guard(f) { return (...args) => f(...args).catch(recover); }

  async function load() {
    if (!participant) {
      let made;
      try {
        made = await api('POST', '', { platform: platformParams });
      } catch (e) {
        // Refused for good (a repeat participant, an address without the platform's ids): said, not retried.
        if (e.code === 400 || e.code === 409) { $('refused-text').textContent = e.message; show('refused'); return; }
        throw e;
      }
      if (made.preview) { show('preview'); return; }  // an MTurk HIT before it is accepted
      participant = made.participant;
    }
    store(participant);
    if (params.get('p') !== participant) {
      params.set('p', participant);
      history.replaceState(null, '', location.pathname + '?' + params.toString());
    }
    render(await api('GET', '/' + participant));
  }

  function render(state) {
    current = state;
    speed = state.pilot ? askedSpeed : 1;
    document.body.dataset.control = state.control || 'choices';
    switch (state.phase) {
      case 'consent':
        $('consent-minutes').textContent = String(state.minutes);
        if (state.enrolment === 'closed') show('closed');
        else if (state.enrolment === 'full') {
          show('full');
          clearTimeout(fullRetry);  // one retry pending at a time
          fullRetry = setTimeout(() => load().catch(recover), 30000);
        }
        else show('consent');
        break;
      case 'declined': leave(state, 'declined'); break;
      case 'screened_out': leave(state, 'screened-out'); break;
      case 'timed_out': leave(state, 'timed-out'); break;
      case 'attention': show('instructions'); break;
      case 'practice': case 'trial': startTrial(state.seq).catch(recover); break;
      case 'preference': showPreference(state); break;
      case 'survey': showSurvey(state); break;
      case 'final': show('final'); break;
      case 'done':
        $('bonus').textContent = 'Your bonus: $' + (state.bonus_cents / 100).toFixed(2) + '.';
        leave(state, 'done');
        break;
      default: status('Unknown phase ' + state.phase);
    }
  }

  // The end of a session (finished, declined, screened or timed out): its
  // screen, with the code to paste back, or the way back to the platform,
  // taken at once: the state is the server's answer after the last commit.
  function leave(state, screen) {
    const code = state.completion_code;
    for (const e of document.querySelectorAll('#screen-' + screen + ' .code-box')) e.classList.toggle('hidden', !code);
    for (const e of document.querySelectorAll('#screen-' + screen + ' .code')) e.textContent = code || '';
    const r = state.redirect;
    for (const e of document.querySelectorAll('#screen-' + screen + ' .returning')) e.classList.toggle('hidden', !r);
    for (const e of document.querySelectorAll('#screen-' + screen + ' .paste')) e.classList.toggle('hidden', !!r);
    show(screen);
    if (!r) return;
    document.body.dataset.redirect = r.url;  // for tests: where the page goes
    if (r.method === 'POST') {
      // MTurk: the assignment is submitted by a form, from the HIT's frame.
      const form = document.createElement('form');
      form.method = 'POST';
      form.action = r.url;
      for (const [k, v] of Object.entries(r.fields)) {
        const input = document.createElement('input');
        input.type = 'hidden'; input.name = k; input.value = v; form.appendChild(input);
      }
      document.body.appendChild(form);
      setTimeout(() => form.submit(), 1500);
    } else {
      setTimeout(() => location.assign(r.url), 1500);
    }
  }

  // --- consent, instructions, attention -----------------------------------
  $('agree').addEventListener('click', guard(async () => render(await act('consent', { consent: true }))));
  $('decline').addEventListener('click', guard(async () => render(await act('consent', { consent: false }))));
  $('full-retry').addEventListener('click', guard(load));
  $('to-attention').addEventListener('click', () => show('attention'));
  for (const id of ['att-single', 'att-joint']) {
    const sel = $(id);
    for (const c of ['choose…', 'red', 'orange', 'green', 'cyan', 'purple', 'gray']) {
      const o = document.createElement('option');
      o.value = c === 'choose…' ? '' : c; o.textContent = c; sel.appendChild(o);
    }
  }
  $('att-submit').addEventListener('click', guard(async () => {
    const single = $('att-single').value, joint = $('att-joint').value;
    if (!single || !joint) { status('Please answer both questions.'); return; }
    status('');
    render(await act('attention', { single, joint }));
  }));

  // --- trials ---------------------------------------------------------------
  function el(name, attrs, parent) {
    const e = document.createElementNS(svgNS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }

  // The board is drawn in the layout's units (the viewBox): the window's size
  // scales the picture only, never the positions the keys study records.
  function drawBoard(layout, colour) {
    const board = $('board');
    board.replaceChildren();
    const pts = [layout.human, layout.robot, ...layout.tasks.map((t) => t.pos)];
    const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
    const lo = Math.min(0, ...xs, ...ys) - 1, hi = Math.max(10, ...xs, ...ys) + 1;
    board.setAttribute('viewBox', `${lo} ${lo} ${hi - lo} ${hi - lo}`);
    // The svg fills its cell and the square board is fitted into it, centred: this rect is the board.
    el('rect', { class: 'ground', x: lo, y: lo, width: hi - lo, height: hi - lo }, board);
    const bounds = [lo + 0.3, hi - 0.3];  // where a steered avatar may go: inside the board
    const tasks = {};
    for (const t of layout.tasks) {
      const g = el('g', { class: 'task', 'data-task': t.id, transform: `translate(${t.pos[0]} ${t.pos[1]})` }, board);
      el('circle', { r: 0.45, class: 'body ' + (t.joint ? 'task-joint' : 'task-single') }, g);
      if (t.joint) { el('circle', { cx: -0.14, r: 0.08, class: 'dot' }, g); el('circle', { cx: 0.14, r: 0.08, class: 'dot' }, g); }
      else el('circle', { r: 0.08, class: 'dot' }, g);
      const title = el('title', {}, g); title.textContent = (t.joint ? 'joint task ' : 'one-agent task ') + t.id;
      g.addEventListener('click', () => choose(t.id));
      // The keyboard too: Tab moves among the choosable tasks, Enter or Space chooses.
      g.setAttribute('aria-label', title.textContent);
      g.addEventListener('keydown', (e) => {
        if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); choose(t.id); }
      });
      tasks[t.id] = g;
    }
    // The robot: a body, a head, two eyes, in its colour.
    const robot = el('g', { class: 'robot', 'data-colour': colour }, board);
    el('rect', { x: -0.32, y: -0.2, width: 0.64, height: 0.52, rx: 0.1, fill: colourFill[colour], stroke: '#222', 'stroke-width': 0.04 }, robot);
    el('rect', { x: -0.22, y: -0.5, width: 0.44, height: 0.3, rx: 0.08, fill: colourFill[colour], stroke: '#222', 'stroke-width': 0.04 }, robot);
    el('circle', { cx: -0.09, cy: -0.36, r: 0.05, fill: '#fff' }, robot);
    el('circle', { cx: 0.09, cy: -0.36, r: 0.05, fill: '#fff' }, robot);
    el('line', { x1: 0, y1: -0.5, x2: 0, y2: -0.62, stroke: '#222', 'stroke-width': 0.04 }, robot);
    // The human: a person on a scooter.
    const human = el('g', { class: 'human' }, board);
    el('line', { x1: -0.3, y1: 0.32, x2: 0.3, y2: 0.32, stroke: '#444', 'stroke-width': 0.07 }, human);
    el('line', { x1: 0.25, y1: 0.32, x2: 0.2, y2: -0.3, stroke: '#444', 'stroke-width': 0.05 }, human);
    el('circle', { cx: -0.25, cy: 0.4, r: 0.08, fill: '#222' }, human);
    el('circle', { cx: 0.25, cy: 0.4, r: 0.08, fill: '#222' }, human);
    el('rect', { x: -0.14, y: -0.22, width: 0.24, height: 0.42, rx: 0.08, fill: '#16a34a' }, human);
    el('circle', { cx: -0.02, cy: -0.38, r: 0.15, fill: '#f5c89a', stroke: '#222', 'stroke-width': 0.03 }, human);
    return { tasks, robot, human, bounds };
  }

  function place(view, frame) {
    let hx = frame[1], rx = frame[3];
    // Drawn side by side when they meet (a joint task), so that neither hides the other.
    const d = Math.hypot(frame[1] - frame[3], frame[2] - frame[4]);
    if (d < 0.7) { const push = (0.7 - d) / 2; if (hx <= rx) { hx -= push; rx += push; } else { hx += push; rx -= push; } }
    view.human.setAttribute('transform', `translate(${hx} ${frame[2]})`);
    view.robot.setAttribute('transform', `translate(${rx} ${frame[4]})`);
  }
  function setTimer(t) { $('timer').textContent = t.toFixed(1); }
  function trialTitle(data, bonus) {
    return data.practice
      ? `Practice trial ${data.number} of ${data.of} (gray robot)`
      : `Trial ${data.number} of ${data.of} · bonus so far: ${bonus} cent${bonus === 1 ? '' : 's'}`;
  }
  // A trial's end: its time and bonus, and the bonus so far in the title at once
  // (the server's total, this trial's included).
  function showResult(data, f) {
    $('trial-result').textContent = `All tasks done in ${f.completion_time.toFixed(1)} s.` +
      (data.practice ? '' : f.bonus_cents > 0 ? ` Bonus for this trial: ${f.bonus_cents} cent${f.bonus_cents > 1 ? 's' : ''}.` : '');
    $('trial-title').textContent = trialTitle(data, f.bonus_total_cents);
    $('trial-done').classList.remove('concealed');
    document.body.dataset.trialDone = String(data.seq);
  }
  // A restarted trial says so for a few seconds, or until the participant first
  // moves (keys) or clicks (choices), whichever comes first.
  const restartText = 'This trial was interrupted and starts again from its beginning.';
  const restartShown = 5000;  // [ms]
  let restartTimer = null;
  function sayRestarted() {
    status(restartText);
    clearTimeout(restartTimer);  // a restart said before does not cut this one short
    restartTimer = setTimeout(clearRestarted, restartShown);
  }
  function clearRestarted() { if (statusText() === restartText) status(''); }

  async function startTrial(seq) {
    const cause = recovering && trial && trial.seq === seq ? 'connection' : 'page';
    recovering = false;
    const data = await act('trial', { seq, cause, speed });
    if (trial) trial.over = true;  // the trial this page ran before stops its loops
    trial = { seq, data, step: 0, busy: false, view: drawBoard(data.layout, data.colour), t: 0 };
    const bonus = current && current.bonus_cents !== undefined ? current.bonus_cents : 0;
    $('trial-title').textContent = trialTitle(data, bonus);
    document.body.dataset.trial = data.seq + ':' + data.attempt;  // for tests: the attempt on the screen
    $('trial-done').classList.add('concealed');
    $('prompt').textContent = '';
    cue('');
    const l = data.layout;
    place(trial.view, [0, l.human[0], l.human[1], l.robot[0], l.robot[1]]);
    setTimer(0);
    show('trial');
    // A restart is said, not silent: the trial begins again at 0.0 s.
    if (data.attempt > 1) sayRestarted(); else status('');
    if (current && current.control === 'keys') { steer(data); return; }
    await play(data.segment);
  }

  // --- the keys study (hrc serve --control keys): the participant steers -----
  // The page moves the avatar at the layout's speed while a key is held and
  // sends its samples [t, x, y] every 75 ms; the server runs the trial on to
  // the latest and answers with the robot's motion, which the page draws
  // 0.15 s behind (so that it always has the frames to draw between).
  const keyDirections = {
    ArrowUp: [0, -1], ArrowDown: [0, 1], ArrowLeft: [-1, 0], ArrowRight: [1, 0],
    w: [0, -1], s: [0, 1], a: [-1, 0], d: [1, 0],
  };
  const held = new Set();
  function keyOf(e) { return e.key.length === 1 ? e.key.toLowerCase() : e.key; }
  document.addEventListener('keydown', (e) => {
    if (!trial || !trial.keys || trial.over) return;
    const k = keyOf(e);
    if (keyDirections[k]) { held.add(k); e.preventDefault(); }
  });
  document.addEventListener('keyup', (e) => held.delete(keyOf(e)));
  window.addEventListener('blur', () => held.clear());
  const robotDelay = 0.15;  // [s]
  const batchEvery = 75;    // [ms]
  const samplesPerSecond = 60;  // at most, on any screen: the consent says "about 60 times a second"
  const goShown = 600;      // [ms] "Go!" stays this long after the timer starts

  // The trial's clock starts when the "Ready…" cue ends: the server said how
  // long the cue lasts (`ready` [s], wall time) and starts its own clock for
  // this attempt after it, so the cue is counted in no trial time.
  function steer(data) {
    const l = data.layout;
    const ready = 1000 * Math.max(0, Number(data.ready) || 0);  // [ms]
    Object.assign(trial, {
      keys: true, over: false, x: l.human[0], y: l.human[1], lastT: 0, lastSlot: 0, pending: [], batch: 0,
      sending: false, moved: false,
      frames: data.segment.frames.length ? data.segment.frames : [[0, l.human[0], l.human[1], l.robot[0], l.robot[1]]],
      wall0: performance.now() + ready,
    });
    held.clear();
    cue(ready > 0 ? 'Ready…' : '');
    for (const c of data.segment.completed) { const g = trial.view.tasks[c[1]]; if (g) g.classList.add('done'); }
    document.body.dataset.batches = '0';
    $('prompt').textContent = 'Steer with the arrow keys (or W A S D). Walk onto a task to do it; stay on a joint ' +
      'task until the robot comes. The timer runs all the time.';
    const mine = trial;
    requestAnimationFrame((now) => steerFrame(mine, now));
    sendLoop(mine).catch(recover);
  }

  function robotAt(frames, t) {
    let i = frames.length - 1;
    while (i > 0 && frames[i][0] > t) i--;
    const a = frames[i], b = frames[Math.min(i + 1, frames.length - 1)];
    const u = b[0] > a[0] ? Math.max(0, Math.min(1, (t - a[0]) / (b[0] - a[0]))) : 1;
    return [a[3] + (b[3] - a[3]) * u, a[4] + (b[4] - a[4]) * u];
  }

  function cue(text) {
    $('ready-cue').textContent = text;
    $('ready-cue').classList.toggle('hidden', !text);
    if (text) document.body.dataset.cue = text; else delete document.body.dataset.cue;  // for tests
  }

  function steerFrame(mine, now) {
    if (mine !== trial || mine.over) return;
    if (now < mine.wall0) {  // the cue: nothing moves, the timer shows 0.0
      requestAnimationFrame((n) => steerFrame(mine, n));
      return;
    }
    const said = now < mine.wall0 + goShown ? 'Go!' : '';
    if ((document.body.dataset.cue || '') !== said) cue(said);
    const t = ((now - mine.wall0) / 1000) * speed;
    // One sample in each 1/60 s of wall time at most: about every frame of a
    // 60 Hz screen, every second of a 120 Hz one.
    const slot = Math.floor(((now - mine.wall0) / 1000) * samplesPerSecond);
    if (slot > mine.lastSlot && t > mine.lastT) {
      let dx = 0, dy = 0;
      for (const k of held) { dx += keyDirections[k][0]; dy += keyDirections[k][1]; }
      const n = Math.hypot(dx, dy);
      if (n > 0) {
        if (!mine.moved) { mine.moved = true; clearRestarted(); }
        // At most the layout's speed: a diagonal is as fast as a straight line.
        const step = mine.data.layout.speed * (t - mine.lastT);
        const [lo, hi] = mine.view.bounds;
        mine.x = Math.max(lo, Math.min(hi, mine.x + (dx / n) * step));
        mine.y = Math.max(lo, Math.min(hi, mine.y + (dy / n) * step));
      }
      mine.pending.push([t, mine.x, mine.y]);
      mine.lastT = t;
      mine.lastSlot = slot;
    }
    const [rx, ry] = robotAt(mine.frames, t - robotDelay);
    place(mine.view, [t, mine.x, mine.y, rx, ry]);
    setTimer(t);
    requestAnimationFrame((n) => steerFrame(mine, n));
  }

  async function sendLoop(mine) {
    while (mine === trial && !mine.over) {
      await new Promise((r) => setTimeout(r, batchEvery));
      if (mine !== trial || mine.over || !mine.pending.length) continue;
      // At most 200 a batch (about 10 KB: the server takes 16 KiB a request); the rest go next.
      const samples = mine.pending.splice(0, 200);
      let segment;
      try {
        segment = await act('samples', { seq: mine.seq, batch: mine.batch, samples });
      } catch (e) {
        mine.over = true;  // the trial starts again from its beginning (a new attempt)
        if (e.code === 409 || e.code === 400) status('The trial could not go on and starts again from its beginning.');
        throw e;
      }
      mine.batch++;
      document.body.dataset.batches = String(mine.batch);  // for tests: batches acknowledged
      for (const f of segment.frames) mine.frames.push(f);
      for (const c of segment.completed) { const g = mine.view.tasks[c[1]]; if (g) g.classList.add('done'); }
      if (segment.finished) { mine.over = true; endSteering(mine, segment); }
    }
  }

  function endSteering(mine, segment) {
    const f = segment.finished;
    const last = mine.frames[mine.frames.length - 1];
    place(mine.view, [f.completion_time, mine.x, mine.y, last[3], last[4]]);
    setTimer(f.completion_time);
    $('prompt').textContent = '';
    cue('');
    showResult(mine.data, f);
  }

  function setChoosing(on, remaining) {
    document.body.dataset.choosing = on ? 'yes' : 'no';
    if (on) trial.offeredAt = performance.now();  // the decision's response time starts here
    for (const [id, g] of Object.entries(trial.view.tasks)) {
      const choosable = on && remaining.includes(id);
      g.classList.toggle('choosable', choosable);
      if (choosable) { g.setAttribute('tabindex', '0'); g.setAttribute('role', 'button'); }
      else { g.removeAttribute('tabindex'); g.removeAttribute('role'); if (document.activeElement === g) g.blur(); }
    }
    $('prompt').textContent = on ? 'Click the task you want to do next (or Tab to it and press Enter). The timer is paused.' : '';
  }

  // Plays the motion segment in (simulated) time, then waits for a click or shows the result.
  function play(segment) {
    const frames = segment.frames;
    const completed = segment.completed.slice();
    setChoosing(false, []);
    return new Promise((resolve) => {
      if (!frames.length) { finishSegment(segment); resolve(); return; }
      const t0 = frames[0][0], wall0 = performance.now();
      let i = 0;
      function tick(now) {
        const t = Math.min(t0 + ((now - wall0) / 1000) * speed, frames[frames.length - 1][0]);
        while (i + 1 < frames.length && frames[i + 1][0] <= t) i++;
        const a = frames[i], b = frames[Math.min(i + 1, frames.length - 1)];
        const u = b[0] > a[0] ? (t - a[0]) / (b[0] - a[0]) : 1;
        place(trial.view, a.map((v, k) => v + (b[k] - v) * Math.max(0, Math.min(1, u))));
        while (completed.length && completed[0][0] <= t + 1e-9) {
          const g = trial.view.tasks[completed.shift()[1]];
          if (g) g.classList.add('done');
        }
        setTimer(t);
        if (t < frames[frames.length - 1][0]) { requestAnimationFrame(tick); return; }
        finishSegment(segment);
        resolve();
      }
      requestAnimationFrame(tick);
    });
  }

  function finishSegment(segment) {
    for (const c of segment.completed) { const g = trial.view.tasks[c[1]]; if (g) g.classList.add('done'); }
    setTimer(segment.time);
    trial.step = segment.step;
    document.body.dataset.step = segment.seq + ':' + segment.step;  // for tests: which decision is due
    if (segment.pending) { setChoosing(true, segment.remaining); return; }
    setChoosing(false, []);
    showResult(trial.data, segment.finished);
  }

  const choose = guard(async (task) => {
    if (!trial || trial.busy || document.body.dataset.choosing !== 'yes') return;
    if (!trial.view.tasks[task].classList.contains('choosable')) return;
    trial.busy = true;
    status('');
    const responseMs = Math.round((performance.now() - trial.offeredAt) * 10) / 10;
    setChoosing(false, []);
    try {
      const segment = await act('decide', { seq: trial.seq, step: trial.step, task, response_ms: responseMs });
      trial.busy = false;
      await play(segment);
    } catch (e) {
      trial.busy = false;
      if (e.code === 409) status('The trial could not go on and starts again from its beginning.');
      throw e;
    }
  });
  $('next-trial').addEventListener('click', guard(async () => {
    $('trial-done').classList.add('concealed');
    delete document.body.dataset.trialDone;
    await load();
  }));

  // --- questions --------------------------------------------------------------
  function colourChoices(container, name, onChange) {
    container.replaceChildren();
    for (const c of current.colours) {
      const label = document.createElement('label');
      label.className = 'choice';
      label.innerHTML = `<input type="radio" name="${name}" value="${c}"><span class="swatch ${c}"></span> the ${c} robot`;
      label.querySelector('input').addEventListener('change', onChange);
      container.appendChild(label);
    }
  }
  const checked = (name) => { const e = document.querySelector(`input[name="${name}"]:checked`); return e ? e.value : null; };

  function showPreference(state) {
    colourChoices($('pref-options'), 'pref', () => { $('pref-submit').disabled = false; });
    $('pref-submit').disabled = true;
    $('screen-preference').dataset.block = state.block;
    show('preference');
  }
  $('pref-submit').addEventListener('click', guard(async () => {
    const colour = checked('pref');
    if (!colour) return;
    render(await act('preference', { block: current.block, colour }));
  }));

  const likertItems = [
    'The human-robot team with the [color] robot worked fluently together.',
    'The [color] robot contributed to the fluency of the team interaction.',
    'I had to carry the weight to make the human-robot team with the [color] robot better.',
    'The [color] robot contributed equally to the team performance.',
    'The performance of the [color] robot was an important contribution to the success of the team.',
    'I trusted the [color] robot to do the right thing at the right time.',
    'The [color] robot is trustworthy.',
    'I am confident in the ability of the [color] robot to help me.',
    'The [color] robot is intelligent.',
    'The [color] robot perceived accurately what my goals were.',
    'The [color] robot did not understand what I was trying to accomplish.',
  ];
  function showSurvey(state) {
    const box = $('survey-items');
    box.replaceChildren();
    for (const c of state.colours) {
      const table = document.createElement('table');
      table.className = 'likert';
      table.innerHTML = `<caption><span class="swatch ${c}"></span> The ${c} robot</caption>` +
        '<tr><th></th>' + [1, 2, 3, 4, 5, 6, 7].map((v) => `<th>${v}</th>`).join('') + '</tr>';
      likertItems.forEach((text, i) => {
        const tr = document.createElement('tr');
        tr.innerHTML = `<td class="item">${text.replace('[color]', c)}</td>` + [1, 2, 3, 4, 5, 6, 7]
          .map((v) => `<td><input type="radio" name="l-${c}-${i}" value="${v}" aria-label="${v}"></td>`).join('');
        table.appendChild(tr);
      });
      box.appendChild(table);
    }
    colourChoices($('most-options'), 'most', () => {});
    colourChoices($('least-options'), 'least', () => {});
    $('survey-missing').classList.add('hidden');
    show('survey');
  }
  // An answer clears its question's mark, and the warning with the last mark.
  $('screen-survey').addEventListener('change', (e) => {
    const marked = e.target.closest('.missing');
    if (marked) marked.classList.remove('missing');
    if (!document.querySelector('#screen-survey .missing')) $('survey-missing').classList.add('hidden');
  });
  $('survey-submit').addEventListener('click', guard(async () => {
    const likert = {};
    const unanswered = [];  // the rows to mark
    for (const c of current.colours) {
      likert[c] = likertItems.map((_, i) => {
        const v = checked(`l-${c}-${i}`);
        if (!v) unanswered.push(document.querySelector(`input[name="l-${c}-${i}"]`).closest('tr'));
        return Number(v);
      });
    }
    const most = checked('most'), least = checked('least');
    if (!most) unanswered.push($('most-options'));
    if (!least) unanswered.push($('least-options'));
    for (const el of document.querySelectorAll('#screen-survey .missing')) el.classList.remove('missing');
    if (unanswered.length) {
      for (const el of unanswered) el.classList.add('missing');
      $('survey-missing').textContent = `Please answer every question: ${unanswered.length} ${unanswered.length === 1 ? 'is' : 'are'} not answered yet (marked in red).`;
      $('survey-missing').classList.remove('hidden');
      unanswered[0].scrollIntoView({ block: 'center' });
      return;
    }
    if (most === least) { $('survey-missing').textContent = 'The most and the least preferred robot must differ.'; $('survey-missing').classList.remove('hidden'); return; }
    render(await act('survey', { likert, most, least }));
  }));
  $('final-yes').addEventListener('click', guard(async () => render(await act('final', { answer: 'yes' }))));
  $('final-no').addEventListener('click', guard(async () => render(await act('final', { answer: 'no' }))));

  load().catch(recover);
})();
