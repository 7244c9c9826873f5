#!/usr/bin/env bash
# Tests of the study's H3/H4 analysis (scripts/analysis/study.R) and of
# scripts/reproduce --study: a synthetic study export with known effects
# (scripts/analysis/synthetic_study.R) gives them back within their 95% CIs and
# the survey contrasts are the hand-computed differences of cell means; a
# study without effects shows no adaptivity effect, and does once the
# participants who failed an attention check are let in; the excluded
# participants are exactly those who failed; bad exports fail with a message
# naming file and line; scripts/reproduce --study runs H1/H2 on the included
# participants' trials and H3/H4, and refuses to write docs/results.
# Usage: bash study_analysis.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.study_analysis)
# Needs R with lme4, lmerTest, emmeans, ggplot2, jsonlite: scripts/setup installs them.
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
analysis="$src/scripts/analysis"
check="$src/tests/fixtures/analysis/check_study.R"
failures=0
fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}
ok() { echo "ok: $*"; }

if ! command -v Rscript >/dev/null ||
    ! Rscript -e 'for (p in c("lme4", "lmerTest", "emmeans", "ggplot2", "jsonlite")) if (!requireNamespace(p, quietly = TRUE)) quit(status = 1)' 2>/dev/null; then
    echo "FAIL: R or one of the R packages lme4, lmerTest, emmeans, ggplot2, jsonlite is missing: run scripts/setup"
    exit 1
fi

study() { timeout 300 Rscript "$analysis/study.R" --study "$1" --out "$2" 2>"$tmp/err.txt"; }
checked() {  # OUT DIR WHAT
    timeout 60 Rscript "$check" "$1/study.json" "$2" >"$tmp/check.txt"
    local rc=$?
    grep FAIL "$tmp/check.txt"
    ((rc == 0)) && ok "$3 ($(grep -c '^ok' "$tmp/check.txt") checks)" || fail "$3: $(grep -c FAIL "$tmp/check.txt") checks failed"
}

# --- known effects are recovered; the excluded participants are excluded ------------
timeout 120 Rscript "$analysis/synthetic_study.R" --out effects || fail "synthetic_study.R exited $?"
study effects effects-out || { cat err.txt; fail "study.R on the synthetic study exited $?"; }
[[ -s effects-out/study.json ]] && checked effects-out effects "effects recovered" || fail "no study.json"
for f in study.md preferences.png survey.png; do
    [[ -s effects-out/$f ]] || fail "no $f"
done
for b in study-participants study-preferences study-rankings study-survey; do
    grep -qx "<!-- begin generated $b -->" effects-out/study.md && grep -qx "<!-- end generated $b -->" effects-out/study.md ||
        fail "study.md has no block $b"
done
grep -q '^| reactive-fixed | 0.72 +/- 0.058, t(2730) = 12.41, p < 0.001 | 0.7[0-9] +/- 0.0[0-9]*, t(1652) = ' effects-out/study.md ||
    fail "study.md: no survey contrast beside the paper's: $(grep '^| reactive-fixed' effects-out/study.md)"
grep -q '^| analysed (oracle / bayesian) | 196 | 120 (60 / 60) |' effects-out/study.md || fail "study.md: no participants row"
ok "study.md blocks, figures"

# --- no effects: no adaptivity effect, unless the failed participants are let in -------------
# The seed is one whose null tests are not significant (each would be in 1 of 20 seeds).
timeout 120 Rscript "$analysis/synthetic_study.R" --out null --null --seed 1 || fail "synthetic_study.R --null exited $?"
study null null-out || { cat err.txt; fail "study.R on the null study exited $?"; }
checked null-out null "no effects found in the null study"
cp -r null letin
awk -F, -v OFS=, 'NR > 1 && $6 == 1 {$4 = 1; $5 = 1} 1' null/participants.csv >letin/participants.csv
study letin letin-out || { cat err.txt; fail "study.R with the failed participants let in exited $?"; }
p=$(Rscript -e 'cat(jsonlite::fromJSON("letin-out/study.json")$survey$anova$adaptivity$p)')
n=$(Rscript -e 'cat(jsonlite::fromJSON("letin-out/study.json")$participants$included)')
[[ $n == 130 ]] && awk -v p="$p" 'BEGIN {exit !(p < 0.001)}' ||
    fail "with the 10 who failed a check let in, 130 should be analysed ($n) and adaptivity be significant (p = $p)"
ok "the exclusions are what keeps the null study null"
# An export of an hrc before the session's times (participants.csv's first 8 columns): the same analysis.
cp -r null older
cut -d, -f1-8 null/participants.csv >older/participants.csv
study older older-out || { cat err.txt; fail "study.R on an older export exited $?"; }
# (study.json names its folder: compared without it)
cmp -s <(jq -S 'del(.study)' null-out/study.json) <(jq -S 'del(.study)' older-out/study.json) ||
    fail "the older export's analysis differs from the current one's"
ok "an export without the session's times is read alike"

