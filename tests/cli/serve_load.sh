#!/usr/bin/env bash
# The load test of `hrc serve` (docs/performance.md): 50 participants at once
# on loopback, each from consent to completion code as fast as the server
# answers, with a bounded client (one connection per participant); prints the
# p50/p99 latency of the decide requests. Fails when a participant does not
# finish or a request fails; the latency target is reported, not enforced
# (timing targets live in benchmarks, never in tests).
# Usage: bash serve_load.sh HRC_BINARY SOURCE_DIR [PARTICIPANTS]   (ctest runs it as cli.serve_load)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
n=${3:-50}
source "$src/tests/cli/serve_lib.bash"

start_server s.sqlite ${HRC_SERVE_SYNC:+--sync $HRC_SERVE_SYNC}
"$client" load "$url" --participants "$n" || fail "the load run failed"
# The server's CPU time over the run [s] (utime + stime, /proc/PID/stat fields 14 and 15).
read -r utime stime < <(awk '{print $14, $15}' /proc/$server_pid/stat)
echo "server CPU: $(( (utime + stime) / $(getconf CLK_TCK) )) s; machine: $(nproc) CPUs, load average $(cut -d' ' -f1-3 /proc/loadavg)"
stop_server
"$hrc" study export --db s.sqlite --out exp || fail "export"
[[ $(awk -F, 'NR > 1 && $6 == 1' exp/participants.csv | wc -l) == "$n" ]] || fail "not all $n participants finished"
[[ $(tail -n +2 exp/trials.csv | wc -l) == $((n * 45)) ]] || fail "trials.csv has $(tail -n +2 exp/trials.csv | wc -l) rows"
if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "load test passed"
