#!/usr/bin/env bash
# CLI tests of `hrc simulate`, `hrc experiment` and `hrc merge`: byte-identical
# output at any --jobs and sharding (also through GNU parallel), no lost rows
# on SIGINT/SIGTERM and --resume to the uninterrupted result, clear errors.
# Usage: bash experiment.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.experiment)
source "$(dirname "$0")/lib.bash" "$@"
cd "$tmp"
layouts="$src/data/layouts/examples"

# --- hrc simulate: one JSON object with the docs/model.md §7.2 measures -----------
for robot in fixed reactive oracle bayesian; do
    out=$(timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot $robot --seed 7) || fail "simulate --robot $robot exited $?"
    for key in completion_time robot_single human_single both_single contested replans error_rate error_rate_belief status; do
        grep -q "\"$key\":" <<<"$out" || fail "simulate --robot $robot: no $key in $out"
    done
    if [[ $robot == bayesian ]]; then
        grep -q '"error_rate":null' <<<"$out" && fail "simulate bayesian: error_rate is null"
        grep -q '"error_rate_belief":null' <<<"$out" && fail "simulate bayesian: error_rate_belief is null"
    else
        grep -q '"error_rate":null' <<<"$out" || fail "simulate $robot: error_rate should be null"
        grep -q '"error_rate_belief":null' <<<"$out" || fail "simulate $robot: error_rate_belief should be null"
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
[[ $(head -1 one.csv) == "participant,condition,robot,layout,seed,beta_choice,bezier_b,avoid_penalty,completion_time,single_tasks,robot_single,human_single,both_single,robot_uncontested,human_uncontested,contested,replans,error_rate,error_rate_belief,status" ]] ||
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
# A crash (SIGKILL: no handler runs) keeps the rows written; --resume checks
# those written after the last checkpoint by re-running them, and finishes.
rm -f cut.csv cut.csv.meta.json
"$hrc" "${big[@]}" --out cut.csv 2>/dev/null &
pid=$!
sleep 2
kill -KILL $pid
wait $pid 2>/dev/null
timeout 300 "$hrc" "${big[@]}" --out cut.csv --resume 2>resume.txt || fail "resume after SIGKILL exited $?: $(cat resume.txt)"
cmp -s cut.csv full.csv || fail "SIGKILL: the resumed file differs from the uninterrupted run"
grep -Eq "^hrc experiment: resuming cut.csv: [0-9]+ of 27000 trials already done, running [0-9]+$" resume.txt ||
    fail "resume does not say how many trials were done: $(cat resume.txt)"
ok "SIGKILL, resumed"
# A torn last row (as a crash can leave) written before any checkpoint is
# dropped, the rows before it are checked by a re-run, and the file finished.
head -c -7 full.csv >torn.csv
sed -E 's/"rows": [0-9]+/"rows": 0/; s/"rows_fnv1a": "[0-9a-f]+"/"rows_fnv1a": "cbf29ce484222325"/' full.csv.meta.json >torn.csv.meta.json
timeout 300 "$hrc" "${big[@]}" --out torn.csv --resume 2>/dev/null || fail "resume of a torn file"
cmp -s torn.csv full.csv || fail "resume of a torn file differs"
# A row changed in the middle of a finished file is found (checksum, then a re-run names it).
awk -F, -v OFS=, 'NR == 5000 { $9 = 1.5 } 1' full.csv >changed.csv
cp full.csv.meta.json changed.csv.meta.json
timeout 300 "$hrc" "${big[@]}" --out changed.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q '^hrc: changed.csv:5000: trial .* was changed after hrc wrote it (completion_time "1.5" in the file' err.txt ||
    fail "resume of a file with a changed row: $(cat err.txt)"
# ... and one changed after the last checkpoint (a crash) too.
awk -F, -v OFS=, 'NR == 26990 { $11 = 9 } 1' full.csv >late.csv
sed -E 's/"rows": [0-9]+/"rows": 0/; s/"rows_fnv1a": "[0-9a-f]+"/"rows_fnv1a": "cbf29ce484222325"/' full.csv.meta.json >late.csv.meta.json
timeout 300 "$hrc" "${big[@]}" --out late.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q '^hrc: late.csv:26990: .*robot_single "9" in the file' err.txt ||
    fail "resume of a file with a changed row after the checkpoint: $(cat err.txt)"
