#!/usr/bin/env bash
# CLI tests of the simulated people (docs/model.md §3, §7, §8): the choices
# `hrc experiment --choices` writes, fitted back by `hrc fit` to the
# parameters that made them; participants who differ; common random numbers;
# the paper's uncontested counts.
# Usage: bash humans.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.humans)
source "$(dirname "$0")/lib.bash" "$@"
cd "$tmp"
layouts="$src/data/layouts/paper"
# column NAME FILE: the 1-based index of a CSV header's column
column() { head -1 "$2" | tr ',' '\n' | grep -n -x "$1" | cut -d: -f1; }

# --- choices written, fitted back ----------------------------------------------
# Participants alike (spread 0): the pooled fit must find the simulated beta.
timeout 120 "$hrc" experiment --layouts "$layouts" --participants 60 --seed 3 --beta-choice 1.05 --beta-choice-spread 0 \
    --out trials.csv --choices choices.csv 2>/dev/null || fail "experiment --choices exited $?"
[[ $(head -1 choices.csv) == "participant,condition,robot,layout,seed,decision,t,human_x,human_y,remaining,robot_target,robot_target_visible,chosen" ]] ||
    fail "choices header is $(head -1 choices.csv)"
# Every trial has decisions, under the same keys and seeds, and its first at t = 0 with nothing visible yet.
trial_keys=$(tail -n +2 trials.csv | cut -d, -f1-5 | sort -u)
choice_keys=$(tail -n +2 choices.csv | cut -d, -f1-5 | sort -u)
[[ $trial_keys == "$choice_keys" ]] || fail "the choices' trials are not the trials file's"
awk -F, 'NR > 1 && $6 == 0 && ($7 != 0 || $12 != 0) {bad++} END {exit bad > 0}' choices.csv ||
    fail "a first decision is not at t = 0 with the robot's target invisible"
fit=$(timeout 60 "$hrc" fit choices.csv --layouts "$layouts" --model both) || fail "fit exited $?"
jq -e '.models[] | select(.model == "sees-robot") | .lambda == "inf" and ((.beta - 1.05) | fabs) < 3 * .beta_se' \
    <<<"$fit" >/dev/null || fail "sees-robot fit of sees-robot choices: $fit"
jq -e '.lr_test.p_value < 1e-6' <<<"$fit" >/dev/null || fail "the LR test does not prefer sees-robot: $fit"
# The blind human's choices: the fitted penalty is no longer infinite and the blind beta is recovered.
timeout 120 "$hrc" experiment --layouts "$layouts" --participants 60 --seed 3 --beta-choice 1.05 --beta-choice-spread 0 \
    --human boltzmann --out blind.csv --choices blind_choices.csv 2>/dev/null || fail "blind experiment exited $?"
fit=$(timeout 60 "$hrc" fit blind_choices.csv --layouts "$layouts" --model both) || fail "fit exited $?"
jq -e '.models[] | select(.model == "blind") | ((.beta - 1.05) | fabs) < 3 * .beta_se' <<<"$fit" >/dev/null ||
    fail "blind fit of blind choices: $fit"
jq -e '.models[] | select(.model == "sees-robot") | .lambda != "inf"' <<<"$fit" >/dev/null ||
    fail "sees-robot fit of blind choices has an infinite penalty: $fit"
ok "choices and fit"

# hrc simulate --choices: the same records for one trial.
row=$(awk -F, 'NR == 2' trials.csv)
IFS=, read -r _ _ robot layout seed beta b _ <<<"$row"
timeout 20 "$hrc" simulate "$layouts/$layout.json" --robot "$robot" --seed "$seed" --beta-choice "$beta" \
    --bezier-b "$b" --choices one.csv >/dev/null || fail "simulate --choices exited $?"
expected=$(awk -F, -v l="$layout" -v r="$robot" -v s="$seed" 'NR > 1 && $3 == r && $4 == l && $5 == s' choices.csv |
    cut -d, -f3- | head -50)
got=$(tail -n +2 one.csv | cut -d, -f3-)
[[ -n $got && $got == "$expected" ]] || fail "simulate --choices differs from the experiment's:"$'\n'"$got"$'\n'"vs"$'\n'"$expected"
ok "simulate --choices"

# --choices and --resume do not mix (the kept rows' decisions are not known).
if timeout 20 "$hrc" experiment --layouts "$layouts" --participants 2 --out trials.csv --resume \
    --choices again.csv 2>err.txt; then
    fail "--choices --resume accepted"
fi
grep -q -- "--choices" err.txt || fail "--choices --resume: $(cat err.txt)"
ok "choices and resume"

# --- participants who differ -----------------------------------------------------
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 40 --seed 5 >spread.csv 2>/dev/null ||
    fail "experiment exited $?"
cb=$(column beta_choice spread.csv)
cbb=$(column bezier_b spread.csv)
# One beta per participant, kept for all its trials; participants differ; b alike (spread 0).
per=$(tail -n +2 spread.csv | cut -d, -f1,"$cb" | sort -u | wc -l)
((per == 40)) || fail "expected 40 (participant, beta_choice) pairs, got $per"
[[ $(tail -n +2 spread.csv | cut -d, -f"$cbb" | sort -u) == 0.35 ]] || fail "bezier_b varies with spread 0"
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 4 --seed 5 --beta-choice-spread 0 >alike.csv 2>/dev/null
# Alike: every participant has the default median (docs/model.md §8.4).
[[ $(tail -n +2 alike.csv | cut -d, -f"$cb" | sort -u) == 1.35 ]] || fail "--beta-choice-spread 0: beta_choice varies, or is not the median 1.35"
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 4 --seed 5 --bezier-b-spread 0.3 >bspread.csv 2>/dev/null
(($(tail -n +2 bspread.csv | cut -d, -f1,"$cbb" | sort -u | wc -l) == 4)) || fail "--bezier-b-spread 0.3: b not per participant"
# Turning the b spread on keeps every participant's beta.
[[ $(tail -n +2 bspread.csv | cut -d, -f1,"$cb" | sort -u) == $(awk -F, 'NR > 1 && $1 < 4' spread.csv | cut -d, -f1,"$cb" | sort -u) ]] ||
    fail "--bezier-b-spread changed the beta draws"
