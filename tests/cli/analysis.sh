#!/usr/bin/env bash
# Tests of the reproduction's analysis (scripts/analysis/*.R, scripts/reproduce):
# a synthetic trials file with known effects gives the known estimates (the
# paper's contrasts, df, F tests, competition and error rates), the outputs
# are written, bad input fails clearly, the sweep runs, and the optimal
# makespans come from hrc allocate.
# Usage: bash analysis.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.analysis)
# Needs R with lme4, lmerTest, emmeans, ggplot2, jsonlite: scripts/setup installs them.
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
fixtures="$src/tests/fixtures/analysis"
analysis="$src/scripts/analysis"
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

# --- known effects are recovered -----------------------------------------------
timeout 120 Rscript "$fixtures/synthetic.R" trials.csv truth.json || fail "synthetic.R exited $?"
timeout 300 Rscript "$analysis/analyze.R" --trials trials.csv --out out --paper-stimuli no 2>err.txt ||
    { cat err.txt; fail "analyze.R on the synthetic trials exited $?"; }
if [[ -s out/summary.json ]]; then
    timeout 120 Rscript "$fixtures/check.R" out/summary.json truth.json >check.txt
    rc=$?
    grep FAIL check.txt
    ((rc == 0)) && ok "synthetic effects recovered ($(grep -c '^ok' check.txt) checks)" || fail "check.R: $(grep -c FAIL check.txt) checks failed"
else
    fail "no summary.json"
fi
[[ -s err.txt ]] && fail "analyze.R wrote to stderr: $(head -3 err.txt)"

for f in tables.md sessionInfo.txt; do
    [[ -s out/$f ]] || fail "no $f"
done
grep -q '^| fixed-reactive |' out/tables.md && grep -q '^| bayesian-oracle |' out/tables.md ||
    fail "tables.md lacks the contrast rows"
grep -q 'lmerTest' out/sessionInfo.txt || fail "sessionInfo.txt does not list lmerTest"
for f in completion_time robot_single error_rate; do
    [[ $(head -c 8 "out/$f.png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "$f.png is not a PNG"
done
ok "tables, figures, sessionInfo"

# --- deterministic: the same input gives the same summary ---------------------
timeout 300 Rscript "$analysis/analyze.R" --trials trials.csv --out again --paper-stimuli no 2>/dev/null
cmp -s out/summary.json again/summary.json && cmp -s out/tables.md again/tables.md ||
    fail "two runs of analyze.R differ"
ok "deterministic"

# --- bad input fails with a message ---------------------------------------------
sed '1s/completion_time/time/' trials.csv >badheader.csv
if timeout 120 Rscript "$analysis/analyze.R" --trials badheader.csv --out bad 2>err.txt; then
    fail "analyze.R accepted a wrong header"
else
    grep -q 'header' err.txt || fail "wrong header: message $(cat err.txt)"
fi
awk -F, 'NR == 1 || $3 != "oracle"' trials.csv | sed 's/,oracle,/,all,/' >alldesign.csv
if timeout 120 Rscript "$analysis/analyze.R" --trials alldesign.csv --out bad 2>err.txt; then
    fail "analyze.R accepted a non-paper design"
else
    grep -q 'condition' err.txt || fail "non-paper design: message $(cat err.txt)"
fi
timeout 60 Rscript "$analysis/analyze.R" --trials missing.csv --out bad 2>/dev/null && fail "analyze.R accepted a missing file"
ok "bad input rejected"

# --- the sweep's analysis and figure --------------------------------------------
{
    echo "parameter,value,default,trials"
    echo "bezier_b,0.35,yes,$tmp/trials.csv"
    echo "bezier_b,0.5,no,$tmp/trials.csv"
    echo "dt,0.05,yes,$tmp/trials.csv"
    echo "dt,0.1,no,$tmp/trials.csv"
} >manifest.csv
timeout 300 Rscript "$analysis/sweep.R" --manifest manifest.csv --out sweep 2>err.txt ||
    { cat err.txt; fail "sweep.R exited $?"; }
[[ $(grep -c ',completion_time,' sweep/sweep.csv 2>/dev/null) == 16 ]] || fail "sweep.csv: expected 16 completion-time rows"
grep -q '^bezier_b,0.35,TRUE,error_rate,mean,' sweep/sweep.csv || fail "sweep.csv: no error-rate row for the default"
[[ -s sweep/sweep.png ]] || fail "no sweep.png"
ok "sweep"

# --- optimal makespans from hrc allocate -----------------------------------------
timeout 60 Rscript "$analysis/optimal.R" "$hrc" "$src/data/layouts/examples" >optimal.csv || fail "optimal.R exited $?"
grep -qx 'grid,18' optimal.csv || fail "optimal.csv: grid should be 18 (README), got $(cat optimal.csv)"
[[ $(wc -l <optimal.csv) == 4 ]] || fail "optimal.csv: expected a header and 3 layouts"
ok "optimal makespans"

# --- contested.R replays experiment trials and agrees with their counts -----------
timeout 60 "$hrc" experiment --layouts "$src/data/layouts/examples" --participants 4 --seed 3 --out exp.csv 2>/dev/null ||
    fail "hrc experiment exited $?"
timeout 120 Rscript "$analysis/contested.R" "$hrc" "$src/data/layouts/examples" exp.csv 2 >contested.csv ||
    fail "contested.R exited $?"
head -1 contested.csv | grep -qx 'robot,trials,contested,won_by_robot,won_by_human' || fail "contested.csv header"
[[ $(awk -F, 'NR > 1 {t += $2} END {print t}' contested.csv) == 18 ]] || fail "contested.csv: expected 18 trials replayed"
awk -F, 'NR > 1 && $3 != $4 + $5 {bad = 1} END {exit bad}' contested.csv || fail "contested.csv: winners do not add up"
sed '2s/^\([^,]*,[^,]*,[^,]*,[^,]*,[^,]*\),[^,]*,/\1,1.5,/' exp.csv >exp-bad.csv
timeout 120 Rscript "$analysis/contested.R" "$hrc" "$src/data/layouts/examples" exp-bad.csv 2 >/dev/null 2>&1 &&
    fail "contested.R accepted a trial that hrc simulate does not replay"
ok "contested replay"

# --- scripts/reproduce rejects bad arguments before doing anything ----------------
"$src/scripts/reproduce" --participants 0 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --participants 0 should exit 2"
"$src/scripts/reproduce" --bogus 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --bogus should exit 2"
ok "reproduce arguments"

if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "all analysis tests passed"