# hrc merge checks the checksum too.
timeout 60 "$hrc" merge changed.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "changed after hrc wrote them" err.txt || fail "merge of a changed file: $(cat err.txt)"
# Resume with other settings is refused, naming the setting.
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 3000 --seed 6 --out torn.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "other settings (seed: 5 in the file, 6 now" err.txt || fail "resume with another seed: $(cat err.txt)"
timeout 60 "$hrc" "${big[@]}" --human optimal --out torn.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q 'human.model: "sees-robot" in the file, "optimal" now' err.txt || fail "resume with another human: $(cat err.txt)"
timeout 60 "$hrc" "${big[@]}" --timings --out torn.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q 'header differs' err.txt || fail "resume with --timings: $(cat err.txt)"
# A file written before beta_choice, bezier_b, single_tasks and the uncontested counts were added: its header differs.
{ echo "participant,condition,robot,layout,seed,completion_time,robot_single,human_single,both_single,contested,replans,error_rate,status"; tail -n +2 full.csv | cut -d, -f1-5,9,11-13,16-18,20; } >old.csv
cp full.csv.meta.json old.csv.meta.json
timeout 60 "$hrc" "${big[@]}" --out old.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q 'old.csv: its header differs from this hrc.s (column 6 is "completion_time", expected "beta_choice")' err.txt ||
    fail "resume of an old file: $(cat err.txt)"
timeout 60 "$hrc" merge old.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q 'header differs' err.txt || fail "merge of an old file: $(cat err.txt)"
# The allocator's time limit is a setting: recorded, and compared on resume and merge.
grep -Eq '"allocator_time_limit": 10(\.0)?,' full.csv.meta.json || fail "meta.json lacks allocator_time_limit 10"
timeout 60 "$hrc" "${big[@]}" --allocator-time-limit 5 --out torn.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "other settings (allocator_time_limit" err.txt || fail "resume with another allocator time limit: $(cat err.txt)"
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 2 --allocator-time-limit 5 --shard 1/2 --out tl1.csv 2>/dev/null ||
    fail "experiment --allocator-time-limit 5 exited $?"
grep -Eq '"allocator_time_limit": 5(\.0)?,' tl1.csv.meta.json || fail "meta.json lacks allocator_time_limit 5"
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 2 --shard 2/2 --out tl2.csv 2>/dev/null || fail "shard 2/2 exited $?"
timeout 10 "$hrc" merge tl1.csv tl2.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "settings differ" err.txt || fail "merge of shards with other allocator time limits: $(cat err.txt)"
ok "resume"

# --- no silent overwrite -------------------------------------------------------
small=(experiment --layouts "$layouts" --participants 2)
timeout 60 "$hrc" "${small[@]}" --seed 3 --out small.csv 2>/dev/null || fail "small run"
cp small.csv small.before
timeout 60 "$hrc" "${small[@]}" --seed 4 --out small.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "^hrc: small.csv: exists; add --resume to finish that run, or --force to replace it$" err.txt ||
    fail "experiment over an existing file: $(cat err.txt)"
cmp -s small.csv small.before || fail "a refused run changed the file"
timeout 60 "$hrc" "${small[@]}" --seed 4 --out small.csv --force 2>/dev/null || fail "--force exited $?"
cmp -s small.csv small.before && fail "--force did not replace the file"
rm small.csv
timeout 60 "$hrc" "${small[@]}" --seed 3 --out small.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "small.csv.meta.json: exists" err.txt || fail "experiment over a leftover .meta.json: $(cat err.txt)"
timeout 60 "$hrc" "${small[@]}" --seed 3 --out small2.csv --choices small-choices.csv 2>/dev/null || fail "run with --choices"
cp small-choices.csv choices.before
timeout 60 "$hrc" "${small[@]}" --seed 4 --out small3.csv --choices small-choices.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "^hrc: small-choices.csv: exists; add --force to replace it$" err.txt ||
    fail "experiment --choices over an existing file: $(cat err.txt)"
