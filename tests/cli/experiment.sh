#!/usr/bin/env bash
# CLI tests of `hrc simulate`, `hrc experiment` and `hrc merge`: byte-identical
# output at any --jobs and sharding (also through GNU parallel), no lost rows
# on SIGINT/SIGTERM and --resume to the uninterrupted result, clear errors.
# Usage: bash experiment.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.experiment)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
layouts="$src/data/layouts/examples"
failures=0
fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}
ok() { echo "ok: $*"; }

# --- hrc simulate: one JSON object with the docs/model.md §7.2 measures -----------
for robot in fixed reactive oracle bayesian; do
    out=$(timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot $robot --seed 7) || fail "simulate --robot $robot exited $?"
    for key in completion_time robot_single human_single both_single contested replans error_rate status; do
        grep -q "\"$key\":" <<<"$out" || fail "simulate --robot $robot: no $key in $out"
    done
    if [[ $robot == bayesian ]]; then
        grep -q '"error_rate":null' <<<"$out" && fail "simulate bayesian: error_rate is null"
    else
        grep -q '"error_rate":null' <<<"$out" || fail "simulate $robot: error_rate should be null"
    fi
done
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot bayesian --trace trace.jsonl >/dev/null || fail "simulate --trace"
grep -q '"type":"step"' trace.jsonl && grep -q '"type":"replan"' trace.jsonl || fail "trace has no step or replan lines"
grep -q '"belief":{' trace.jsonl || fail "the bayesian trace has no belief"
ok "simulate"

# --- the default layouts: the shipped paper stimuli (selection.json beside them is not a layout)
timeout 60 "$hrc" experiment --participants 2 >default.csv 2>/dev/null || fail "experiment with the default layouts exited $?"
# 2 participants x 15 stimuli x 3 robots, plus the header.
[[ $(wc -l <default.csv) == 91 ]] || fail "default layouts: expected 91 lines, got $(wc -l <default.csv)"
ok "default layouts"

# --- the README's examples, verbatim ------------------------------------------
# The quick start's summary is the default experiment's, digit for digit.
readme="$src/README.md"
awk '/^```text$/ {on = 1; next} on && /^```$/ {exit} on' "$readme" >readme_summary.txt
[[ -s readme_summary.txt ]] || fail "README.md: no summary block"
(cd "$src" && timeout 120 "$hrc" experiment 2>"$tmp/summary.txt" >/dev/null) || fail "default experiment exited $?"
diff -u readme_summary.txt summary.txt >/dev/null || fail "README.md's summary differs from the default run: $(diff readme_summary.txt summary.txt)"
# Every "$ hrc simulate ..." line gives the JSON below it (allocator_ms aside).
runs=0
while IFS= read -r line; do
    runs=$((runs + 1))
    expected=$(grep -F -x -A1 -- "$line" "$readme" | sed -n 2p | sed 's/,"allocator_ms":[^}]*//')
    read -ra argv <<<"${line#\$ hrc }"
    got=$(cd "$src" && timeout 20 "$hrc" "${argv[@]}" | sed 's/,"allocator_ms":[^}]*//')
    [[ $got == "$expected" ]] || fail "README: $line"$'\n'"  got:      $got"$'\n'"  expected: $expected"
