#!/usr/bin/env bash
# CLI tests of where hrc finds the shipped paper stimuli without --layouts
# (hrc experiment, hrc fit): the binary in its build tree reads the source
# tree's data/layouts/paper; a copy outside the build tree (as installed:
# PREFIX/bin/hrc) reads PREFIX/share/hrc/layouts/paper, never the source
# tree, and without it fails with one line naming where it looked.
# Usage: bash stimuli.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.stimuli)
source "$(dirname "$0")/lib.bash" "$@"
cd "$tmp"
paper="$src/data/layouts/paper"
run_timeout=120

# The build tree's binary: the source tree's stimuli, the same run as --layouts names them.
expect 0 '^participant,' experiment --participants 1 --jobs 2
default=$out
expect 0 '^participant,' experiment --participants 1 --jobs 2 --layouts "$paper"
check "the build tree's binary runs the source tree's stimuli by default" test "$default" == "$out"

# A copy in a prefix without share/hrc: a clear failure, not the source tree's stimuli.
mkdir -p prefix/bin
cp "$hrc" prefix/bin/hrc
built=$hrc
hrc=$tmp/prefix/bin/hrc
expect 1 "^hrc: experiment: no --layouts given.*\($tmp/prefix/share/hrc/layouts/paper\); pass --layouts DIR" \
    experiment --participants 1
check "no source-tree path in the message" bash -c "! grep -qF -- '$src/data' <<<\"\$1\"" _ "$err"
expect 0 '^participant,' experiment --participants 1 --jobs 2 --layouts "$paper"
check "--layouts still works in the prefix" test "$out" == "$default"
# hrc fit looks in the same places.
"$built" experiment --participants 1 --jobs 2 --out trials.csv --choices choices.csv 2>/dev/null ||
    fail "experiment --choices exited $?"
expect 1 "^hrc: fit: no --layouts given.*prefix/share/hrc/layouts/paper" fit choices.csv

# Installed: PREFIX/share/hrc/layouts/paper is found, through a symlink to the binary too.
mkdir -p prefix/share/hrc/layouts
cp -r "$paper" prefix/share/hrc/layouts/paper
expect 0 '^participant,' experiment --participants 1 --jobs 2
check "the prefix's stimuli give the source tree's run" test "$out" == "$default"
fit_default=$("$built" fit choices.csv --layouts "$paper")
expect 0 '"model":"blind"' fit choices.csv
check "fit with the prefix's stimuli" test "$out" == "$fit_default"
ln -s "$tmp/prefix/bin/hrc" link
hrc=$tmp/link
expect 0 '^participant,' experiment --participants 1 --jobs 2
check "a symlink to the installed binary finds its prefix's stimuli" test "$out" == "$default"

# The prefix's stimuli are the ones read: one layout fewer, one layout's trials fewer.
hrc=$tmp/prefix/bin/hrc
rm prefix/share/hrc/layouts/paper/candidate-011.json
expect 0 '^participant,' experiment --participants 1 --jobs 2
check "the prefix's (changed) stimuli are read" test "$(grep -c candidate-011 <<<"$out")" -eq 0 -a \
    "$(wc -l <<<"$out")" -eq "$(($(wc -l <<<"$default") - 3))"

finish
