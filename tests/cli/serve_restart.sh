#!/usr/bin/env bash
# `hrc serve` killed with SIGKILL mid-trial and restarted (docs/study.md
# "Data"): no committed data is lost (every trial the server acknowledged as
# finished is in the database, and an export before the restart is a subset
# of one after it), and every participant goes on to the end from where it
# was, an interrupted trial restarting from its beginning as a new attempt.
# Usage: bash serve_restart.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.serve_restart)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
source "$src/tests/cli/serve_lib.bash"

start_server s.sqlite
"$client" load "$url" --participants 8 --log >run1.txt 2>&1 &
client_pid=$!
# Kill the server once every participant is in its main trials (so it dies mid-trial for all of them).
for _ in $(seq 1 600); do
    [[ $(grep -c '^participant ' run1.txt) == 8 ]] && (($(grep -c '^finished ' run1.txt) >= 8 * 4 + 16)) && break
    sleep 0.05
done
kill -KILL "$server_pid"
wait "$server_pid" 2>/dev/null
server_pid=""
wait "$client_pid" 2>/dev/null  # it fails: the server is gone
client_pid=""
acked=$(grep -c '^finished ' run1.txt)
((acked >= 48)) || fail "only $acked trials finished before the kill"
"$hrc" study export --db s.sqlite --out before || fail "export after SIGKILL"

start_server s.sqlite
mapfile -t ids < <(sed -n 's/^participant //p' run1.txt)
"$client" finish "$url" "${ids[@]}" >run2.txt 2>&1 || fail "the participants cannot go on: $(grep FAIL run2.txt | head -5)"
# Each participant resumes at the trial after its last acknowledged one (or at it: a
# trial whose finish the server committed but the client never heard of is done).
for id in "${ids[@]}"; do
    last=$(grep "^finished $id " run1.txt | tail -1 | cut -d' ' -f3)
    resume=$(grep "^resume $id " run2.txt | cut -d' ' -f3)
    [[ -n $resume ]] || { fail "$id did not resume"; continue; }
    # At a preference question (no trial to resume): the last trial done, heard
    # or committed unheard, ended a block of nine main trials (after 4 practice).
    if [[ $resume == -1 && $(grep "^resume $id " run2.txt | cut -d' ' -f4) == preference ]]; then
        (((last + 1 - 4) % 9 == 0 || (last + 2 - 4) % 9 == 0)) ||
            fail "$id resumes at a preference question, but trial $last does not end a block"
        continue
    fi
    if ((resume < last + 1)); then fail "$id resumes at trial $resume but trial $last was acknowledged finished"; fi
    if ((resume > last + 2)); then fail "$id resumes at trial $resume, after its last acknowledged $last + 1"; fi
done
stop_server
"$hrc" study export --db s.sqlite --out after || fail "export after the restart"
for f in trials.csv choices.csv preferences.csv; do
    missing=$(comm -23 <(sort before/$f) <(sort after/$f) | wc -l)
    [[ $missing == 0 ]] || fail "$f: $missing rows of the export before the restart are gone"
done
[[ $(awk -F, 'NR > 1 && $6 == 1' after/participants.csv | wc -l) == 8 ]] || fail "not all 8 finished: $(cat after/participants.csv)"
awk -F, 'NR > 1 {n[$1]++} END {for (p in n) if (n[p] != 45) {print "FAIL: participant " p " has " n[p] " trials"; bad = 1} exit bad}' \
    after/trials.csv || failures=$((failures + 1))
# The trials running at the kill (a participant between two trials has none)
# were restarted: an interrupted attempt each, and their trials finished after all.
# (The database is SQLite: read it with python3's sqlite3, not a tool the test would need installed.)
interrupted=$(python3 -c "
import sqlite3
db = sqlite3.connect('s.sqlite')
print(db.execute(\"SELECT count(DISTINCT participant) FROM attempts WHERE status = 'interrupted'\").fetchone()[0])")
((interrupted >= 1)) || fail "only $interrupted participants have an interrupted attempt"
ok "SIGKILL mid-trial: $acked acknowledged trials kept, $interrupted interrupted trials restarted, all 8 participants finished"

if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "all serve restart tests passed"
