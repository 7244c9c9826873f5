#!/usr/bin/env bash
# `hrc serve` stopped by SIGINT or SIGTERM at random moments of its start-up
# (loading the stimuli, opening the database, binding, starting to listen) and
# after it: it always exits 0, within 10 s of the signal, and says it stopped.
# httplib's stop() does nothing before its listener runs (yhirose/cpp-httplib#1645),
# which once left a server running for good after a SIGINT during start-up. That
# moment lasts microseconds on an idle machine: HRC_SERVE_TEST_LISTEN_DELAY_MS
# (a test hook) holds it open for 400 ms in half of the runs, so that signals fall in it.
# Usage: bash serve_signals.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.serve_signals)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
source "$src/tests/cli/serve_lib.bash"

# How long start-up takes here: the signals fall before, around and after it.
start=$(date +%s%N)
start_server ready.sqlite
ready_ms=$((($(date +%s%N) - start) / 1000000))
stop_server
ok "start-up takes about $ready_ms ms"

RANDOM=${HRC_TEST_SEED:-7}
stopped=0
for run in $(seq 1 16); do
    # From 50 ms: a signal before the process has reached main is the system's default (terminate).
    delay_ms=$((50 + RANDOM % (ready_ms + 700)))
    sig=$([[ $((run % 2)) == 0 ]] && echo INT || echo TERM)
    hold=$([[ $((run % 4)) -lt 2 ]] && echo 400 || echo 0)
    HRC_SERVE_TEST_LISTEN_DELAY_MS=$hold "$hrc" serve --db "s$run.sqlite" --port 0 >out$run.txt 2>err$run.txt &
    pid=$!
    sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
    kill -"$sig" "$pid"
    if ! gone_within_10s "$pid"; then
        fail "run $run: SIG$sig after $delay_ms ms: still running 10 s later"
        continue
    fi
    wait "$pid"
    rc=$?
    if [[ $rc != 0 ]]; then
        fail "run $run: SIG$sig after $delay_ms ms: exit $rc: $(tail -2 err$run.txt)"
    elif ! grep -q "hrc serve: stopped" err$run.txt; then
        fail "run $run: SIG$sig after $delay_ms ms: exited 0 without saying it stopped: $(cat err$run.txt)"
    else
        stopped=$((stopped + 1))
    fi
done
ok "$stopped of 16 servers signalled during or just after start-up stopped promptly with exit 0"
((failures == 0)) || exit 1
