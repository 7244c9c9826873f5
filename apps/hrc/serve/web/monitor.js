// The live monitor of `hrc serve` (docs/study.md "The monitor"): reads
// /api/monitor every two seconds with the token from the address's fragment
// (#TOKEN, never sent to the server in the URL), and holds the one switch:
// enrolment open or closed.
'use strict';

(function () {
  // Read at each request: a pasted address that changes only the fragment does not reload the page.
  const token = () => location.hash.slice(1);
  const $ = (id) => document.getElementById(id);
  const headers = () => ({ 'X-Monitor-Token': token() });
  let last = null;

  function rows(table, head, body) {
    table.replaceChildren();
    const tr = document.createElement('tr');
    head.forEach((h, i) => { const th = document.createElement('th'); th.textContent = h; if (i > 0) th.className = 'n'; tr.appendChild(th); });
    table.appendChild(tr);
    for (const r of body) {
      const row = document.createElement('tr');
      r.forEach((v, i) => { const td = document.createElement('td'); td.textContent = v; if (i > 0) td.className = 'n'; row.appendChild(td); });
      table.appendChild(row);
    }
  }
  const dollars = (cents) => '$' + (cents / 100).toFixed(2);

  // The screens in the order a participant meets them.
  const order = ['consent', 'declined', 'attention', 'practice', 'trial', 'preference', 'survey', 'final', 'done',
    'screened_out', 'timed_out'];
  function render(m) {
    last = m;
    const e = m.enrolment;
    const status = $('enrolment-status');
    status.textContent = e.status === 'open' ? 'open' : e.status === 'full' ? 'full (every place held now)' : 'closed';
    status.className = 'status-' + e.status;
    rows($('enrolment-table'), ['', ''], [
      ['finished', e.quota > 0 ? `${e.finished} of ${e.quota}` : String(e.finished)],
      ['playing now', String(e.playing)],
      ['timed out (no request for ' + e.abandon_after_minutes + ' min)', String(e.timed_out)],
      ['screened out', String(e.screened_out)],
    ]);
    const closed = e.status === 'closed';
    const sw = $('enrolment-switch');
    sw.textContent = closed ? 'Open enrolment' : 'Close enrolment';
    sw.className = closed ? '' : 'danger';
    sw.dataset.open = closed ? 'true' : 'false';

    const conditions = new Set();
    for (const p of Object.values(m.phases)) for (const c of Object.keys(p)) conditions.add(c);
    const cs = [...conditions].sort((a, b) => (a === 'no place' ? -1 : b === 'no place' ? 1 : a.localeCompare(b)));
    const phases = Object.keys(m.phases).sort((a, b) => order.indexOf(a) - order.indexOf(b));
    rows($('phases'), ['screen', ...cs], phases.map((p) => [p, ...cs.map((c) => String(m.phases[p][c] || 0))]));
    rows($('conditions'), ['condition', 'enrolled', 'finished'],
      Object.entries(m.conditions).map(([c, v]) => [c, String(v.enrolled || 0), String(v.finished || 0)]));
    const colours = Object.entries(m.colours);
    rows($('colours'), ['condition: colours', 'finished'], colours.length ? colours.map(([k, n]) => [k, String(n)]) : [['none yet', '']]);
    const t = m.trials;
    rows($('trials'), ['', ''], [['running now', String(t.running)], ['finished (main)', String(t.finished)],
      ['attempts interrupted', String(t.interrupted)], ['trials that needed a restart', String(t.restarted)]]);
    const a = m.attention;
    rows($('attention'), ['', ''], [['failed the colour check', String(a.failed_check)], ['answered "no" at the end', String(a.final_no)]]);
    const s = m.session_minutes;
    rows($('money'), ['', ''], [
      ['bonuses owed (finished)', dollars(m.bonus_cents.owed)],
      ['bonus earned by those playing', dollars(m.bonus_cents.earned_by_those_playing)],
      ['median session (consent to end)', s.median === null ? 'none finished yet' : s.median.toFixed(1) + ' min (' + s.finished + ' finished)'],
      ['the consent says', 'about ' + s.consent_says + ' min'],
    ]);
    $('updated').textContent = 'platform ' + m.platform + ' · updated ' + new Date(m.time * 1000).toLocaleTimeString();
    document.body.dataset.loaded = 'yes';
  }

  function error(text) { const e = $('error'); e.textContent = text || ''; e.classList.toggle('hidden', !text); }

  async function refresh() {
    try {
      const res = await fetch('/api/monitor', { headers: headers(), cache: 'no-store' });
      const body = await res.json().catch(() => null);
      if (!res.ok) throw new Error((body && body.error) || res.statusText);
      error('');
      render(body);
    } catch (e) {
      error(token() ? 'The monitor cannot reach the study: ' + e.message
        : 'Open the monitor with the address hrc serve printed at start (it ends with #TOKEN).');
    }
  }

  $('enrolment-switch').addEventListener('click', async () => {
    const open = $('enrolment-switch').dataset.open === 'true';
    if (!open && !confirm('Close enrolment? Nobody new can consent; those playing go on.')) return;
    const res = await fetch('/api/monitor/enrolment', {
      method: 'POST', headers: { ...headers(), 'Content-Type': 'application/json' }, body: JSON.stringify({ open }),
    });
    const body = await res.json().catch(() => null);
    if (!res.ok) { error((body && body.error) || res.statusText); return; }
    render(body);
  });

  window.addEventListener('hashchange', refresh);
  refresh();
  setInterval(refresh, 2000);
})();