[[ -e small3.csv ]] && fail "a run refused for its --choices file created --out"
cmp -s small-choices.csv choices.before || fail "a refused run changed the choices file"
timeout 60 "$hrc" "${small[@]}" --seed 4 --out small3.csv --choices small-choices.csv --force 2>/dev/null || fail "--choices --force"
cmp -s small-choices.csv choices.before && fail "--force did not replace the choices file"
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --choices sim-choices.csv >/dev/null || fail "simulate --choices"
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --choices sim-choices.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "sim-choices.csv: exists; add --force" err.txt || fail "simulate --choices over an existing file: $(cat err.txt)"
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --choices sim-choices.csv --force >/dev/null || fail "simulate --choices --force"
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --trace - >/dev/null 2>&1 || fail "simulate --trace - (stdout is never refused)"
timeout 60 "$hrc" merge shard1.csv shard2.csv shard3.csv shard4.csv --out merged-out.csv || fail "merge --out"
cmp -s merged-out.csv one.csv || fail "merge --out differs"
timeout 60 "$hrc" merge shard1.csv shard2.csv shard3.csv shard4.csv --out merged-out.csv 2>err.txt
[[ $? == 1 ]] && grep -q "merged-out.csv: exists; add --force" err.txt || fail "merge over an existing file: $(cat err.txt)"
timeout 60 "$hrc" merge shard1.csv shard2.csv shard3.csv shard4.csv --out merged-out.csv --force || fail "merge --force"
timeout 60 "$hrc" merge shard1.csv shard2.csv shard3.csv shard4.csv --out shard1.csv --force 2>err.txt
[[ $? == 2 ]] && grep -q "is one of the shards" err.txt || fail "merge onto a shard: $(cat err.txt)"
echo x >trace.jsonl
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --trace trace.jsonl >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "trace.jsonl: exists; add --force" err.txt || fail "simulate --trace over a file: $(cat err.txt)"
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --trace trace.jsonl --force >/dev/null || fail "--trace --force"
# The settings are written first: when they cannot be, no header-only CSV is left.
mkdir nometa.csv.meta.json
timeout 20 "$hrc" "${small[@]}" --out nometa.csv --force >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "nometa.csv.meta.json" err.txt || fail "unwritable meta: $(cat err.txt)"
[[ -e nometa.csv ]] && fail "a CSV was left behind although its settings could not be written"
timeout 20 "$hrc" "${small[@]}" --out /nonexistent/dir/x.csv >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q "(No such file or directory)" err.txt || fail "no OS reason: $(cat err.txt)"
ok "no silent overwrite"

# --- seeds survive doubles; a row replays with the README's one-liner ------------
awk -F, 'NR > 1 && (length($5) > 16 || (length($5) == 16 && $5 > "9007199254740991")) { bad = 1 } END { exit bad }' full.csv ||
    fail "a seed is 2^53 or more"
