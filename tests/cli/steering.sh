#!/usr/bin/env bash
# CLI tests of the humans given by their motion (docs/model.md §3.10, §3.11):
# `hrc simulate --human steering --samples`, replayed exactly by `--human
# trajectory --trajectory`; a recorded trajectory against each robot; bad
# trajectory files and options, named; `hrc experiment --human steering`
# deterministic at any thread count and sharding.
# Usage: bash steering.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.steering)
source "$(dirname "$0")/lib.bash" "$@"
cd "$tmp"
layouts="$src/data/layouts/paper"
layout="$layouts/candidate-011.json"
# succeeds ARGS...: hrc ARGS... exits 0 (its stdout may be empty).
succeeds() {
    checks=$((checks + 1))
    run "$@"
    ((rc == 0)) || fail "hrc $*: exit $rc; stderr: $err"
}
measures='[.status, .completion_time, .robot_single, .human_single, .both_single, .contested, .replans, .error_rate, .error_rate_belief]'

# --- the steering human, replayed as a trajectory ---------------------------------
for robot in fixed reactive bayesian; do
    expect 0 '"human":"steering"' simulate "$layout" --robot $robot --human steering --seed 7 --change-rate 0.2 \
        --samples "steer-$robot.csv"
    want=$(jq -c "$measures" <<<"$out")
    check "samples header" [ "$(head -1 "steer-$robot.csv")" == "t,x,y" ]
    expect 0 '"human":"trajectory"' simulate "$layout" --robot $robot --human trajectory --trajectory "steer-$robot.csv"
    got=$(jq -c "$measures" <<<"$out")
    check "replay of the steering human ($robot): $got vs $want" [ "$got" == "$want" ]
    # The replay's own samples are the file's.
    expect 0 . simulate "$layout" --robot $robot --human trajectory --trajectory "steer-$robot.csv" --samples again.csv
    check "samples of a replay ($robot)" cmp -s again.csv "steer-$robot.csv"
    rm -f again.csv
done
ok "steering replayed"

# --- a recorded trajectory against each robot ---------------------------------------
# hrc trajectory draws the Bezier path to task s1 (from the human's start); replayed
# against each robot, the human reaches s1's disc first, then stands there.
expect 0 . trajectory "$layout" --to s1 --side left
printf '%s\n' "$out" >bezier.csv
for robot in fixed reactive oracle bayesian; do
    expect 0 '"status"' simulate "$layout" --robot $robot --human trajectory --trajectory bezier.csv \
        --trial-time-limit 60 --trace "trace-$robot.jsonl"
    check "trace of the trajectory human ($robot)" jq -e -s '.[0].settings.human.model == "trajectory" and
        .[0].settings.human.reach_radius == 0.45 and .[-1].type == "result"' "trace-$robot.jsonl" >/dev/null
done
ok "recorded trajectory"

# --- bad files and options ----------------------------------------------------------
printf 't,x,y\n0,%s\n1,9,9\n' "$(jq -r '.human | map(tostring) | join(",")' "$layout")" >fast.csv
expect_error 1 'fast.csv: sample 1 \(t = 1\): .*faster than the layout.s speed' \
    simulate "$layout" --robot fixed --human trajectory --trajectory fast.csv
printf 't,x,y\n0,%s\n0,%s\n' "$(jq -r '.human | map(tostring) | join(",")' "$layout")" \
    "$(jq -r '.human | map(tostring) | join(",")' "$layout")" >same.csv
expect_error 1 'same.csv: sample 1 \(t = 0\): t must be after' simulate "$layout" --robot fixed --human trajectory \
    --trajectory same.csv
printf 't,x,y\n0,0,0\n' >elsewhere.csv
expect_error 1 "elsewhere.csv: sample 0 \\(t = 0\\): the first sample \\(0, 0\\) must be the layout's human start" \
    simulate "$layout" --robot fixed --human trajectory --trajectory elsewhere.csv
printf 't,x,y\n0,1,nan\n' >nan.csv
expect_error 1 'nan.csv' simulate "$layout" --robot fixed --human trajectory --trajectory nan.csv
expect_error 1 'missing.csv' simulate "$layout" --robot fixed --human trajectory --trajectory missing.csv
expect_error 2 -- '--human trajectory needs --trajectory' simulate "$layout" --robot fixed --human trajectory
expect_error 2 -- '--trajectory: only the trajectory human' simulate "$layout" --robot fixed --trajectory bezier.csv
expect_error 2 -- '--reach-radius 5 must be less than half the distance between tasks' \
    simulate "$layout" --robot fixed --human steering --reach-radius 5
expect_error 2 -- '--reach-radius: only the steering and trajectory humans' \
    simulate "$layout" --robot fixed --reach-radius 0.3
expect_error 2 -- '--step-beta: only the steering human' simulate "$layout" --robot fixed --step-beta 3
expect_error 2 -- '--step-beta -1 must be finite' simulate "$layout" --robot fixed --human steering --step-beta -1
expect_error 2 -- '--change-rate inf must be' simulate "$layout" --robot fixed --human steering --change-rate inf
expect_error 2 -- '--bezier-b: the steering human does not move on Bezier paths' \
    simulate "$layout" --robot fixed --human steering --bezier-b 0.2
expect_error 2 -- '--samples: only the steering and trajectory humans' \
    simulate "$layout" --robot fixed --samples s.csv
expect_error 2 'trajectory' experiment --layouts "$layouts" --participants 1 --human trajectory
expect_error 2 -- '--bezier-b-spread: the steering human' experiment --layouts "$layouts" --participants 1 \
    --human steering --bezier-b-spread 0.2
ok "errors named"

# --- hrc experiment --human steering ------------------------------------------------
common=(experiment --layouts "$layouts" --participants 3 --seed 4 --design all --human steering --avoiders 0.5)
run_timeout=120
succeeds "${common[@]}" --jobs 1 --out one.csv
succeeds "${common[@]}" --jobs 2 --out two.csv
check "steering experiment at 1 and 2 threads" cmp -s <(cut -d, -f1-20 one.csv) <(cut -d, -f1-20 two.csv)
succeeds "${common[@]}" --jobs 2 --shard 1/2 --out s1.csv
succeeds "${common[@]}" --jobs 2 --shard 2/2 --out s2.csv
succeeds merge s1.csv s2.csv --out merged.csv
check "steering experiment sharded and merged" cmp -s <(cut -d, -f1-20 one.csv) <(cut -d, -f1-20 merged.csv)
check "steering experiment's settings" jq -e '.settings.human.model == "steering" and .settings.human.step_beta == 80' \
    one.csv.meta.json >/dev/null
# A row replays with hrc simulate: its seed, beta_choice and penalty.
column() { head -1 "$2" | tr ',' '\n' | grep -n -x "$1" | cut -d: -f1; }
row=$(awk -F, 'NR == 6' one.csv)
IFS=, read -r _ _ robot name seed beta _ penalty <<<"$(cut -d, -f1-8 <<<"$row")"
want=$(cut -d, -f"$(column completion_time one.csv)" <<<"$row")
expect 0 . simulate "$layouts/$name.json" --robot "$robot" --seed "$seed" --human steering --beta-choice "$beta" \
    --avoid-penalty "$penalty"
check "replay of a steering row: $(jq .completion_time <<<"$out") vs $want" [ "$(jq -r .completion_time <<<"$out")" == "$want" ]
ok "steering experiment"

finish
