#!/usr/bin/env bash
# CLI tests of `hrc serve` and `hrc study export` (docs/study.md): startup and
# a clean stop on SIGTERM and SIGINT, the page with nothing from the internet,
# every bad request a 4xx with a JSON error (unknown participants, steps out
# of order or replayed, a done or nonexistent task, malformed JSON, oversized
# bodies, path traversal), a fuzz run of the JSON endpoints, the exports'
# formats, and every exported trial replayed by `hrc simulate` with the
# recorded choices giving the same result, exactly.
# Usage: bash serve.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.serve)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
source "$src/tests/cli/serve_lib.bash"

# --- usage -------------------------------------------------------------------
"$hrc" serve >/dev/null 2>err.txt; rc=$?
[[ $rc == 2 ]] && grep -q -- "--db" err.txt || fail "hrc serve without --db: exit $rc, $(cat err.txt)"
"$hrc" serve --db x.sqlite --stimuli "$src/data/layouts/examples" >/dev/null 2>err.txt; rc=$?
[[ $rc == 1 ]] && grep -q "multiple of 3" err.txt || fail "hrc serve with 3 stimuli: exit $rc, $(cat err.txt)"
"$hrc" serve --db x.sqlite --condition both >/dev/null 2>err.txt; rc=$?
[[ $rc == 2 ]] || fail "hrc serve --condition both: exit $rc"
"$hrc" study export --db missing.sqlite --out e >/dev/null 2>err.txt; rc=$?
[[ $rc == 1 ]] && grep -q "missing.sqlite" err.txt || fail "export of a missing database: exit $rc, $(cat err.txt)"
# Recruitment options that cannot work are refused before the server starts, with what is wrong.
"$hrc" serve --db x.sqlite --platform prolific >/dev/null 2>err.txt; rc=$?
[[ $rc != 0 ]] && grep -q -- "--completion-code" err.txt || fail "prolific without a completion code: exit $rc, $(cat err.txt)"
"$hrc" serve --db x.sqlite --participants 3 >/dev/null 2>err.txt; rc=$?
[[ $rc != 0 ]] && grep -q "even number" err.txt || fail "--participants 3: exit $rc, $(cat err.txt)"
"$hrc" serve --db x.sqlite --redirect-url "https://lab.example.org/done" >/dev/null 2>err.txt; rc=$?
[[ $rc != 0 ]] && grep -q "{code}" err.txt || fail "a redirect URL without {code}: exit $rc, $(cat err.txt)"
echo "not a key" >bad.key
"$hrc" serve --db x.sqlite --platform mturk --key-file bad.key >/dev/null 2>err.txt; rc=$?
[[ $rc == 1 ]] && grep -q "bad.key: is not a key" err.txt || fail "a bad key file: exit $rc, $(cat err.txt)"
ok "usage errors"

