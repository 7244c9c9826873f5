#!/usr/bin/env bash
# Tests of the reproduction's analysis (scripts/analysis/*.R, scripts/reproduce):
# a synthetic trials file with known effects gives the known estimates (the
# paper's contrasts, df, F tests, variance components, competition and error
# rates, who won the contested tasks), two runs are tabled beside the paper,
# the outputs are written, bad input fails clearly, fill_doc.R pastes only
# generated blocks, the sweep runs, the optimal makespans come from hrc
# allocate, and scripts/reproduce --trials analyses a real experiment with
# paths relative to the caller.
# Usage: bash analysis.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.analysis)
# Needs R with lme4, lmerTest, emmeans, ggplot2, jsonlite: scripts/setup installs them.
source "$(dirname "$0")/lib.bash" "$@"
cd "$tmp"
fixtures="$src/tests/fixtures/analysis"
analysis="$src/scripts/analysis"

if ! command -v Rscript >/dev/null ||
    ! Rscript -e 'for (p in c("lme4", "lmerTest", "emmeans", "ggplot2", "jsonlite")) if (!requireNamespace(p, quietly = TRUE)) quit(status = 1)' 2>/dev/null; then
    echo "FAIL: R or one of the R packages lme4, lmerTest, emmeans, ggplot2, jsonlite is missing: run scripts/setup"
    exit 1
fi

# --- known effects are recovered, for each of two runs side by side ----------------
timeout 120 Rscript "$fixtures/synthetic.R" trials.csv truth.json || fail "synthetic.R exited $?"
analyze() { timeout 600 Rscript "$analysis/analyze.R" --trials trials.csv --trials blind=trials.csv --paper-stimuli no "$@"; }
analyze --out out 2>err.txt || { cat err.txt; fail "analyze.R on the synthetic trials exited $?"; }
if [[ -s out/summary.json ]]; then
    for run in default blind; do
        timeout 120 Rscript "$fixtures/check.R" out/summary.json truth.json "$run" >check.txt
        rc=$?
        grep FAIL check.txt
        ((rc == 0)) && ok "synthetic effects recovered in run $run ($(grep -c '^ok' check.txt) checks)" ||
            fail "check.R $run: $(grep -c FAIL check.txt) checks failed"
    done
else
    fail "no summary.json"
fi
[[ -s err.txt ]] && fail "analyze.R wrote to stderr: $(head -3 err.txt)"

for f in tables.md sessionInfo.txt; do
    [[ -s out/$f ]] || fail "no $f"
done
grep -q '^| fixed-reactive | 0.52 +/- 0.029' out/tables.md && grep -q '^| bayesian-oracle |' out/tables.md ||
    fail "tables.md lacks the contrast rows beside the paper"
grep -q '^| contrast \[tasks\] | paper | default (trials file) | blind (trials file) |' out/tables.md ||
    fail "tables.md does not put the two runs beside the paper"
for b in design completion-time robot-tasks robot-tasks-raw means competition error-rate variance; do
    grep -qx "<!-- begin generated $b -->" out/tables.md && grep -qx "<!-- end generated $b -->" out/tables.md ||
        fail "tables.md has no block $b"
done
grep -q '^| oracle | 1.5% | [0-9.]*% ([0-9]* / [0-9]*; robot won [0-9]*, human [0-9]*, both [0-9]*)' out/tables.md ||
    fail "tables.md: no competition row with who won the contested tasks"
