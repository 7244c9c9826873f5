#!/usr/bin/env bash
# CLI tests of `hrc fit`: a hand-computed fit end to end (the numbers of
# tests/test_fit.cpp's "estimates and standard errors by hand"), the boundary
# lambda = inf, logs where the fit used to stall, stdin, --by participant as
# JSON Lines and CSV, the default layouts, and exit codes for bad data and
# usage errors.
# Usage: bash fit.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.fit)
source "$(dirname "$0")/lib.bash" "$@"
cd "$src"

# A layout with a near (n, distance 1) and a far (f, 2) task from the origin
# and two at distance 1 (e1, e2).
mkdir -p "$tmp/layouts"
cat >"$tmp/layouts/two.json" <<'EOF'
{"name": "two", "human": [0, 0], "robot": [5, 5], "speed": 1,
 "tasks": [{"id": "n", "type": "single", "pos": [1, 0]}, {"id": "f", "type": "single", "pos": [2, 0]},
           {"id": "e1", "type": "single", "pos": [0, 1]}, {"id": "e2", "type": "single", "pos": [0, -1]},
           {"id": "j", "type": "joint", "pos": [3, 3]}]}
EOF
header=participant,condition,robot,layout,seed,decision,t,human_x,human_y,remaining,robot_target,robot_target_visible,chosen
# Participant 1: n/f four times, f chosen once (beta = ln 3); participant 2: e1/e2 four
# times with e1 the robot's visible target, chosen once (lambda = 1); one
# decision with a single task left (skipped).
{
    echo $header
    echo '1,oracle,fixed,two,11,0,0,0,0,n;f,,0,f'
    echo '1,oracle,fixed,two,12,0,0,0,0,n;f,j,1,n'
    echo '1,oracle,fixed,two,13,0,0,0,0,n;f,,0,n'
    echo '1,oracle,fixed,two,14,0,0,0,0,n;f,,0,n'
    echo '1,oracle,fixed,two,14,1,1,1,0,f,f,1,f'
    echo '2,bayesian,reactive,two,21,0,0,0,0,e1;e2,e1,1,e1'
    echo '2,bayesian,reactive,two,22,0,0,0,0,e1;e2,e1,1,e2'
    echo '2,bayesian,reactive,two,23,0,0,0,0,e1;e2,e1,1,e2'
    echo '2,bayesian,reactive,two,24,0,0,0,0,e1;e2,e1,1,e2'
} >"$tmp/hand.csv"

L=(--layouts "$tmp/layouts")
expect 0 '"model":"blind".*"model":"sees-robot".*"lr_test"' fit "$tmp/hand.csv" "${L[@]}"
j=$out
jq_check() { jq -e "$@" <<<"$j" >/dev/null; }  # jq_check [--argjson NAME VALUE] FILTER
check "records 9" jq_check '.records == 9 and .choices == "'"$tmp/hand.csv"'"'
check "blind: 8 decisions, 1 skipped" jq_check '.models[0].decisions == 8 and .models[0].skipped == 1'
check "blind beta = ln 3" near "$(jq '.models[0].beta' <<<"$j")" 1.0986122886681098
check "blind beta se = 1/sqrt(3/4)" near "$(jq '.models[0].beta_se' <<<"$j")" 1.1547005383792515 1e-6
check "blind lambda fixed 0" jq_check '.models[0].lambda == 0 and .models[0].lambda_se == null and .models[0].lambda_bound == "fixed"'
check "blind ll" near "$(jq '.models[0].log_likelihood' <<<"$j")" "$(awk 'BEGIN { printf "%.17g", 3*log(0.75) + log(0.25) + 4*log(0.5) }')"
check "blind aic" near "$(jq '.models[0].aic' <<<"$j")" "$(awk 'BEGIN { printf "%.17g", 2 - 2*(3*log(0.75) + log(0.25) + 4*log(0.5)) }')" 1e-6
check "sees lambda = 1" near "$(jq '.models[1].lambda' <<<"$j")" 1
check "sees lambda se" near "$(jq '.models[1].lambda_se' <<<"$j")" "$(awk 'BEGIN { printf "%.17g", sqrt(8/3) / log(3) }')" 1e-6
check "sees interior" jq_check '.models[1].lambda_bound == "interior" and .models[1].beta_bound == "interior" and .models[1].converged'
check "lr statistic" near "$(jq '.lr_test.statistic' <<<"$j")" "$(awk 'BEGIN { printf "%.17g", 2*(log(0.25) + 3*log(0.75) - 4*log(0.5)) }')" 1e-6
check "lr p" near "$(jq '.lr_test.p_value' <<<"$j")" 0.15310 1e-4

