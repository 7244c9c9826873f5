#!/usr/bin/env bash
# CLI tests of `hrc layouts generate`, `hrc layouts select` and `hrc layouts
# svg`: generation byte-identical to a committed fixture and independent of
# --count, a small selection byte-identical at any --jobs, the shipped paper
# stimuli consistent with their selection.json (and not stale), clear errors.
# Usage: bash layouts.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.layouts)
source "$(dirname "$0")/lib.bash" "$@"
cd "$tmp"

# --- generate: the committed fixture, byte for byte --------------------------
fixture="$src/tests/fixtures/layouts-generated"
timeout 60 "$hrc" layouts generate --count 3 --seed 42 --tasks 4,5 --single 1,2 --size 8 --min-separation 1.5 \
    --prefix fixture --out fixture >/dev/null || fail "generate (fixture) exited $?"
diff -r "$fixture" fixture >/dev/null || fail "generate: output differs from tests/fixtures/layouts-generated"
ok "generate matches the fixture"

# The same seed gives the same files; layout k does not depend on --count.
timeout 60 "$hrc" layouts generate --count 6 --seed 1 --out six >/dev/null || fail "generate --count 6 exited $?"
timeout 60 "$hrc" layouts generate --count 6 --seed 1 --out six-again >/dev/null || fail "generate again"
timeout 60 "$hrc" layouts generate --count 2 --seed 1 --out two >/dev/null || fail "generate --count 2"
diff -r six six-again >/dev/null || fail "generate: two runs with one seed differ"
for f in candidate-001.json candidate-002.json; do
    cmp -s "six/$f" "two/$f" || fail "generate: $f depends on --count"