done < <(grep -E '^\$ hrc simulate ' "$readme")
((runs >= 1)) || fail "README.md: no '\$ hrc simulate' example"
# The trajectory | infer pipe of the README runs and ends on the target.
pipe=$(grep -E '^hrc trajectory .* \| hrc infer ' "$readme" | head -1)
[[ -n $pipe ]] || fail "README.md: no trajectory | infer example"
last=$(cd "$src" && eval "${pipe//hrc /\"$hrc\" }" | tail -1)
[[ ${last##*,} == s3 ]] || fail "README pipe: the last MAP goal is ${last##*,}, expected s3"
ok "README examples"

# --- byte-identical at any --jobs --------------------------------------------
args=(experiment --layouts "$layouts" --participants 30 --seed 11)
timeout 60 "$hrc" "${args[@]}" --jobs 1 >one.csv 2>/dev/null || fail "experiment --jobs 1 exited $?"
timeout 60 "$hrc" "${args[@]}" --jobs 2 >two.csv 2>/dev/null || fail "experiment --jobs 2"
timeout 60 "$hrc" "${args[@]}" --jobs 7 >seven.csv 2>/dev/null || fail "experiment --jobs 7"
cmp -s one.csv two.csv && cmp -s one.csv seven.csv || fail "output differs between --jobs 1, 2 and 7"
[[ $(head -1 one.csv) == "participant,condition,robot,layout,seed,beta_choice,bezier_b,completion_time,single_tasks,robot_single,human_single,both_single,robot_uncontested,human_uncontested,contested,replans,error_rate,status" ]] ||
    fail "header is $(head -1 one.csv)"
# 30 participants x 3 layouts x 3 robots, plus the header.
[[ $(wc -l <one.csv) == 271 ]] || fail "expected 271 lines, got $(wc -l <one.csv)"
ok "jobs"

# --- shards, merged, equal the unsharded run --------------------------------
for k in 1 2 3 4; do
    timeout 60 "$hrc" "${args[@]}" --shard $k/4 --out shard$k.csv 2>/dev/null || fail "shard $k/4"
done
timeout 60 "$hrc" merge shard1.csv shard2.csv shard3.csv shard4.csv >merged.csv || fail "merge exited $?"
cmp -s merged.csv one.csv || fail "merged shards differ from the unsharded run"
# Shards given out of order merge the same; plain concatenation without the repeated headers too.
timeout 60 "$hrc" merge shard3.csv shard1.csv shard4.csv shard2.csv | cmp -s - one.csv || fail "merge order matters"
{ cat shard1.csv; for k in 2 3 4; do tail -n +2 shard$k.csv; done; } | cmp -s - one.csv || fail "concatenated shards differ"
# Missing, duplicated and foreign shards are errors naming the problem.
timeout 10 "$hrc" merge shard1.csv shard2.csv shard3.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "shard 4/4 is missing" err.txt || fail "merge with a missing shard: $(cat err.txt)"
timeout 10 "$hrc" merge shard1.csv shard1.csv shard2.csv shard3.csv shard4.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "given twice" err.txt || fail "merge with a duplicated shard: $(cat err.txt)"
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 30 --seed 12 --shard 4/4 --out other4.csv 2>/dev/null
timeout 10 "$hrc" merge shard1.csv shard2.csv shard3.csv other4.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "settings differ" err.txt || fail "merge with a shard of another seed: $(cat err.txt)"
ok "shards and merge"

# --- three shards through GNU parallel ---------------------------------------
if command -v parallel >/dev/null; then
    timeout 120 parallel --will-cite --jobs 3 --joblog joblog.txt \
        "$hrc" "${args[@]}" --shard {}/3 --out p{}.csv ::: 1 2 3 2>/dev/null || fail "GNU parallel run exited $?"
    timeout 60 "$hrc" merge p1.csv p2.csv p3.csv | cmp -s - one.csv || fail "GNU parallel shards differ from the unsharded run"
    ok "GNU parallel"
else
    fail "GNU parallel is not installed (scripts/setup installs the Debian package parallel)"
fi

# --- interrupted runs keep every finished row; --resume completes them --------
big=(experiment --layouts "$layouts" --participants 3000 --seed 5 --jobs 2)
timeout 300 "$hrc" "${big[@]}" --out full.csv 2>/dev/null || fail "uninterrupted big run"
for sig in INT TERM; do
    rm -f cut.csv cut.csv.meta.json
    "$hrc" "${big[@]}" --out cut.csv 2>/dev/null &
    pid=$!
    sleep 1
    kill -$sig $pid
    wait $pid
    rc=$?
    [[ $rc == 130 ]] || fail "SIG$sig: exit code $rc, expected 130"
    rows=$(($(wc -l <cut.csv) - 1))
    total=$(($(wc -l <full.csv) - 1))
    ((rows > 0 && rows < total)) || fail "SIG$sig: $rows of $total rows kept (the run was too fast or too slow to cut)"
    # Every kept line is a complete row of the uninterrupted run.
    [[ $(tail -c 1 cut.csv | od -An -c | tr -d ' ') == '\n' ]] || fail "SIG$sig: the last row is torn"
    sort full.csv >full.sorted
    sort cut.csv | comm -23 - full.sorted | grep -q . && fail "SIG$sig: a kept row is not a row of the full run"
    timeout 300 "$hrc" "${big[@]}" --out cut.csv --resume 2>/dev/null || fail "SIG$sig: --resume exited $?"
    cmp -s cut.csv full.csv || fail "SIG$sig: the resumed file differs from the uninterrupted run"
    ok "SIG$sig after $rows rows, resumed"
done
# A torn last row (as a crash could leave) is dropped and re-run.
head -c -7 full.csv >torn.csv
cp full.csv.meta.json torn.csv.meta.json
timeout 300 "$hrc" "${big[@]}" --out torn.csv --resume 2>/dev/null || fail "resume of a torn file"
cmp -s torn.csv full.csv || fail "resume of a torn file differs"
# Resume with other settings is refused.
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 3000 --seed 6 --out torn.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "other settings" err.txt || fail "resume with another seed: $(cat err.txt)"
# The allocator's time limit is a setting: recorded, and compared on resume and merge.
grep -Eq '"allocator_time_limit": 10(\.0)?,' full.csv.meta.json || fail "meta.json lacks allocator_time_limit 10"
timeout 60 "$hrc" "${big[@]}" --allocator-time-limit 5 --out torn.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "other settings" err.txt || fail "resume with another allocator time limit: $(cat err.txt)"
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 2 --allocator-time-limit 5 --shard 1/2 --out tl1.csv 2>/dev/null ||
    fail "experiment --allocator-time-limit 5 exited $?"
grep -Eq '"allocator_time_limit": 5(\.0)?,' tl1.csv.meta.json || fail "meta.json lacks allocator_time_limit 5"
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 2 --shard 2/2 --out tl2.csv 2>/dev/null || fail "shard 2/2 exited $?"
timeout 10 "$hrc" merge tl1.csv tl2.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "settings differ" err.txt || fail "merge of shards with other allocator time limits: $(cat err.txt)"
ok "resume"

# --- bad input ---------------------------------------------------------------
expect_error() {
    local code=$1 pattern=$2
    shift 2
    timeout 20 "$hrc" "$@" >/dev/null 2>err.txt
    local rc=$?
    [[ $rc == "$code" ]] || fail "hrc $*: exit $rc, expected $code; stderr: $(cat err.txt)"
    grep -Eq -- "$pattern" err.txt || fail "hrc $*: stderr does not match '$pattern': $(cat err.txt)"
}
expect_error 1 "not a directory" experiment --layouts /nonexistent
mkdir empty && expect_error 1 "no \*.json" experiment --layouts empty
expect_error 1 "shard" experiment --layouts "$layouts" --shard 3/2
expect_error 1 "--resume needs --out" experiment --layouts "$layouts" --resume
expect_error 2 "" experiment --layouts "$layouts" --participants 0
expect_error 2 "" simulate "$layouts/scatter5.json" --robot psychic
expect_error 1 "scripted" simulate "$layouts/scatter5.json" --robot fixed --human scripted
expect_error 1 "--order.*nope" simulate "$layouts/scatter5.json" --robot fixed --human scripted --order nope
expect_error 1 "dt" simulate "$layouts/scatter5.json" --robot fixed --dt 0
expect_error 1 "gamma" simulate "$layouts/scatter5.json" --robot bayesian --gamma 1.5
for t in 0 -1 nan 1e300; do
    expect_error 1 "--allocator-time-limit: .* must be" simulate "$layouts/scatter5.json" --robot fixed --allocator-time-limit "$t"
    expect_error 1 "--allocator-time-limit: .* must be" experiment --layouts "$layouts" --allocator-time-limit "$t"
done
expect_error 2 "" simulate "$layouts/scatter5.json" --robot fixed --allocator-time-limit abc
expect_error 1 "cannot open" merge /nonexistent.csv
expect_error 1 "regular file" experiment --layouts "$layouts" --participants 1 --out /dev/null --resume
[[ -c /dev/null ]] || fail "/dev/null is no longer a device"
ok "errors"

echo "cli.experiment: $failures failures"
((failures == 0))