expect 0 '"model":"blind"' fit "$tmp/hand.csv" "${L[@]}" --model blind
j=$out
check "--model blind: one model, no test" jq_check '(.models | length) == 1 and (has("lr_test") | not)'
expect 0 '"model":"sees-robot"' fit "$tmp/hand.csv" "${L[@]}" --model sees-robot
j=$out
check "--model sees-robot: one model" jq_check '(.models | length) == 1 and .models[0].model == "sees-robot"'

# lambda = inf: the visible e1 never chosen.
sed 's/^2,bayesian,reactive,two,21,0,0,0,0,e1;e2,e1,1,e1$/2,bayesian,reactive,two,21,0,0,0,0,e1;e2,e1,1,e2/' "$tmp/hand.csv" >"$tmp/inf.csv"
expect 0 '"lambda":"inf"' fit "$tmp/inf.csv" "${L[@]}" --model sees-robot
j=$out
check "lambda inf: no se, bound infinite" jq_check '.models[0].lambda_se == null and .models[0].lambda_bound == "infinite"'
check "lambda inf: ll at the limit" near "$(jq '.models[0].log_likelihood' <<<"$j")" "$(awk 'BEGIN { printf "%.17g", 3*log(0.75) + log(0.25) }')"

# stdin, and CRLF line ends.
stdin="$tmp/hand.csv"
expect 0 '"choices":"stdin"' fit - "${L[@]}"
sed 's/$/\r/' "$tmp/hand.csv" >"$tmp/crlf.csv"
stdin="$tmp/crlf.csv"
expect 0 '"records":9' fit - "${L[@]}"
stdin=/dev/null

# --by participant: JSON Lines, one per participant; CSV rows per model.
expect 0 '"participant":1' fit "$tmp/hand.csv" "${L[@]}" --by participant
check "--by: two lines" test "$(wc -l <<<"$out")" -eq 2
check "--by: participant 1's beta = ln 3" near "$(head -1 <<<"$out" | jq '.models[0].beta')" 1.0986122886681098
check "--by: participant 2 has only ties: beta not identified" \
    test "$(tail -1 <<<"$out" | jq -r '.models[0].beta_bound + "," + .models[1].beta_bound')" = "not identified,not identified"
expect 0 '^participant,model,decisions' fit "$tmp/hand.csv" "${L[@]}" --by participant --format csv
check "--by csv: header + 4 rows" test "$(wc -l <<<"$out")" -eq 5
check "--by csv: the lr test on the sees-robot rows" test "$(awk -F, '$2 == "sees-robot" && $14 != "" { n++ } END { print n }' <<<"$out")" = 2
expect 0 '^,blind,8,1,1.09861228866810' fit "$tmp/hand.csv" "${L[@]}" --format csv

# The default layouts are the paper stimuli.
{
    echo $header
    echo '0,oracle,fixed,candidate-012,5,0,0,4.708,7.384,s1;s2;s3;j1;j2,s1,1,s2'
    echo '0,oracle,fixed,candidate-012,5,1,9.9,8.718,1.481,s1;s3;j1;j2,,0,s1'
} >"$tmp/paper.csv"
expect 0 '"decisions":2' fit "$tmp/paper.csv"
expect 1 'hand.csv:2: column 4 \(layout\): "two" is not one of the layouts \(candidate-011, candidate-012, ' fit "$tmp/hand.csv"