# A participant's row replays with hrc simulate, its beta and b given.
IFS=, read -r _ _ robot layout seed beta b <<<"$(awk -F, 'NR == 5' spread.csv | cut -d, -f1-7)"
want=$(awk -F, 'NR == 5' spread.csv | cut -d, -f"$(column completion_time spread.csv)")
got=$(timeout 20 "$hrc" simulate "$layouts/$layout.json" --robot "$robot" --seed "$seed" --beta-choice "$beta" \
    --bezier-b "$b" | jq -r '.completion_time')
[[ $got == "$want" ]] || fail "replay of row 5: completion_time $got, the CSV has $want"
if timeout 20 "$hrc" experiment --layouts "$layouts" --participants 2 --beta-choice-spread -1 >/dev/null 2>err.txt; then
    fail "--beta-choice-spread -1 accepted"
fi
ok "participants"

# --- avoiders and racers (docs/model.md §8.4) ------------------------------------
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 40 --seed 5 --avoiders 0.5 --out mix.csv \
    2>/dev/null || fail "experiment --avoiders 0.5 exited $?"
ca=$(column avoid_penalty mix.csv)
[[ $(tail -n +2 spread.csv | cut -d, -f"$ca" | sort -u) == inf ]] || fail "without --avoiders, a participant does not avoid"
# One penalty per participant, +inf or 0, both kinds present; beta as without the option.
(($(tail -n +2 mix.csv | cut -d, -f1,"$ca" | sort -u | wc -l) == 40)) || fail "--avoiders: the penalty is not per participant"
[[ $(tail -n +2 mix.csv | cut -d, -f"$ca" | sort -u | tr '\n' ' ') == "0 inf " ]] || fail "--avoiders 0.5: penalties are not 0 and inf"
[[ $(tail -n +2 mix.csv | cut -d, -f1,"$cb") == $(tail -n +2 spread.csv | cut -d, -f1,"$cb") ]] || fail "--avoiders changed the beta draws"
jq -e '.settings.participant_spread.avoiders == 0.5' mix.csv.meta.json >/dev/null || fail "the settings lack avoiders 0.5"
# A racer's row replays with hrc simulate --avoid-penalty 0.
row=$(awk -F, -v c="$ca" 'NR > 1 && $c == "0" && $3 == "reactive"' mix.csv | head -1)
IFS=, read -r _ _ robot layout seed beta b penalty <<<"$(cut -d, -f1-8 <<<"$row")"
want=$(cut -d, -f"$(column completion_time mix.csv)" <<<"$row")
got=$(timeout 20 "$hrc" simulate "$layouts/$layout.json" --robot "$robot" --seed "$seed" --beta-choice "$beta" \
    --bezier-b "$b" --avoid-penalty "$penalty" | jq -r '.completion_time')
[[ $got == "$want" ]] || fail "replay of a racer's row: completion_time $got, the CSV has $want"
for bad in 1.5 -0.1; do
    if timeout 20 "$hrc" experiment --layouts "$layouts" --participants 2 --avoiders $bad >/dev/null 2>err.txt; then
        fail "--avoiders $bad accepted"
    fi
    grep -q -- "--avoiders" err.txt || fail "--avoiders $bad: $(cat err.txt)"
done
if timeout 20 "$hrc" experiment --layouts "$layouts" --participants 2 --human boltzmann --avoiders 0.5 >/dev/null 2>err.txt; then
    fail "--avoiders with the blind human accepted"
fi
grep -q -- "--avoiders 0.5: only the sees-robot and steering humans" err.txt || fail "--avoiders, blind human: $(cat err.txt)"
ok "avoiders and racers"

# --- common random numbers --------------------------------------------------------
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 4 --design all --common-random-numbers \
    >crn.csv 2>/dev/null || fail "experiment --common-random-numbers exited $?"
# One seed per (participant, layout), whatever the robot.
[[ $(tail -n +2 crn.csv | cut -d, -f1,4,5 | sort -u | wc -l) == $((4 * 15)) ]] || fail "CRN: seeds differ between robots"
timeout 60 "$hrc" experiment --layouts "$layouts" --participants 4 --design all >own.csv 2>/dev/null
[[ $(tail -n +2 own.csv | cut -d, -f1,4,5 | sort -u | wc -l) == $((4 * 15 * 4)) ]] || fail "without CRN: seeds shared"
ok "common random numbers"

# --- counts -------------------------------------------------------------------------
# The paper's counts: uncontested = single - contested by that agent; contested covers both kinds and ties.
awk -F, -v rs="$(column robot_single spread.csv)" -v hs="$(column human_single spread.csv)" \
    -v bs="$(column both_single spread.csv)" -v ru="$(column robot_uncontested spread.csv)" \
    -v hu="$(column human_uncontested spread.csv)" -v c="$(column contested spread.csv)" \
    -v st="$(column single_tasks spread.csv)" '
    NR > 1 { if ($ru > $rs || $hu > $hs || ($rs - $ru) + ($hs - $hu) + $bs != $c || $rs + $hs + $bs != $st) bad++ }
    END { exit bad > 0 }' spread.csv || fail "counts do not add up"
ok "counts"

finish