awk -F, 'NR > 1 && length($5) == 16 { n++ } END { exit !(n > 0) }' full.csv || fail "no seed uses the top bits"
replay=$(grep -E "^awk -F, -v row=7 .* \| xargs hrc simulate$" "$readme")
[[ -n $replay ]] || fail "README.md: no replay one-liner"
(cd "$src" && timeout 60 "$hrc" experiment --participants 4 --out "$tmp/paper.csv" 2>/dev/null) || fail "paper run"
mkdir -p out && cp paper.csv out/trials.csv
got=$(cd "$src" && eval "$(sed "s#out/trials.csv#$tmp/out/trials.csv#; s#xargs hrc#xargs $hrc#" <<<"$replay")")
row=$(sed -n 8p paper.csv)
IFS=, read -r _ _ robot layout seed _ _ _ time singles rs hs bs ru hu cont replans err err_belief status <<<"$row"
expected="\"seed\":$seed,\"status\":\"$status\",\"completion_time\":$time,\"robot_single\":$rs,\"human_single\":$hs,\"both_single\":$bs,\"robot_uncontested\":$ru,\"human_uncontested\":$hu,\"contested\":$cont,\"single_tasks\":$singles,\"replans\":$replans"
[[ $got == *"\"layout\":\"$layout\",\"robot\":\"$robot\""* && $got == *"$expected"* ]] ||
    fail "the README's replay of row 7 does not give the row"$'\n'"  row: $row"$'\n'"  got: $got"
ok "seeds and replay"

# --- the layout is its file stem in simulate and experiment ----------------------
cp "$layouts/scatter5.json" renamed.json
timeout 20 "$hrc" simulate renamed.json --robot fixed | grep -q '"layout":"renamed"' || fail "simulate: layout is not the file stem"
mkdir stems && cp "$layouts/scatter5.json" "stems/a,b.json"
timeout 20 "$hrc" experiment --layouts stems --participants 1 2>/dev/null | sed -n 2p | grep -q '^0,oracle,fixed,"a,b",' ||
    fail "experiment: a layout name with a comma is not quoted"
ok "layout identity"

# --- RFC 4180: shards with CRLF line ends merge to the same run -------------------
mkdir crlf
for k in 1 2 3 4; do sed 's/$/\r/' shard$k.csv >crlf/shard$k.csv; cp shard$k.csv.meta.json crlf/; done
timeout 60 "$hrc" merge crlf/shard1.csv crlf/shard2.csv crlf/shard3.csv crlf/shard4.csv | cmp -s - one.csv ||
    fail "merge of CRLF shards differs"
ok "CRLF shards"

# --- deprecated spellings still work, with one line on stderr ---------------------
a=$(timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --trial-time-limit 500 | sed 's/,"allocator_ms".*//')
b=$(timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --time-limit 500 2>err.txt | sed 's/,"allocator_ms".*//')
[[ $a == "$b" ]] || fail "--time-limit and --trial-time-limit differ"
[[ $(cat err.txt) == "hrc: --time-limit is deprecated, use --trial-time-limit" ]] || fail "--time-limit: $(cat err.txt)"
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --trial-time-limit 0.5 | grep -q '"status":"failed"' ||
    fail "--trial-time-limit 0.5 does not fail the trial"
ok "deprecated spellings"

# --- scripts/run --out FILE: the caller's path, refused when it exists ------------
mkdir -p caller/rel
(cd caller && HRC_BIN="$hrc" timeout 60 "$src/scripts/run" --out rel/run.csv --participants 2 --layouts ../stems 2>run.err) ||
    fail "scripts/run --out exited $?: $(cat caller/run.err)"
[[ $(wc -l <caller/rel/run.csv 2>/dev/null) == 7 && -f caller/rel/run.csv.meta.json ]] || fail "scripts/run --out: no caller/rel/run.csv"
(cd caller && HRC_BIN="$hrc" timeout 60 "$src/scripts/run" --out rel/run.csv --participants 2 --layouts ../stems 2>run.err)
[[ $? == 1 ]] && grep -q "run.csv: exists" caller/run.err || fail "scripts/run over an existing file: $(cat caller/run.err)"
(cd caller && HRC_BIN="$hrc" timeout 60 "$src/scripts/run" --out rel/run.csv --participants 2 --layouts ../stems --force 2>/dev/null) ||
    fail "scripts/run --force"
# scripts/reproduce resolves its paths against the caller's directory too.
mkdir caller/nolayouts
(cd caller && timeout 20 "$src/scripts/reproduce" --layouts nolayouts 2>reproduce.err)
[[ $? == 1 ]] && grep -q "no layouts (\*.json) in $tmp/caller/nolayouts" caller/reproduce.err ||
    fail "scripts/reproduce --layouts relative: $(cat caller/reproduce.err)"
ok "scripts/run and scripts/reproduce paths"

# --- progress: no rate or ETA before the first trial ------------------------------
timeout 60 "$hrc" "${small[@]}" --progress >/dev/null 2>progress.txt || fail "--progress"
tr '\r' '\n' <progress.txt | grep -Eq '^hrc experiment: 0/[0-9]+ trials, ' && fail "progress shows a rate before the first trial: $(cat progress.txt)"
tr '\r' '\n' <progress.txt | grep -Eq '^hrc experiment: 18/18 trials' || fail "no final progress: $(cat progress.txt)"
# Interrupted on stdout: no advice to --resume (it needs --out).
"$hrc" "${big[@]}" >stdout.csv 2>err.txt &
pid=$!
sleep 1
kill -INT $pid
wait $pid
grep -q "interrupted" err.txt && ! grep -q "finish with --resume" err.txt || fail "stdout interrupt message: $(cat err.txt)"
ok "messages"

# --- bad input ---------------------------------------------------------------
expect_error 1 "not a directory" experiment --layouts /nonexistent
mkdir empty && expect_error 1 "no \*.json" experiment --layouts empty
expect_error 2 "shard" experiment --layouts "$layouts" --shard 3/2
expect_error 2 "shard" experiment --layouts "$layouts" --shard x
expect_error 2 "--resume needs --out" experiment --layouts "$layouts" --resume
expect_error 2 "--resume and --force" experiment --layouts "$layouts" --resume --force --out x.csv
expect_error 2 "" experiment --layouts "$layouts" --participants 0
expect_error 2 "--participants: 2.5 is not a whole number" experiment --layouts "$layouts" --participants 2.5
expect_error 2 "--seed: -1 is not a seed" experiment --layouts "$layouts" --seed -1
expect_error 2 "--seed: 9007199254740992 is above the largest seed" experiment --layouts "$layouts" --seed 9007199254740992
expect_error 2 "--seed: -1 is not a seed" simulate "$layouts/scatter5.json" --robot fixed --seed -1
expect_error 2 "--seed: 1e3 is not a seed" simulate "$layouts/scatter5.json" --robot fixed --seed 1e3
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --seed 9007199254740991 | grep -q '"seed":9007199254740991,' ||
    fail "simulate --seed 2^53-1"
expect_error 2 "" simulate "$layouts/scatter5.json" --robot psychic
expect_error 2 "--human scripted needs --order" simulate "$layouts/scatter5.json" --robot fixed --human scripted
expect_error 2 "--order.*nope" simulate "$layouts/scatter5.json" --robot fixed --human scripted --order nope
expect_error 2 "--order: only the scripted human" simulate "$layouts/scatter5.json" --robot fixed --order s1
expect_error 2 "--order: .* are not in it" simulate "$layouts/scatter5.json" --robot fixed --human scripted --order s1
expect_error 2 "--order: task \"s1\" is listed twice" simulate "$layouts/scatter5.json" --robot fixed --human scripted --order s1,s1
expect_error 2 "--order: an experiment runs many layouts" experiment --layouts "$layouts" --human scripted --order s1
expect_error 2 "--alpha: only the epsilon human" simulate "$layouts/scatter5.json" --robot fixed --alpha 0.5
expect_error 2 "--alpha: only the epsilon human" experiment --layouts "$layouts" --alpha 0.5
expect_error 2 "--beta-choice: only the sees-robot, boltzmann and steering humans" simulate "$layouts/scatter5.json" --robot fixed --human optimal --beta-choice 2
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --beta-choice 2 >/dev/null || fail "--beta-choice with the default (sees-robot) human"
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --human boltzmann --beta-choice 2 >/dev/null || fail "--beta-choice with the boltzmann human"
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --avoid-penalty 2 >/dev/null || fail "--avoid-penalty with the default human"
expect_error 2 "--avoid-penalty: only the sees-robot and steering humans" simulate "$layouts/scatter5.json" --robot fixed --human boltzmann --avoid-penalty 2
expect_error 2 "--avoid-penalty: only the sees-robot and steering humans" experiment --layouts "$layouts" --human optimal --avoid-penalty 2
expect_error 2 "--beta-choice-spread: only the sees-robot, boltzmann and steering humans" experiment --layouts "$layouts" --human epsilon --beta-choice-spread 0.5
expect_error 2 "--bezier-b-spread: --straight" experiment --layouts "$layouts" --straight --bezier-b-spread 0.5
expect_error 2 "" simulate "$layouts/scatter5.json" --robot fixed --beta-choice-spread 0.5
expect_error 2 "" simulate "$layouts/scatter5.json" --robot fixed --common-random-numbers
expect_error 2 "--choices cannot be resumed" experiment --layouts "$layouts" --out x.csv --resume --choices x-choices.csv
expect_error 2 "--gamma: only the bayesian robot" simulate "$layouts/scatter5.json" --robot fixed --gamma 0.5
expect_error 2 "" simulate "$layouts/scatter5.json" --robot fixed --straight --bezier-b 0.2
expect_error 2 "dt" simulate "$layouts/scatter5.json" --robot fixed --dt 0
expect_error 2 "gamma" simulate "$layouts/scatter5.json" --robot bayesian --gamma 1.5
expect_error 2 "--alpha .* must be in" simulate "$layouts/scatter5.json" --robot fixed --human epsilon --alpha 2
expect_error 2 "--trial-time-limit" simulate "$layouts/scatter5.json" --robot fixed --trial-time-limit 0
ids=$(sed -nE 's/.*"id": *"([^"]*)".*/\1/p' "$layouts/scatter5.json" | paste -sd,)
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --human scripted --order "$ids" | grep -q '"status":"ok"' ||
    fail "a full --order $ids does not finish"
timeout 20 "$hrc" simulate "$layouts/scatter5.json" --robot fixed --human epsilon --alpha 0.5 >/dev/null || fail "--human epsilon --alpha"
for t in 0 -1 nan 1e300; do
    expect_error 2 "--allocator-time-limit: .* must be" simulate "$layouts/scatter5.json" --robot fixed --allocator-time-limit "$t"
    expect_error 2 "--allocator-time-limit: .* must be" experiment --layouts "$layouts" --allocator-time-limit "$t"
done
expect_error 2 "" simulate "$layouts/scatter5.json" --robot fixed --allocator-time-limit abc
for t in -1 nan inf; do
    expect_error 2 "--replan-latency $t must be a finite number of seconds >= 0" simulate "$layouts/scatter5.json" --robot oracle --replan-latency "$t"
done
expect_error 1 "cannot open .*No such file" merge /nonexistent.csv
expect_error 1 "regular file" experiment --layouts "$layouts" --participants 1 --out /dev/null --resume
[[ -c /dev/null ]] || fail "/dev/null is no longer a device"
ok "errors"

# --- --replan-latency (docs/model.md §6.10) ------------------------------------------
# 0 is today's behaviour byte for byte: the trials, their settings and a trace.
for robot in oracle bayesian; do
    "$hrc" simulate "$layouts/scatter5.json" --robot $robot --seed 3 --trace lat-none.jsonl --force >lat-none.json
    "$hrc" simulate "$layouts/scatter5.json" --robot $robot --seed 3 --replan-latency 0 --trace lat-0.jsonl --force >lat-0.json
    # All but the wall time in the allocator (the result, the trace's last line).
    cmp <(head -n -1 lat-none.jsonl) <(head -n -1 lat-0.jsonl) &&
        cmp <(jq -c 'del(.allocator_ms)' lat-none.json) <(jq -c 'del(.allocator_ms)' lat-0.json) ||
        fail "simulate --robot $robot --replan-latency 0 differs from no latency"
done
"$hrc" experiment --layouts "$layouts" --participants 4 --out lat-none.csv 2>/dev/null
"$hrc" experiment --layouts "$layouts" --participants 4 --replan-latency 0 --out lat-0.csv 2>/dev/null
cmp lat-none.csv lat-0.csv && cmp lat-none.csv.meta.json lat-0.csv.meta.json || fail "experiment --replan-latency 0 differs"
# A latency is recorded, changes the oracle's trials, and is part of the settings a resume checks.
"$hrc" experiment --layouts "$layouts" --participants 4 --replan-latency 1.5 --out lat-1.csv 2>/dev/null
[[ $(jq .settings.replan_latency lat-1.csv.meta.json) == 1.5 ]] || fail "the meta file does not record replan_latency 1.5"
cmp -s lat-0.csv lat-1.csv && fail "a 1.5 s re-plan latency changed no trial"
"$hrc" experiment --layouts "$layouts" --participants 4 --out lat-1.csv --resume >/dev/null 2>err.txt
[[ $? == 1 ]] && grep -q 'replan_latency' err.txt || fail "resume without the latency of the file: $(cat err.txt)"
"$hrc" simulate "$layouts/scatter5.json" --robot oracle --seed 3 --replan-latency 0.5 --trace lat.jsonl --force >/dev/null
[[ $(head -1 lat.jsonl | jq .settings.replan_latency) == 0.5 ]] || fail "the trace header does not record replan_latency"
# Every re-plan takes effect 0.5 s after the state it was computed from.
bad=$(jq -r 'select(.type == "replan" and .counted) | select((.t - .computed_at - 0.5) | fabs > 1e-9) | .t' lat.jsonl)
[[ -z $bad ]] && grep -q computed_at lat.jsonl || fail "re-plans not taking effect 0.5 s after their state: $bad"
ok "replan latency"

finish