# --- startup, the page -------------------------------------------------------
start_server s.sqlite
[[ $url == http://127.0.0.1:* ]] || fail "the default host is not loopback: $url"
for path in / /study.js /study.css; do
    curl -sS -D headers.txt "$url$path" -o page.txt || fail "GET $path"
    grep -qi "^HTTP/1.1 200" headers.txt || fail "GET $path: $(head -1 headers.txt)"
    grep -qi "^Content-Security-Policy: default-src 'self'" headers.txt || fail "GET $path has no CSP"
    # Nothing from the internet: no URL but the SVG namespace's name.
    if grep -o 'https\?://[^"'"'"' )]*' page.txt | grep -v '^http://www.w3.org/2000/svg$' | grep -q .; then
        fail "$path refers to $(grep -o 'https\?://[^"'"'"' )]*' page.txt | grep -v w3.org | head -1)"
    fi
done
ok "the page: three embedded files, a CSP, no external URL"

# One server per database: a second one on the same file is refused, and the first goes on.
"$hrc" serve --db s.sqlite --port 0 >/dev/null 2>err.txt; rc=$?
[[ $rc == 1 ]] && grep -q "s.sqlite: another hrc serve is using this database" err.txt ||
    fail "a second server on the same database: exit $rc, $(cat err.txt)"
curl -sS -o /dev/null -w '%{http_code}' "$url/" | grep -q 200 || fail "the first server stopped answering"
ok "a second server on the same database is refused"

# The monitor: its page only from this machine, its figures only with the token printed at start.
token=$(grep -o 'monitor#[0-9a-f]*' server.out | cut -d'#' -f2)
[[ ${#token} == 32 ]] || fail "no monitor token on stdout: $(cat server.out)"
wrong=${token:0:31}$([[ ${token: -1} == 0 ]] && echo 1 || echo 0)
[[ $(curl -sS -o /dev/null -w '%{http_code}' "$url/monitor") == 200 ]] || fail "GET /monitor"
[[ $(curl -sS -o /dev/null -w '%{http_code}' "$url/api/monitor") == 403 ]] || fail "the monitor's figures without the token"
[[ $(curl -sS -o /dev/null -w '%{http_code}' -H "X-Monitor-Token: $wrong" "$url/api/monitor") == 403 ]] ||
    fail "the monitor's figures with a wrong token"
[[ $(curl -sS -o /dev/null -w '%{http_code}' -H "X-Forwarded-For: 203.0.113.9" -H "X-Monitor-Token: $token" "$url/api/monitor") == 404 ]] ||
    fail "the monitor answered a request through a proxy"
curl -sS -H "X-Monitor-Token: $token" "$url/api/monitor" | jq -e '.enrolment.status == "open"' >/dev/null ||
    fail "the monitor's figures with the token"
ok "the monitor: loopback only, and its figures only with the token"

# --- bad requests ------------------------------------------------------------
# expect STATUS METHOD PATH [BODY]: the status, and a JSON error body for a 4xx.
expect() {
    local want=$1 method=$2 path=$3 body=${4-}
    local got
    if [[ $method == GET ]]; then
        got=$(curl -sS --path-as-is -o resp.json -w '%{http_code}' "$url$path")
    else
        got=$(curl -sS --path-as-is -o resp.json -w '%{http_code}' -X POST -H 'Content-Type: application/json' \
            --data-binary "$body" "$url$path")
    fi
    [[ $got == "$want" ]] || { fail "$method $path $body: $got, expected $want: $(head -c 200 resp.json)"; return; }
    if [[ $want == 4* ]]; then
        jq -e '.error | type == "string"' resp.json >/dev/null || fail "$method $path: no JSON error: $(head -c 200 resp.json)"
    fi
}
p=$(curl -sS -X POST -d '{}' "$url/api/participants" | jq -r .participant)
[[ $p =~ ^[0-9a-f]{32}$ ]] || fail "participant id $p"
api="/api/participants/$p"
expect 404 GET "/api/participants/0123456789abcdef0123456789abcdef"
expect 404 POST "/api/participants/0123456789abcdef0123456789abcdef/consent" '{"consent":true}'
expect 404 GET "/api/participants/../../etc/passwd"
expect 404 GET "/../../../etc/passwd"
expect 404 GET "/%2e%2e/%2e%2e/etc/passwd"
expect 404 GET "/study.js/../../etc/passwd"
expect 404 GET "/index.html"
expect 400 POST "$api/consent" '{"consent":'
expect 400 POST "$api/consent" '[1,2]'
expect 400 POST "$api/consent" '{"consent":"yes"}'
expect 404 POST "$api/nothing" '{}'
head -c 40000 /dev/zero | tr '\0' 'x' >big.txt
expect 413 POST "$api/consent" "$(cat big.txt)"
expect 409 POST "$api/trial" '{"seq":0}'  # before consent
expect 200 POST "$api/consent" '{"consent":true}'
expect 409 POST "$api/consent" '{"consent":true}'  # a replayed answer
expect 400 POST "$api/attention" '{"single":"orange"}'
expect 400 POST "$api/attention" '{"single":3,"joint":"cyan"}'
expect 200 POST "$api/attention" '{"single":"orange","joint":"cyan"}'
expect 409 POST "$api/decide" '{"seq":0,"step":0,"task":"s1"}'  # no trial running
expect 409 POST "$api/trial" '{"seq":1}'  # out of order
expect 400 POST "$api/trial" '{"seq":"0"}'
expect 400 POST "$api/trial" '{"seq":0,"speed":10}'  # only a pilot server (--pilot) runs another speed
expect 400 POST "$api/trial" '{"seq":0,"cause":"bored"}'
expect 200 POST "$api/trial" '{"seq":0}'
first=$(jq -r '.segment.remaining[0]' resp.json)
[[ $(jq -r .attempt resp.json) == 1 ]] || fail "first attempt is not 1"
expect 400 POST "$api/decide" '{"seq":0,"step":0,"task":"no-such-task"}'
expect 400 POST "$api/decide" '{"seq":0,"step":0,"task":"'"$first"'","response_ms":"fast"}'
expect 409 POST "$api/decide" '{"seq":0,"step":1,"task":"'"$first"'"}'  # out of order
expect 200 POST "$api/decide" '{"seq":0,"step":0,"task":"'"$first"'"}'
expect 409 POST "$api/decide" '{"seq":0,"step":0,"task":"'"$first"'"}'  # replayed
if jq -e '.pending' resp.json >/dev/null; then
    done_task=$(jq -r '.completed[0][1] // empty' resp.json)
    step=$(jq -r .step resp.json)
    [[ -n $done_task ]] && expect 409 POST "$api/decide" '{"seq":0,"step":'"$step"',"task":"'"$done_task"'"}'
fi
expect 409 POST "$api/preference" '{"block":1,"colour":"red"}'  # not asked now
# A reload restarts the trial: a new attempt, the old one kept as interrupted.
expect 200 POST "$api/trial" '{"seq":0}'
[[ $(jq -r .attempt resp.json) == 2 ]] || fail "a restarted trial is not attempt 2"
expect 409 POST "$api/decide" '{"seq":0,"step":1,"task":"'"$first"'"}'  # the old attempt's step
ok "bad requests: 4xx with a JSON error"

"$client" fuzz "$url" --requests 3000 --seed 7 >fuzz.txt || fail "fuzz: $(grep FAIL fuzz.txt | head -5)"
grep '^fuzz:' fuzz.txt
kill -0 "$server_pid" || fail "the server died during the fuzz run"

# --- whole participants, the exports ------------------------------------------
"$client" load "$url" --participants 4 >load.txt || fail "load: $(grep FAIL load.txt | head -5)"
grep '^load:' load.txt
# A finished participant is refused everything.
fin=$("$client" load "$url" --participants 1 --log | sed -n 's/^participant //p')
[[ $(curl -sS "$url/api/participants/$fin" | jq -r .phase) == done ]] || fail "the participant is not done"
expect 409 POST "/api/participants/$fin/final" '{"answer":"yes"}'
expect 409 POST "/api/participants/$fin/trial" '{"seq":49}'
stop_server
ok "SIGTERM: a clean stop"

# SIGINT stops it too, and the data is still there on the next start.
start_server s.sqlite
kill -INT "$server_pid"
wait "$server_pid"; rc=$?
[[ $rc == 0 ]] || fail "SIGINT: exit $rc"
server_pid=""
grep -q "stopping" server.err || fail "no stop message"

"$hrc" study export --db s.sqlite --out exp || fail "study export"
"$hrc" study export --db s.sqlite --out exp >/dev/null 2>err.txt && fail "export over existing files without --force"
"$hrc" study export --db s.sqlite --out exp --force || fail "study export --force"
cd exp
[[ $(head -1 trials.csv) == "$(timeout 60 "$hrc" experiment --participants 1 --layouts "$src/data/layouts/paper" 2>/dev/null | head -1),attempts,restarts,speed" ]] ||
    fail "trials.csv's header is not hrc experiment's and the study's attempts, restarts, speed: $(head -1 trials.csv)"
[[ $(head -1 choices.csv) == "participant,condition,robot,layout,seed,decision,t,human_x,human_y,remaining,robot_target,robot_target_visible,chosen,response_ms" ]] ||
    fail "choices.csv header: $(head -1 choices.csv)"
[[ $(head -1 preferences.csv) == "participant,condition,block,trial,robot,colour,chosen" ]] || fail "preferences.csv header"
[[ $(head -1 survey.csv) == "participant,condition,robot,colour,scale,item,reversed,response" ]] || fail "survey.csv header"
[[ $(head -1 participants.csv) == "participant,condition,colours,attention_colours_ok,attention_final,completed,bonus_cents,completion_code,created,consented,finished,session_seconds,place,ended,end_reason,platform_session" ]] ||
    fail "participants.csv header: $(head -1 participants.csv)"
# Those who consented: the one of the 4xx checks (unfinished), 4 + 1 finished,
# and any the fuzz run's random requests got to consent (visitors who did not
# consent are not participants).
[[ $(tail -n +2 participants.csv | wc -l) -ge 6 ]] || fail "participants.csv rows: $(cat participants.csv)"
[[ $(awk -F, 'NR > 1 && $6 == 1' participants.csv | wc -l) == 5 ]] || fail "5 completed participants: $(cat participants.csv)"
awk -F, 'NR > 1 && $6 == 1 && ($8 !~ /^HRC-[0-9A-F]+$/ || length($8) != 14 || $4 != 1 || $5 != 1 || $7 < 0 || $7 > 135) {print "FAIL: participants.csv: " $0; bad = 1} END {exit bad}' participants.csv || failures=$((failures + 1))
awk -F, 'NR > 1 && $2 != "oracle" && $2 != "bayesian" {print "FAIL: condition " $0; bad = 1} END {exit bad}' participants.csv || failures=$((failures + 1))
# trials.csv: 45 per finished participant, the practice trials not among them.
awk -F, 'NR > 1 {n[$1]++} END {for (p in n) if (n[p] != 45) {print "FAIL: participant " p " has " n[p] " trials"; bad = 1} exit bad}' trials.csv ||
    failures=$((failures + 1))
grep -q practice trials.csv choices.csv && fail "practice trials in the exports"
# Every layout once with every robot, per participant.
awk -F, 'NR > 1 {k[$1 "," $3 "," $4]++} END {for (x in k) if (k[x] != 1) {print "FAIL: trial " x " " k[x] " times"; bad = 1} exit bad}' trials.csv ||
    failures=$((failures + 1))
# preferences: 5 questions x 3 robots, exactly one chosen per question.
awk -F, 'NR > 1 {rows[$1]++; chosen[$1 "," $3] += $7; trial[$1 "," $3] = $4}
    END {for (p in rows) if (rows[p] != 15) {print "FAIL: preferences of " p ": " rows[p]; bad = 1}
         for (q in chosen) if (chosen[q] != 1) {print "FAIL: question " q " has " chosen[q] " chosen"; bad = 1}
         for (q in trial) {split(q, a, ","); if (trial[q] != 9 * a[2]) {print "FAIL: question " q " at trial " trial[q]; bad = 1}}
         exit bad}' preferences.csv || failures=$((failures + 1))
# survey: 11 Likert items and 2 forced choices per robot; the reversed items are contribution 1, perceptiveness 2.
awk -F, 'NR > 1 {rows[$1]++; if ($5 != "forced_choice") {likert[$1 "," $3]++; if ($8 < 1 || $8 > 7) {print "FAIL: response " $0; bad = 1}
                   rev = ($5 == "contribution" && $6 == 1) || ($5 == "perceptiveness" && $6 == 2); if ($7 != rev) {print "FAIL: reversed " $0; bad = 1}}
         else {fc[$1 "," $6] += $8}}
    END {for (p in rows) if (rows[p] != 39) {print "FAIL: survey rows of " p ": " rows[p]; bad = 1}
         for (k in likert) if (likert[k] != 11) {print "FAIL: likert " k; bad = 1}
         for (k in fc) if (fc[k] != 1) {print "FAIL: forced choice " k " sums to " fc[k]; bad = 1}
         exit bad}' survey.csv || failures=$((failures + 1))
# The colours in preferences and survey are the participant's.
awk -F, 'FNR == 1 {f++; next} f == 1 {split($3, a, ";"); for (i in a) {split(a[i], b, "="); col[$1 "," b[1]] = b[2]}; next}
    {if (col[$1 "," $5 (f == 2 ? "" : "")] == "" && f == 2) {} }
    f == 2 && col[$1 "," $5] != $6 {print "FAIL: preferences colour " $0; bad = 1}
    f == 3 && col[$1 "," $3] != $4 {print "FAIL: survey colour " $0; bad = 1}
    END {exit bad}' participants.csv preferences.csv survey.csv || failures=$((failures + 1))
"$hrc" fit choices.csv >fit.txt 2>&1 || fail "hrc fit cannot read the exported choices: $(tail -3 fit.txt)"
# The simulations' analysis reads the people's trials (R, from scripts/setup).
"$src/scripts/reproduce" --trials trials.csv --out repro --hrc "$hrc" >repro.txt 2>&1 ||
    fail "scripts/reproduce --trials cannot analyse the exported trials: $(tail -5 repro.txt)"
[[ -s repro/summary.json ]] || fail "scripts/reproduce --trials wrote no summary.json"
ok "exports: formats and counts"

# --- every trial of one participant replayed by hrc simulate, exactly ---------
replayed=0
first_done=$(awk -F, 'NR > 1 && $6 == 1 {print $1; exit}' participants.csv)
while IFS=, read -r part cond robot layout seed _ _ _ ctime single rsingle hsingle both runc hunc contested replans erate ebelief status _; do
    [[ $part == "$first_done" ]] || continue
    ids=$(awk -F, -v s="$seed" '$5 == s {print $13}' choices.csv | paste -sd,)
    all=$(jq -r '[.tasks[].id] | join(",")' "$src/data/layouts/paper/$layout.json")
    order=$ids
    for t in ${all//,/ }; do [[ ",$ids," == *",$t,"* ]] || order+=",$t"; done
    "$hrc" simulate "$src/data/layouts/paper/$layout.json" --robot "$robot" --seed "$seed" --human scripted \
        --order "$order" --choices sim_choices.csv --force >sim.json || { fail "simulate $layout $robot"; continue; }
    got=$(jq -r '[.completion_time, .robot_single, .human_single, .both_single, .robot_uncontested, .human_uncontested, .contested, .replans, (.error_rate // ""), (.error_rate_belief // ""), .status] | map(tostring) | join(",")' sim.json)
    # jq prints doubles with 17 significant digits; compare as numbers where they are doubles.
    want="$ctime,$rsingle,$hsingle,$both,$runc,$hunc,$contested,$replans,$erate,$ebelief,$status"
    # awk compares fields that look numeric as numbers (strtod: the same double), the rest as strings.
    same=$(awk -v g="$got" -v w="$want" 'BEGIN {n = split(g, a, ","); m = split(w, b, ",");
        ok = n == m; for (i = 1; i <= n; i++) if (!(a[i] == b[i])) ok = 0; print ok ? "True" : "False"}')
    [[ $same == True ]] || fail "trial $layout $robot seed $seed: simulate gives $got, the study recorded $want"
    # The decisions too: the same situations and choices (all columns but participant and condition).
    # (the export's last column, the page's response time, is not simulate's)
    diff <(tail -n +2 sim_choices.csv | cut -d, -f3-) <(awk -F, -v s="$seed" '$5 == s' choices.csv | cut -d, -f3-13) >/dev/null ||
        fail "trial $layout $robot seed $seed: simulate's decisions differ from the recorded ones"
    replayed=$((replayed + 1))
done < <(tail -n +2 trials.csv)
[[ $replayed == 45 ]] || fail "replayed $replayed trials, expected 45"
ok "45 trials replayed by hrc simulate --human scripted: same results and decisions"

if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "all serve tests passed"
