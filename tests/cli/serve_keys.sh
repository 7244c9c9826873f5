#!/usr/bin/env bash
# The keys study end to end (docs/study.md "The keys study", docs/study-analysis.md
# "A keys study"): `hrc serve --control keys --pilot` on small stimuli, 8
# participants at once steering through the whole study (hrc_study_client
# steer --complete), the export (every trial's trajectory replayed exactly by
# `hrc simulate --human trajectory`), and `scripts/reproduce --study` on it:
# H1/H2 for the three robots, the error rates beside hrc's simulated humans',
# the MAP goal's settling, and its figure.
# Usage: bash serve_keys.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.serve_keys)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
source "$src/tests/cli/serve_lib.bash"
stimuli=$src/tests/fixtures/study-small

# A keys server refuses the oracle, and a choices database.
if "$hrc" serve --db o.sqlite --port 0 --control keys --condition oracle >out.txt 2>err.txt; then
    fail "--control keys --condition oracle accepted"
fi
grep -q "oracle" err.txt || fail "--control keys --condition oracle: $(cat err.txt)"

start_server k.sqlite --control keys --pilot --stimuli "$stimuli"
"$client" steer "$url" --participants 8 --complete --speed 30 --rate 20 || fail "the steering run failed"
stop_server
"$hrc" study export --db k.sqlite --out exp >/dev/null || fail "export"
[[ $(awk -F, 'NR > 1 && $6 == 1' exp/participants.csv | wc -l) == 8 ]] || fail "not all 8 participants completed"
trials=$(($(wc -l <exp/trials.csv) - 1))
((trials == 8 * 27)) || fail "trials.csv has $trials rows, not 8 x 27"
[[ $(tail -n +2 exp/trials.csv | cut -d, -f3 | sort -u | tr '\n' ' ') == "bayesian fixed reactive " ]] ||
    fail "the keys study's robots are not fixed, reactive and bayesian"
[[ $(head -1 exp/trajectories.csv) == "participant,trial,layout,robot,seed,t,x,y" ]] || fail "trajectories.csv header"
ok "8 participants steered through the study"

# Every 9th trial, replayed from its samples, is its row (completion time to error rates).
col() { head -1 exp/trials.csv | tr ',' '\n' | grep -n -x "$1" | cut -d: -f1; }
checked=0
for row in $(seq 1 9 "$trials"); do
    line=$(awk -v r=$((row + 1)) 'NR == r' exp/trials.csv)
    participant=$(cut -d, -f1 <<<"$line")
    robot=$(cut -d, -f3 <<<"$line")
    layout=$(cut -d, -f4 <<<"$line")
    n=$(awk -F, -v r=$((row + 1)) -v p="$participant" 'NR > 1 && NR <= r && $1 == p' exp/trials.csv | wc -l)
    awk -F, -v p="$participant" -v n="$n" 'BEGIN {print "t,x,y"} $1 == p && $2 == n {print $6 "," $7 "," $8}' \
        exp/trajectories.csv >one.csv
    got=$("$hrc" simulate "$stimuli/$layout.json" --robot "$robot" --human trajectory --trajectory one.csv) ||
        { fail "replay of trial $n of participant $participant: exit $?"; continue; }
    for k in completion_time robot_single human_single contested replans error_rate error_rate_belief; do
        want=$(cut -d, -f"$(col $k)" <<<"$line")
        have=$(jq -r ".$k // \"\"" <<<"$got")
        [[ $have == "$want" ]] || fail "trial $n of participant $participant ($robot) replayed: $k $have, the study's $want"
    done
    checked=$((checked + 1))
done
((checked == trials / 9)) || fail "replayed $checked trials"
ok "$checked trials replayed exactly from trajectories.csv"

# The choices of people who steer (each next task reached), fitted as clicks are.
"$hrc" fit exp/choices.csv --layouts "$stimuli" >fit.json || fail "hrc fit on the keys study's choices.csv"
jq -e '.records > 8 * 27 and (.models[0].beta | . > 0)' fit.json >/dev/null || fail "hrc fit: $(head -c 300 fit.json)"
ok "hrc fit reads the steering participants' choices"

"$src/scripts/reproduce" --study exp --out analysis --hrc "$hrc" --layouts "$stimuli" >analysis.log 2>&1 ||
    { fail "scripts/reproduce --study on a keys study: $(tail -5 analysis.log)"; }
jq -e '(.h1.means | keys) == ["bayesian", "fixed", "reactive"] and (.h1.contrasts | length) == 3 and
       (.error_rates | length) == 3 and (.error_rates[0].trials == 72) and
       ([.settle[] | .movements > 0] | all) and .included == 8' analysis/keys.json >/dev/null ||
    fail "keys.json: $(head -c 600 analysis/keys.json)"
grep -q "H1, completion time" analysis/keys.md || fail "keys.md has no H1"
[[ -s analysis/keys.png ]] || fail "no keys.png"
ok "scripts/reproduce --study analyses the keys study"

if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "keys study test passed"