# A layout is its file stem (docs/model.md §7.8): simulate --choices writes the
# stem, not the "name" inside the file, and fit finds the layout by it.
mkdir -p "$tmp/renamed"
sed 's/"name": "two"/"name": "a label, not the id"/' "$tmp/layouts/two.json" >"$tmp/renamed/stem-id.json"
expect 0 '"layout":"stem-id"' simulate "$tmp/renamed/stem-id.json" --robot fixed --seed 3 --choices "$tmp/stem.csv"
check "choices CSV: layout column is the file stem" test "$(tail -n +2 "$tmp/stem.csv" | cut -d, -f4 | sort -u)" = stem-id
expect 0 '"records":' fit "$tmp/stem.csv" --layouts "$tmp/renamed"

# Logs where the sees-robot fit used to stall (200 iterations, "converged":false,
# over a minute; docs/fitting.md "Convergence"): 196 blind participants alike,
# about 32,000 decisions. Seed 1's maximum is interior; seed 16's at lambda = 0,
# where the sees-robot fit is the blind fit to the last digit and the test's
# statistic is exactly 0.
for seed in 1 16; do
    expect 0 '' experiment --human boltzmann --beta-choice 2 --beta-choice-spread 0 --seed $seed \
        --choices "$tmp/stall$seed.csv" --out "$tmp/stall$seed-trials.csv"
    expect 0 '"converged":true.*"converged":true' fit "$tmp/stall$seed.csv"
    j=$out
    check "seed $seed: both converged in a few iterations" \
        jq_check '[.models[] | .converged and .iterations <= 12] | all'
    [[ $seed == 1 ]] && check "seed 1: lambda interior" jq_check '.models[1].lambda_bound == "interior"'
done
check "seed 16: lambda = 0 is the blind fit, statistic 0, p 1" \
    jq_check '.models[1].lambda_bound == "zero" and .models[1].beta == .models[0].beta and
              .models[1].beta_se == .models[0].beta_se and .models[1].log_likelihood == .models[0].log_likelihood and
              .lr_test.statistic == 0 and .lr_test.p_value == 1'

# Participant-clustered standard errors in the pooled fit (docs/fitting.md).
expect 0 '"beta_se_clustered":' fit "$tmp/hand.csv" "${L[@]}"
j=$out
check "pooled: participants 2, clustered se keys" \
    jq_check '[.models[] | .participants == 2 and has("beta_se_clustered") and has("lambda_se_clustered")] | all'
expect 0 ',beta_se_clustered,lambda_se_clustered$' fit "$tmp/hand.csv" "${L[@]}" --format csv

# --random-effects: the population model. The hand log's two participants
# show no spread (each has all the information on one parameter): the pooled fit.
expect 0 '"random_effects":true' fit "$tmp/hand.csv" "${L[@]}" --random-effects
j=$out
check "random effects: two models and the test" jq_check '(.models | length) == 2 and has("lr_test")'
check "random effects: spread 0 is the pooled fit" \
    jq_check '.models[0].beta_spread == 0 and .models[0].beta_spread_bound == "zero" and .models[0].beta_spread_se == null and
              (.models[0].beta_median - 1.0986122886681098 | fabs) < 1e-12 and .models[0].parameters == 2 and
              .models[1].parameters == 3 and .models[1].lambda == 1 and .models[0].quadrature_nodes == 16'
expect 0 '^model,participants,decisions,skipped,beta_median,' fit "$tmp/hand.csv" "${L[@]}" --random-effects --format csv
check "random effects csv: header + 2 rows" test "$(wc -l <<<"$out")" -eq 3
expect 2 'excludes' fit "$tmp/hand.csv" "${L[@]}" --random-effects --by participant
expect 2 '' fit "$tmp/hand.csv" "${L[@]}" --random-effects --quadrature-nodes 0

# Recovery from the paper design: 196 participants, median 1.3, spread 0.3.
expect 0 '' experiment --human boltzmann --beta-choice 1.3 --beta-choice-spread 0.3 \
    --choices "$tmp/population.csv" --out "$tmp/population-trials.csv"
