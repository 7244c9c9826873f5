#!/usr/bin/env bash
# CLI tests of the trace format (`hrc simulate --trace`, docs/trace.md) and
# `hrc replay`: the header and result records, --trace - on stdout, a page and
# a picture from a trace, and a clear error naming the line for every broken
# trace (never a page that shows nothing). The page itself is tested in a
# browser by tests/browser/replay.test.js.
# Usage: bash replay.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.replay)
source "$(dirname "$0")/lib.bash" "$@"
cd "$tmp"
layout="$src/data/layouts/paper/candidate-012.json"
no_allocator_ms() { sed 's/,"allocator_ms":[^}]*//'; }

# --- the records -------------------------------------------------------------
timeout 20 "$hrc" simulate "$layout" --robot bayesian --seed 7 --trace t.jsonl >result.json || fail "simulate --trace exited $?"
header=$(head -1 t.jsonl)
for part in '"type":"header"' '"format":"hrc-trace"' '"version":1' '"hrc":"' '"layout":{"name":"candidate-012"' \
    '"tasks":[{"id":' '"settings":{"robot":"bayesian","seed":7,"allocator":"search","allocator_time_limit":10' \
    '"dt":0.05' '"time_limit":1000' '"human":{"model":"sees-robot","beta_choice":1.05,"avoid_penalty":"inf"' '"a":0.25,"b":0.35' \
    '"inference":{"beta":1' '"headings":32'; do
    grep -qF -- "$part" <<<"$header" || fail "the header has no $part: $header"
done
[[ $(tail -1 t.jsonl) == "{\"type\":\"result\",\"result\":$(cat result.json)}" ]] ||
    fail "the last record is not the result as simulate prints it: $(tail -1 t.jsonl) vs $(cat result.json)"
grep -q '"type":"event".*"human":\[.*"robot":\[' t.jsonl || fail "events have no positions"
grep -q '"type":"replan".*"reason":"step"' t.jsonl || fail "no bayesian re-plan with reason step"
grep -q '"type":"replan","t":0.0,"counted":false,"reason":"initial"' t.jsonl || fail "no initial plan record"
# Deterministic: the same trial again gives the same records (the result's allocator_ms aside).
timeout 20 "$hrc" simulate "$layout" --robot bayesian --seed 7 --trace again.jsonl >/dev/null
cmp -s <(head -n -1 t.jsonl) <(head -n -1 again.jsonl) || fail "the same trial wrote a different trace"
ok "trace records"

# --- --trace -: the trace on stdout, the result on stderr -------------------------
timeout 20 "$hrc" simulate "$layout" --robot bayesian --seed 7 --trace - >stdout.jsonl 2>stderr.json || fail "--trace - exited $?"
cmp -s <(head -n -1 stdout.jsonl) <(head -n -1 t.jsonl) || fail "--trace - does not write the trace to stdout"
[[ $(no_allocator_ms <stderr.json) == $(no_allocator_ms <result.json) ]] || fail "--trace -: stderr is not the result: $(cat stderr.json)"
[[ ! -e ./- ]] || fail "--trace - wrote a file named -"
ok "--trace -"

# --- hrc replay: a page and a picture ------------------------------------------
timeout 20 "$hrc" simulate "$layout" --robot reactive --seed 7 --trace r.jsonl >/dev/null
timeout 20 "$hrc" replay t.jsonl --out page.html || fail "replay exited $?"
timeout 20 "$hrc" replay t.jsonl r.jsonl --out pair.html --svg /dev/null 2>err.txt && fail "--svg with two traces succeeded"
timeout 20 "$hrc" replay t.jsonl r.jsonl --out pair.html || fail "replay of two traces exited $?"
for f in page.html pair.html; do
    head -1 "$f" | grep -q '^<!DOCTYPE html>' || fail "$f is not HTML"
    grep -q '</html>' "$f" || fail "$f is not complete"
    grep -q '@HRC_' "$f" && fail "$f has a template marker left"
    # Self-contained: nothing loaded from anywhere (the SVG namespace is a name, not a load).
    grep -Eo '(src|href)="[^"]*"' "$f" | grep -q . && fail "$f refers to another file: $(grep -Eo '(src|href)="[^"]*"' "$f" | head -3)"
    grep -Eo 'https?://[^"'\'' )]*' "$f" | grep -v '^http://www.w3.org/2000/svg$' | grep -q . &&
        fail "$f names a URL: $(grep -Eo 'https?://[^"'\'' )]*' "$f" | grep -v 'w3.org/2000/svg' | head -3)"
