#!/usr/bin/env bash
# CLI tests of `hrc calibrate` (docs/model.md §8.4): one JSON line per pilot
# robot with the documented keys; deterministic; its estimate is what `hrc
# fit` returns on the choices `hrc experiment` writes for that pilot at the
# median it found (an end-to-end check through the CSV); the estimates of its
# runs straddle the target at the bracket's ends; usage errors.
# Usage: bash calibrate.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.calibrate)
source "$(dirname "$0")/lib.bash" "$@"
cd "$src"
run_timeout=120

small=(--participants 6 --seed 3 --tolerance 1e-2 --jobs 2)
expect 0 '"pilot_robot":"fixed".*' calibrate "${small[@]}" --pilot-robot fixed,all
first=$out
[[ $(wc -l <<<"$first") == 2 ]] || fail "two pilot robots, not two lines: $first"
for key in pilot_robot participants layouts trials human beta_choice_spread avoiders seed target median median_se estimate \
    estimate_se estimate_se_clustered decisions slope evaluations; do
    jq -e "has(\"$key\")" <<<"$(head -1 <<<"$first")" >/dev/null || fail "no key $key in $(head -1 <<<"$first")"
done
all=$(sed -n 2p <<<"$first")
[[ $(jq -r .pilot_robot <<<"$all") == all && $(jq .trials <<<"$all") == $((6 * 15 * 4)) ]] ||
    fail "the pooled pilot: $(jq -c '{pilot_robot, trials}' <<<"$all")"
# The target lies between the estimates of the two medians closest to the answer on either side.
jq -e '.median as $m | .target as $t | [.evaluations[] | select(.median < $m)] | max_by(.median).estimate < $t' <<<"$all" >/dev/null &&
    jq -e '.median as $m | .target as $t | [.evaluations[] | select(.median > $m * 1.001 and .median < $m * 1.04)] | min_by(.median).estimate >= $t' <<<"$all" >/dev/null ||
    fail "the bracket does not straddle the target: $(jq -c .evaluations <<<"$all")"
expect 0 '' calibrate "${small[@]}" --pilot-robot fixed,all
[[ $out == "$first" ]] || fail "two runs differ"
ok "two pilots, deterministic"

# hrc experiment --design all at that median, then hrc fit: the same estimate.
median=$(jq -r .median <<<"$all")
timeout 120 "$hrc" experiment --design all --participants 6 --seed 3 --beta-choice "$median" --choices "$tmp/c.csv" \
    --out "$tmp/t.csv" 2>/dev/null || fail "experiment at the median $median"
fitted=$("$hrc" fit "$tmp/c.csv" --model blind | jq .models[0].beta)
near "$fitted" "$(jq .estimate <<<"$all")" 1e-12 || fail "hrc fit gives $fitted on the pilot's choices, calibrate $(jq .estimate <<<"$all")"
ok "the estimate is hrc fit's on hrc experiment's choices"

# Usage errors: exit 2, the option named.
expect 2 '--beta-choice: hrc calibrate finds' calibrate --beta-choice 1.3
expect 2 'robot "cyborg"' calibrate --pilot-robot fixed,cyborg
expect 2 '--target 0 must be' calibrate --target 0
expect 2 '--lower/--upper' calibrate --lower 3 --upper 2
expect 2 'only the sees-robot and boltzmann humans' calibrate --human optimal
expect 1 'is not between them' calibrate "${small[@]}" --lower 5 --upper 6
# A pilot with racers (docs/model.md §8.4): recorded, and another population's median.
expect 0 '"avoiders":0.5' calibrate "${small[@]}" --pilot-robot fixed --avoiders 0.5
# (the coarse bisection may land on the same median: the pilot's estimates there differ)
[[ $(jq .estimate <<<"$out") != $(head -1 <<<"$first" | jq .estimate) ]] || fail "--avoiders 0.5 left the pilot as it was"
expect 2 '--avoiders 0.5: only the sees-robot and steering humans' calibrate --human boltzmann --avoiders 0.5
expect 0 'pilot' calibrate --help

finish