expect 0 '"beta_spread_bound":"interior"' fit "$tmp/population.csv" --random-effects --model blind
j=$out
check "random effects: median within 10%, spread within 0.08, with standard errors" \
    jq_check '.models[0] | .converged and ((.beta_median / 1.3 - 1) | fabs) < 0.1 and ((.beta_spread - 0.3) | fabs) < 0.08 and
              .beta_median_se > 0 and .beta_spread_se > 0 and .participants == 196'

# The mixture of avoiders and racers: half the participants race the robot.
expect 0 '' experiment --avoiders 0.5 --choices "$tmp/mixture.csv" --out "$tmp/mixture-trials.csv"
realised=$(awk -F, 'NR > 1 && !seen[$1]++ {n++; if ($8 == "inf") a++} END {print a / n}' "$tmp/mixture-trials.csv")
expect 0 '"lr_test_mixture"' fit "$tmp/mixture.csv" --random-effects --model all
j=$out
check "mixture: three models, the fraction recovered (realised $realised) within 3 standard errors" \
    jq_check --argjson q "$realised" '(.models | length) == 3 and .lr_test.p_value < 1e-6 and .lr_test_mixture.p_value < 1e-6 and
              (.models[2] | .model == "mixture" and .converged and .avoiders_bound == "interior" and .lambda == "inf" and
               .lambda_bound == "fixed" and ((.avoiders - $q) | fabs) < 3 * .avoiders_se and .parameters == 3) and
              .models[0].avoiders == 0 and .models[1].avoiders == 1 and .models[2].aic < .models[1].aic'
expect 0 ',avoiders,avoiders_se,avoiders_bound$' fit "$tmp/mixture.csv" --random-effects --model mixture --format csv
check "mixture csv: header + 1 row" test "$(wc -l <<<"$out")" -eq 2
expect 2 'random-effects' fit "$tmp/mixture.csv" --model mixture
expect 2 'random-effects' fit "$tmp/mixture.csv" --model all

# Bad data: exit 1 with one line naming file, line and column.
expect 1 'cannot open' fit "$tmp/missing.csv"
expect 1 'cannot open' fit "$tmp"
: >"$tmp/empty.csv"
expect 1 'empty.csv: empty' fit "$tmp/empty.csv" "${L[@]}"
echo $header >"$tmp/header.csv"
expect 1 'header.csv: no decisions' fit "$tmp/header.csv" "${L[@]}"
{ cat "$tmp/hand.csv"; echo '3,c,fixed,two,1,0,0,0,0,n;q,,0,n'; } >"$tmp/badid.csv"
expect 1 'badid.csv:11: column 10 \(remaining\): task "q" is not in layout "two"' fit "$tmp/badid.csv" "${L[@]}"
{ cat "$tmp/hand.csv"; echo '3,c,fixed,two,1,0,zero,0,0,n;f,,0,n'; } >"$tmp/badt.csv"
expect 1 'badt.csv:11: column 7 \(t\): "zero" is not a number' fit "$tmp/badt.csv" "${L[@]}"
{ cat "$tmp/hand.csv"; echo '3,c,fixed,two,1,0,0,0,0,n;f,,0,e1'; } >"$tmp/badchosen.csv"
expect 1 'badchosen.csv:11: column 13 \(chosen\)' fit "$tmp/badchosen.csv" "${L[@]}"
{ cat "$tmp/hand.csv"; echo '3,c,fixed,two,1,0,0,0,0,"n;f,,0,n'; } >"$tmp/badquote.csv"
expect 1 'badquote.csv:11: column 10: a quoted field' fit "$tmp/badquote.csv" "${L[@]}"
expect 1 'not a directory' fit "$tmp/hand.csv" --layouts "$tmp/nowhere"

# Usage errors: exit 2.
expect 2 '' fit
expect 2 '' fit "$tmp/hand.csv" --model both2
expect 2 '' fit "$tmp/hand.csv" --by robot
expect 2 '' fit "$tmp/hand.csv" --format xml
expect 2 '' fit "$tmp/hand.csv" "$tmp/hand.csv"
expect 0 'sees-robot' fit --help

finish