# --- bad exports fail with a message naming the file and line --------------------------
rejects() {  # FILE WORD WHAT: FILE (in bad/) changed by the caller; study.R must fail with WORD
    if study bad bad-out; then
        fail "study.R accepted $3"
    else
        grep -q -- "$2" err.txt || fail "$3: message $(cat err.txt)"
    fi
    rm -rf bad && cp -r null bad
}
rm -rf bad && cp -r null bad
sed -i '1s/chosen/picked/' bad/preferences.csv
rejects preferences.csv 'preferences.csv: header is not participant,condition,block,trial,robot,colour,chosen' "a wrong header"
awk -F, -v OFS=, 'NR >= 2 && NR <= 4 {$7 = 1} 1' null/preferences.csv >bad/preferences.csv
rejects preferences.csv 'preferences.csv: line 2: a question needs 3 rows' "a question with three chosen robots"
awk -F, -v OFS=, '!(NR > 1 && $1 == 0 && $3 == 5)' null/preferences.csv >bad/preferences.csv
rejects preferences.csv 'participant 0 completed but answered the preference question of blocks 1,2,3,4' "an included participant without block 5"
awk -F, -v OFS=, 'NR > 1 && $5 == "contribution" && $6 == 1 && !done {$7 = 0; done = 1} 1' null/survey.csv >bad/survey.csv
rejects survey.csv 'reversed must be 1 exactly for contribution 1 and perceptiveness 2' "a reversed item not marked"
awk -F, -v OFS=, 'NR == 2 {$8 = 8} 1' null/survey.csv >bad/survey.csv
rejects survey.csv "survey.csv: line 2: a Likert response must be 1..7, got response '8'" "a response of 8"
awk -F, -v OFS=, 'NR == 2 {$3 = ($2 == "oracle" ? "bayesian" : "oracle")} 1' null/survey.csv >bad/survey.csv
rejects survey.csv "line 2: robot must be fixed, reactive or the participant's condition" "the other condition's robot"
awk -F, -v OFS=, 'NR > 1 && $1 == 0 && $3 == "fixed" && $5 == "fluency" && $6 == 1 {$4 = ($4 == "red" ? "blue" : "red")} 1' null/survey.csv >bad/survey.csv
rejects survey.csv 'participant 0: robots and colours do not pair one to one' "a robot in two colours"
awk -F, -v OFS=, 'NR > 1 && $1 == 2 && $5 == "forced_choice" {$8 = 1} 1' null/survey.csv >bad/survey.csv
rejects survey.csv 'a forced-choice question needs 3 rows (one per robot) with exactly one response 1' "three robots most preferred"
sed -i '2s/^0,oracle,/999,oracle,/' bad/preferences.csv
rejects preferences.csv "preferences.csv: line 2: participant not in participants.csv, got participant '999'" "an unknown participant"
awk -F, -v OFS=, 'NR == 2 {$4 = "yes"} 1' null/participants.csv >bad/participants.csv
rejects participants.csv "attention_colours_ok must be 0, 1 or empty, got attention_colours_ok 'yes'" "an attention check not 0/1"
awk -F, -v OFS=, 'NR > 1 && $6 == 0 {$6 = 1} 1' null/participants.csv >bad/participants.csv
rejects participants.csv 'completed but answered the preference question of blocks 1,2' "an incomplete participant marked completed"
ok "bad exports rejected"

# --- scripts/reproduce --study: H1/H2 on the included participants' trials, and H3/H4 ----------
"$src/scripts/reproduce" --study effects 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --study without --out should exit 2"
"$src/scripts/reproduce" --study effects --out "$src/docs/results" 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --study --out docs/results should exit 2"
"$src/scripts/reproduce" --study effects --out x --participants 10 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --study with --participants should exit 2"
"$src/scripts/reproduce" --study effects --trials x.csv --out x 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --study with --trials should exit 2"
"$src/scripts/reproduce" --study nosuch --out x --hrc "$hrc" 2>/dev/null
[[ $? == 1 ]] || fail "reproduce --study nosuch should exit 1"
# The trials of all 132 participants (hrc experiment numbers and assigns them as synthetic_study.R does).
timeout 120 "$hrc" experiment --layouts "$src/data/layouts/examples" --participants 132 --seed 3 --out effects/trials.csv 2>/dev/null ||
    fail "hrc experiment exited $?"
awk -F, 'NR > 1 && $3 == "fixed" && $1 % 2 != ($2 == "bayesian") {bad = 1} END {exit bad}' effects/trials.csv ||
    fail "hrc experiment's participants are not even = oracle, odd = bayesian"
mkdir -p caller
(cd caller && timeout 600 "$src/scripts/reproduce" --hrc "$hrc" --study ../effects --layouts "$src/data/layouts/examples" --out res >"$tmp/out.txt" 2>&1) ||
    { tail -5 "$tmp/out.txt"; fail "reproduce --study exited with an error"; }
for f in study.json study.md summary.json tables.md run.md provenance.txt trials.csv; do
    [[ -s caller/res/$f ]] || fail "reproduce --study: no $f in the caller's res/"
done
[[ $(awk -F, 'NR > 1 {print $1}' caller/res/trials.csv | sort -u | wc -l) == 120 ]] &&
    awk -F, 'NR > 1 && $1 >= 120 {exit 1}' caller/res/trials.csv || fail "reproduce --study: trials.csv should hold participants 0..119 only"
grep -q '"participants": 120,' caller/res/summary.json || fail "reproduce --study: H1/H2 did not analyse 120 participants"
grep -q "run study: $tmp/effects " caller/res/provenance.txt || fail "reproduce --study: provenance does not name the study"
# Deterministic: the same export gives the same tables.
cmp -s caller/res/study.md effects-out/study.md || fail "reproduce --study: study.md differs from study.R's run on the same export"
ok "reproduce --study"

if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "all study analysis tests passed"