done
grep -q '"robot":"bayesian"' pair.html && grep -q '"robot":"reactive"' pair.html || fail "pair.html lacks one of the traces"
timeout 20 "$hrc" replay t.jsonl --svg trial.svg || fail "replay --svg exited $?"
head -c 40 trial.svg | grep -q '^<svg xmlns="http://www.w3.org/2000/svg"' || fail "trial.svg is not an SVG"
[[ $(grep -c '<polyline' trial.svg) == 2 ]] || fail "trial.svg does not draw both paths"
picks=$(grep -c '"event":"human_target"' t.jsonl)
grep -q ">$picks</text>" trial.svg || fail "trial.svg does not number the $picks picks"
done_tasks=$(grep -c '"event":"complete"' t.jsonl)
grep -q ">#$done_tasks [HR+]* [0-9.]* s</text>" trial.svg || fail "trial.svg does not label the $done_tasks completions"
ok "replay page and picture"

# --- broken traces: exit 1 and the line --------------------------------------------
n=$(wc -l <t.jsonl)
head -n $((n - 1)) t.jsonl >truncated.jsonl
expect_error 1 "truncated.jsonl:$((n - 1)): the trace ends here without its result record" replay truncated.jsonl --out x.html
head -c $(($(stat -c %s t.jsonl) / 2)) t.jsonl >cut.jsonl
cut_line=$(($(wc -l <cut.jsonl) + 1))
expect_error 1 "cut.jsonl:$cut_line: not valid JSON \(the last line is cut short" replay cut.jsonl --out x.html
sed '5s/.*/{"type":"step",/' t.jsonl >garbled.jsonl
expect_error 1 "garbled.jsonl:5: not valid JSON" replay garbled.jsonl --out x.html
tail -n +2 t.jsonl >headless.jsonl
expect_error 1 'headless.jsonl:1: the first record is a "replan" record, not the trace header' replay headless.jsonl --out x.html
sed '1s/"version":1/"version":2/' t.jsonl >future.jsonl
expect_error 1 "future.jsonl:1: trace format version 2 is newer than this hrc reads \(1\)" replay future.jsonl --out x.html
sed '3s/"task":"[^"]*"/"task":"nope"/' t.jsonl >task.jsonl
line=$(grep -n '"task":"nope"' task.jsonl | head -1 | cut -d: -f1)
[[ -n $line ]] && expect_error 1 "task.jsonl:$line: \"task\": task \"nope\" is not in the layout" replay task.jsonl --out x.html
step=$(grep -n '"type":"step"' t.jsonl | sed -n 3p | cut -d: -f1)
sed "${step}s/\"t\":[0-9.e-]*/\"t\":-1/" t.jsonl >time.jsonl
expect_error 1 "time.jsonl:$step: \"t\" is negative" replay time.jsonl --out x.html
sed "${step}s/\"belief\":{\"\([^\"]*\)\":[0-9.e-]*/\"belief\":{\"\1\":0.9999/" t.jsonl >belief.jsonl
expect_error 1 "belief.jsonl:$step: the belief sums to" replay belief.jsonl --out x.html
(cat t.jsonl; tail -1 t.jsonl) >after.jsonl
expect_error 1 "after.jsonl:$((n + 1)): a record after the result record" replay after.jsonl --out x.html
: >empty.jsonl
expect_error 1 "empty.jsonl: empty" replay empty.jsonl --out x.html
expect_error 1 "nonexistent.jsonl: cannot open" replay nonexistent.jsonl --out x.html
[[ -e x.html ]] && fail "a broken trace left a page behind"
other="$src/data/layouts/paper/candidate-011.json"
timeout 20 "$hrc" simulate "$other" --robot fixed --seed 7 --trace other.jsonl >/dev/null
expect_error 1 "other.jsonl: its layout differs from t.jsonl's" replay t.jsonl other.jsonl --out x.html
expect_error 2 "--out|--svg" replay t.jsonl
expect_error 2 "one trace" replay t.jsonl r.jsonl --svg x.svg
ok "broken traces and bad arguments"

finish