grep -q 'lmerTest' out/sessionInfo.txt || fail "sessionInfo.txt does not list lmerTest"
for f in completion_time robot_tasks error_rate; do
    [[ $(head -c 8 "out/$f.png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "$f.png is not a PNG"
done
ok "tables, figures, sessionInfo"

# --- deterministic: the same input gives the same summary ---------------------
analyze --out again 2>/dev/null
cmp -s out/summary.json again/summary.json && cmp -s out/tables.md again/tables.md ||
    fail "two runs of analyze.R differ"
ok "deterministic"

# --- bad input fails with a message ---------------------------------------------
rejects() {  # FILE WORD WHAT: analyze.R must fail on FILE with WORD in its message
    if timeout 120 Rscript "$analysis/analyze.R" --trials "$1" --out bad 2>err.txt; then
        fail "analyze.R accepted $3"
    else
        grep -q "$2" err.txt || fail "$3: message $(cat err.txt)"
    fi
}
sed '1s/completion_time/time/' trials.csv >badheader.csv
rejects badheader.csv 'header is not participant,condition,robot,layout,seed,beta_choice' "a wrong header"
# The header hrc experiment wrote before the uncontested counts: said so.
cut -d, -f1-5,9,11-13,16-18,20 trials.csv >oldheader.csv
head -1 oldheader.csv | grep -qx 'participant,condition,robot,layout,seed,completion_time,robot_single,human_single,both_single,contested,replans,error_rate,status' ||
    fail "oldheader.csv: the old header is $(head -1 oldheader.csv)"
rejects oldheader.csv 'rerun the experiment' "the previous header"
awk -F, 'NR == 1 || $3 != "oracle"' trials.csv | sed 's/,oracle,/,all,/' >alldesign.csv
rejects alldesign.csv 'condition' "a non-paper design"
awk -F, -v OFS=, 'NR == 2 {$16 = $16 + 1} 1' trials.csv >badcounts.csv
rejects badcounts.csv 'line 2: contested is not robot-won' "counts that do not add up"
rejects missing.csv 'no such file' "a missing file"
ok "bad input rejected"

# --- fill_doc.R pastes the generated blocks, and only them ------------------------
printf '%s\n' "# Page" "prose 1.23" "<!-- begin generated variance -->" "stale" "<!-- end generated variance -->" \
    "more prose" "<!-- begin generated design -->" "<!-- end generated design -->" "end" >doc.md
timeout 60 Rscript "$analysis/fill_doc.R" doc.md out/tables.md 2>/dev/null || fail "fill_doc.R exited $?"
awk '/^<!-- begin generated variance -->$/,/^<!-- end generated variance -->$/' out/tables.md >want.txt
awk '/^<!-- begin generated variance -->$/,/^<!-- end generated variance -->$/' doc.md >got.txt
cmp -s want.txt got.txt || fail "fill_doc.R: the variance block is not tables.md's"
grep -q stale doc.md && fail "fill_doc.R kept the stale block"
[[ $(sed -n '1,2p;/^more prose$/p;$p' doc.md | tr '\n' '|') == '# Page|prose 1.23|more prose|end|' ]] ||
    fail "fill_doc.R changed the prose: $(head -3 doc.md)"
printf '%s\n' "<!-- begin generated nosuch -->" "<!-- end generated nosuch -->" >doc2.md
cp doc2.md doc2.orig
if timeout 60 Rscript "$analysis/fill_doc.R" doc2.md out/tables.md 2>err.txt; then
    fail "fill_doc.R accepted a block no source has"
else
    grep -q 'nosuch' err.txt || fail "fill_doc.R: message $(cat err.txt)"
    cmp -s doc2.md doc2.orig || fail "fill_doc.R changed the page although it failed"
fi
ok "fill_doc"

# --- the sweep's analysis and figure --------------------------------------------
{
    echo "parameter,value,default,trials"
    echo "avoid_penalty,0,no,$tmp/trials.csv"
    echo "avoid_penalty,inf,yes,$tmp/trials.csv"
    echo "common_random_numbers,off,yes,$tmp/trials.csv"
    echo "common_random_numbers,on,no,$tmp/trials.csv"
} >manifest.csv
timeout 600 Rscript "$analysis/sweep.R" --manifest manifest.csv --out sweep 2>err.txt ||
    { cat err.txt; fail "sweep.R exited $?"; }
[[ $(grep -c ',completion_time,' sweep/sweep.csv 2>/dev/null) == 16 ]] || fail "sweep.csv: expected 16 completion-time rows"
[[ $(grep -c ',robot_uncontested,' sweep/sweep.csv 2>/dev/null) == 16 ]] || fail "sweep.csv: expected 16 robot_uncontested rows"
grep -q '^avoid_penalty,inf,TRUE,error_rate,mean,' sweep/sweep.csv || fail "sweep.csv: no error-rate row for the default"
grep -q '^| common_random_numbers | on | ' sweep/sweep.md && grep -q '^| avoid_penalty | inf (default) | ' sweep/sweep.md ||
    fail "sweep.md: no row per run in the manifest's order"
[[ -s sweep/sweep.png ]] || fail "no sweep.png"
ok "sweep"

# --- optimal makespans from hrc allocate -----------------------------------------
timeout 60 Rscript "$analysis/optimal.R" "$hrc" "$src/data/layouts/examples" >optimal.csv || fail "optimal.R exited $?"
grep -qx 'grid,18' optimal.csv || fail "optimal.csv: grid should be 18 (README), got $(cat optimal.csv)"
[[ $(wc -l <optimal.csv) == 4 ]] || fail "optimal.csv: expected a header and 3 layouts"
ok "optimal makespans"

# --- scripts/reproduce rejects bad arguments before doing anything ----------------
"$src/scripts/reproduce" --participants 0 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --participants 0 should exit 2"
"$src/scripts/reproduce" --bogus 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --bogus should exit 2"
"$src/scripts/reproduce" --trials trials.csv 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --trials without --out should exit 2"
"$src/scripts/reproduce" --trials trials.csv --out x --seed 3 2>/dev/null
[[ $? == 2 ]] || fail "reproduce --trials with --seed should exit 2"
mkdir -p caller/empty
(cd caller && "$src/scripts/reproduce" --trials missing.csv --out o 2>"$tmp/err.txt")
[[ $? == 1 ]] && grep -qF "$tmp/caller/missing.csv: no such file" err.txt ||
    fail "reproduce --trials missing.csv: not resolved against the caller's directory: $(cat err.txt)"
(cd caller && "$src/scripts/reproduce" --hrc "$hrc" --trials ../trials.csv --layouts empty --out o 2>"$tmp/err.txt")
[[ $? == 1 ]] && grep -qF "no layouts (*.json) in $tmp/caller/empty" err.txt ||
    fail "reproduce --layouts empty: not resolved against the caller's directory: $(cat err.txt)"
ok "reproduce arguments"

# --- scripts/reproduce --trials analyses a real experiment, paths relative to the caller ---
(cd caller && timeout 120 "$hrc" experiment --layouts "$src/data/layouts/examples" --participants 8 --seed 3 --out exp.csv 2>/dev/null) ||
    fail "hrc experiment exited $?"
(cd caller && timeout 600 "$src/scripts/reproduce" --hrc "$hrc" --trials exp.csv --layouts "$(realpath --relative-to="$tmp/caller" "$src")/data/layouts/examples" \
    --out res >"$tmp/out.txt" 2>&1) || { tail -5 "$tmp/out.txt"; fail "reproduce --trials exited with an error"; }
[[ -s caller/res/summary.json && -s caller/res/tables.md && -s caller/res/run.md ]] ||
    fail "reproduce --trials: no summary.json, tables.md, run.md in the caller's res/"
grep -q '^| fixed-reactive | 0.52 +/- 0.029, t(388) = 17.78, p < 0.001 | [-0-9.]* +/- ' caller/res/tables.md ||
    fail "reproduce --trials: tables.md has no analysed contrast"
grep -q '"trials_file": "'"$tmp"'/caller/exp.csv"' caller/res/summary.json || fail "reproduce --trials: summary.json does not name the trials file"
ok "reproduce --trials"

if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "all analysis tests passed"
