#!/usr/bin/env bash
# A study database of the release before the study store (tests/fixtures/study/,
# docs/study.md "Databases of an earlier hrc") through the CLI: `hrc study
# export` migrates it after a backup, says so on stderr, and writes exactly
# the files that release wrote of it; `hrc serve` migrates one when it starts
# and serves it; a database of a later version is refused with exit 1.
# Usage: bash study_migration.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.study_migration)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
source "$src/tests/cli/serve_lib.bash"
fixtures=$src/tests/fixtures/study

for study in choices keys; do
    cp "$fixtures/$study.sqlite" "$study.sqlite"
    "$hrc" study export --db "$study.sqlite" --out "$study" >out.txt 2>err.txt || fail "$study: export: $(cat err.txt)"
    grep -q "copied to $study.sqlite.v0.bak, migrating it to version 1" err.txt || fail "$study: no backup said: $(cat err.txt)"
    [[ -f $study.sqlite.v0.bak ]] || fail "$study: no backup"
    diff -r "$fixtures/$study-export" "$study" >diff.txt || fail "$study: the export differs: $(head -5 diff.txt)"
    "$hrc" study export --db "$study.sqlite" --out "$study-again" >/dev/null 2>err.txt || fail "$study: export again"
    [[ ! -s err.txt ]] || fail "$study: migrated again: $(cat err.txt)"
    diff -r "$fixtures/$study-export" "$study-again" >/dev/null || fail "$study: the second export differs"
done
ok "hrc study export of the release's databases: migrated after a backup, byte for byte the release's export"

cp "$fixtures/choices.sqlite" served.sqlite
start_server served.sqlite --condition bayesian --stimuli "$src/tests/fixtures/study-small"
grep -q "served.sqlite: migrated to version 1" server.err || fail "hrc serve did not say the migration: $(cat server.err)"
[[ $(curl -sS -X POST -d '{}' "$url/api/participants" | jq -r '.participant | length') == 32 ]] ||
    fail "the migrated study makes no participant"
stop_server
ok "hrc serve migrates the release's database and serves it"

cp "$fixtures/keys.sqlite" later.sqlite
python3 -c "import sqlite3; sqlite3.connect('later.sqlite').execute('PRAGMA user_version = 9')"
"$hrc" study export --db later.sqlite --out later >/dev/null 2>err.txt
rc=$?
[[ $rc == 1 ]] && grep -q "later.sqlite: the database is of version 9, made by a later hrc; this hrc reads versions 0 to 1" err.txt ||
    fail "a database of a later version: exit $rc, $(cat err.txt)"
ok "a database of a later version is refused"

if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "study migration tests passed"