done
[[ $(ls six/*.json | wc -l) -eq 7 ]] || fail "generate --count 6: expected 6 layouts + generation.json"
grep -q '"seed": 1,' six/generation.json || fail "generation.json has no seed"
"$hrc" layouts check six/candidate-*.json >/dev/null || fail "generated layouts fail hrc layouts check"
timeout 60 "$hrc" layouts generate --count 1 --seed 2 --out other >/dev/null
cmp -s six/candidate-001.json other/candidate-001.json && fail "generate: seeds 1 and 2 give the same layout"
ok "generate is deterministic"

expect_error 1 "already holds .*add --force" layouts generate --count 2 --seed 1 --out six
timeout 60 "$hrc" layouts generate --count 1 --seed 9 --out one >one.txt || fail "generate --count 1 exited $?"
grep -q "^wrote 1 layout to one " one.txt || fail "generate --count 1: $(cat one.txt)"
timeout 60 "$hrc" layouts generate --count 1 --seed 9 --out one --force >/dev/null || fail "generate --force exited $?"
cmp -s one/candidate-001.json other/candidate-001.json && fail "generate: seeds 2 and 9 give the same layout"
expect_error 2 "" layouts generate --count 2 --seed -1 --out neg
expect_error 2 "" layouts generate --count 2.5 --seed 1 --out frac
expect_error 1 "cannot place .*--min-separation" layouts generate --count 2 --seed 1 --min-separation 20 --out far
[[ -e far/candidate-001.json ]] && fail "generate wrote files before failing"
expect_error 2 "single-task count 7" layouts generate --count 2 --seed 1 --single 7 --out bad
expect_error 2 "prefix" layouts generate --count 2 --seed 1 --prefix a/b --out bad
expect_error 2 "" layouts generate --count 2 --seed 1 --tasks 5,x --out bad
expect_error 2 "" layouts generate --count 0 --seed 3 --out bad
expect_error 2 "" layouts generate --seed 3 --out bad
ok "generate errors"

# --- select: byte-identical at any --jobs ------------------------------------
# Seed 1's six candidates have two ratios above 1.5 and one below 0.8 (as the
# simulator is now; the checks below hold whatever the numbers).
sel=(layouts select --candidates six --high 1.5 --low 0.8 --keep-high 1 --keep-low 1)
timeout 120 "$hrc" "${sel[@]}" --out sel1 --jobs 1 >sel1.txt 2>sel1.err || fail "select --jobs 1 exited $?: $(cat sel1.err)"
timeout 120 "$hrc" "${sel[@]}" --out sel2 --jobs 2 --progress >sel2.txt 2>sel2.err || fail "select --jobs 2 exited $?"
timeout 120 "$hrc" "${sel[@]}" --out sel5 --jobs 5 >/dev/null 2>&1 || fail "select --jobs 5 exited $?"
diff -r sel1 sel2 >/dev/null || fail "select: --jobs 1 and --jobs 2 differ"
diff -r sel1 sel5 >/dev/null || fail "select: --jobs 1 and --jobs 5 differ"
diff <(sed 's/sel1/OUT/' sel1.txt) <(sed 's/sel2/OUT/' sel2.txt) >/dev/null ||
    fail "select: stdout differs between --jobs 1 and 2"
grep -q "6/6 candidates" sel2.err || fail "select --progress: no progress on stderr: $(cat sel2.err)"
grep -q "candidates, " sel1.err && fail "select: progress on stderr that is not a terminal"
s=sel1/selection.json
grep -q '"generator": "hrc layouts generate"' $s || fail "selection.json lacks the generation record"
[[ $(grep -c '"layout": "candidate-' $s) -ge 6 ]] || fail "selection.json does not list every candidate"
# Every selected layout is copied unchanged, and nothing else is.
selected=$(sed -n '/"selected": \[/,/^  \]/p' $s | sed -nE 's/^      "layout": "([^"]*)".*/\1/p')
n_selected=$(wc -w <<<"$selected")
((n_selected >= 1 && n_selected <= 2)) || fail "select: $n_selected layouts kept, expected 1 or 2"
for name in $selected; do
    cmp -s "six/$name.json" "sel1/$name.json" || fail "select: $name.json is not a copy of the candidate"
done
[[ $(ls sel1/*.json | wc -l) -eq $((n_selected + 1)) ]] || fail "select: the output has files that were not selected"
grep -Eq "^kept [0-9]+ of [0-9]+ candidates with ratio > 1.5" sel1.txt || fail "select: no summary: $(cat sel1.txt)"
# Probabilities over each tree's leaves sum to 1.
sed -nE 's/.*"probability_sum": ([-0-9.eE+]+).*/\1/p' $s | awk '{ d = $1 - 1; if (d > 1e-9 || d < -1e-9) bad = 1 } END { exit bad }' ||
    fail "selection.json: a probability_sum is not 1"
ok "select is byte-identical at any --jobs"

expect_error 1 "not a directory" layouts select --candidates nonexistent --out x
mkdir empty && expect_error 1 "no candidate" layouts select --candidates empty --out x
expect_error 1 "already holds" layouts select --candidates six --out sel1
expect_error 2 "low .* must not be above high" layouts select --candidates six --out x --low 2 --high 1
expect_error 2 "" layouts select --candidates six --out six
printf '{"human":[0,0]}\n' >empty/broken.json
expect_error 1 "broken.json" layouts select --candidates empty --out x
expect_error 2 "" layouts select --candidates six --out x --jobs 0
ok "select errors"

# --- svg -----------------------------------------------------------------------
timeout 60 "$hrc" layouts svg six/candidate-001.json six/candidate-002.json --out pics >/dev/null || fail "svg exited $?"
for f in pics/candidate-001.svg pics/candidate-002.svg; do
    head -c 40 "$f" | grep -q '^<svg xmlns="http://www.w3.org/2000/svg"' || fail "$f is not an SVG"
    grep -q '</svg>' "$f" || fail "$f is not complete"
done
expect_error 1 "nonexistent.json" layouts svg nonexistent.json --out pics
expect_error 1 "pics/candidate-001.svg: exists; add --force" layouts svg six/candidate-001.json --out pics
timeout 60 "$hrc" layouts svg six/candidate-001.json --out pics --force >/dev/null || fail "svg --force exited $?"
ok "svg"

# --- the shipped paper stimuli -------------------------------------------------
paper="$src/data/layouts/paper"
if [[ -d $paper ]]; then
    ps="$paper/selection.json"
    [[ -f $ps ]] || fail "data/layouts/paper has no selection.json"
    "$hrc" layouts check $(ls "$paper"/*.json | grep -v '/selection.json$') >/dev/null || fail "a shipped stimulus is invalid"
    names=$(sed -n '/"selected": \[/,/^  \]/p' "$ps" | sed -nE 's/^      "layout": "([^"]*)".*/\1/p')
    [[ $(wc -w <<<"$names") -eq 15 ]] || fail "selection.json selects $(wc -w <<<"$names") layouts, not 15"
    [[ $(sed -n '/"selected": \[/,/^  \]/p' "$ps" | grep -c '"group": "high"') -eq 9 ]] || fail "not 9 high layouts"
    [[ $(sed -n '/"selected": \[/,/^  \]/p' "$ps" | grep -c '"group": "low"') -eq 6 ]] || fail "not 6 low layouts"
    [[ $(ls "$paper"/*.json | wc -l) -eq 16 ]] || fail "data/layouts/paper: expected 15 layouts + selection.json"
    for name in $names; do [[ -f $paper/$name.json ]] || fail "selected $name is not shipped"; done
    grep -q '"seed": 2016' "$ps" && grep -q '"count": 104' "$ps" || fail "selection.json: not seed 2016, 104 candidates"
    # Not stale: the 15 re-evaluated now give the numbers selection.json has
    # for them (to 1e-9: the simulator has not changed since they were chosen).
    mkdir shipped && cp "$paper"/*.json shipped/ && rm shipped/selection.json
    timeout 300 "$hrc" layouts select --candidates shipped --out again >/dev/null 2>&1 || fail "select on the shipped stimuli"
    extract() {  # FILE: "name robot field value" lines of the candidates
        sed -n '/^  "candidates": \[/,$p' "$1" | awk '
            /^      "layout":/ { gsub(/[",]/, "", $2); name = $2 }
            /^      "(reactive|bayesian)":/ { gsub(/[":]/, "", $1); robot = $1 }
            /^        "(expected_time|rank|leaves)":/ { gsub(/[":,]/, ""); print name, robot, $1, $2 }
            /^      "ratio":/ { gsub(/[",]/, ""); print name, "-", "ratio", $2 }'
    }
    extract "$ps" | sort >shipped.txt
    extract again/selection.json | sort >now.txt
    [[ $(wc -l <now.txt) -eq 105 ]] || fail "re-evaluation: $(wc -l <now.txt) values, expected 15 x 7"
    join -j1 <(awk '{ print $1 "/" $2 "/" $3, $4 }' now.txt) <(awk '{ print $1 "/" $2 "/" $3, $4 }' shipped.txt) |
        awk '{ d = $2 - $3; if (d > 1e-9 || d < -1e-9) { print "  " $1 ": now " $2 ", shipped " $3; bad = 1 } n++ }
             END { if (n != 105) { print "  only " n " values matched"; bad = 1 } exit bad }' >stale.txt ||
        fail "data/layouts/paper/selection.json is stale (rerun the commands of docs/layouts.md):"$'\n'"$(cat stale.txt)"
    ok "the shipped stimuli"
else
    fail "data/layouts/paper does not exist"
fi

finish
