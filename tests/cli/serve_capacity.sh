#!/usr/bin/env bash
# `hrc serve` beyond its capacity (docs/study.md "Security and robustness",
# docs/performance.md): a whole request that finds every worker thread busy
# is refused at the grace (a JSON 503 with Retry-After, then closed), never
# left waiting in silence; a half-sent request and an idle connection hold no
# thread; and under load, with more participants than threads and slow
# clients beside them, every participant's request is answered or refused
# within a bound, the participants retry their 503s and all finish, and the
# export has all their trials; and a stop is not held up by clients trickling
# their requests. (Bursts of connections: serve_bursts.sh.)
# Usage: bash serve_capacity.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.serve_capacity)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
source "$src/tests/cli/serve_lib.bash"

# One worker, held 1.5 s by a request (the test hook: as a slow disk would):
# what comes meanwhile is refused.
HRC_SERVE_TEST_HOLD=1 start_server one.sqlite --threads 1 --read-timeout 1 --keep-alive-timeout 3
cat >probe.py <<'EOF'
import json, socket, sys, time

port = int(sys.argv[1])
failures = 0

def fail(what):
    global failures
    failures += 1
    print("FAIL: " + what)

def connect():
    s = socket.create_connection(("127.0.0.1", port))
    s.settimeout(10)
    return s

def answer(s):
    """Reads one answer: (seconds, status, headers, body), status 0 when the server closed first."""
    start, data = time.monotonic(), b""
    while True:
        try:
            b = s.recv(65536)
        except (ConnectionResetError, socket.timeout):
            b = b""
        if not b:
            return time.monotonic() - start, 0, {}, b""
        data += b
        if b"\r\n\r\n" in data:
            head, rest = data.split(b"\r\n\r\n", 1)
            lines = head.decode().split("\r\n")
            headers = {l.split(":", 1)[0].lower(): l.split(":", 1)[1].strip() for l in lines[1:]}
            if len(rest) >= int(headers.get("content-length", "0")):
                return time.monotonic() - start, int(lines[0].split()[1]), headers, rest

get = b"GET /favicon.ico HTTP/1.1\r\nHost: x\r\n\r\n"
held = connect()
held.sendall(b"GET /favicon.ico HTTP/1.1\r\nHost: x\r\nX-Test-Hold-Ms: 1500\r\n\r\n")
time.sleep(0.1)

# A second request waits the grace (0.3 s), then is refused and closed.
s = connect()
s.sendall(b"POST /api/participants HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 2\r\n\r\n{}")
secs, status, headers, body = answer(s)
error = json.loads(body or b"{}").get("error", "")
if status != 503 or not error.startswith("the study is full at the moment"):
    fail(f"beyond capacity: {status} {body!r}")
if not 0.25 < secs < 1.0:
    fail(f"the 503 came after {secs:.2f} s, not after the grace")
if not headers.get("retry-after", "").isdigit() or headers.get("connection") != "close":
    fail(f"the 503's headers: {headers}")
if "content-security-policy" not in headers:
    fail(f"the 503 has no security headers: {headers}")
s.sendall(get)  # the same connection again: closed, not a second 503
if answer(s)[1] != 0:
    fail("the refused connection stayed open")
if failures == 0:
    print(f"ok: 503 after {secs:.2f} s, Retry-After {headers.get('retry-after')}, then closed")

# A half-sent request while the worker is busy: its 408 at the read timeout
# (1 s), from the event thread, then closed.
s = connect()
s.sendall(b"GET /favicon.ico HTTP/1.1\r\nHost: x\r\n")
secs, status, headers, body = answer(s)
if status != 408 or "error" not in json.loads(body or b"{}") or not 0.9 < secs < 2.0:
    fail(f"a half-sent request beyond capacity: {status} {body!r} after {secs:.2f} s")
if answer(s)[1] != 0:
    fail("the half-sent request's connection stayed open after its 408")
else:
    print(f"ok: a half-sent request beside a busy worker: 408 after {secs:.2f} s, then closed")

# The held request is answered; its connection, kept alive and idle, holds
# no thread: a new connection is served at once.
secs, status, _, _ = answer(held)
if status != 204:
    fail(f"the held request: {status}")
s = connect()
s.sendall(get)
secs, status, _, _ = answer(s)
if status != 204 or secs > 0.25:
    fail(f"beside an idle kept-alive connection on the one worker: {status} after {secs:.2f} s")
else:
    print(f"ok: beside an idle kept-alive connection, the one worker served a new one in {secs:.3f} s")
held.close()
sys.exit(1 if failures else 0)
EOF
if python3 probe.py "${url##*:}"; then
    ok "one worker busy: the next request refused (503) at the grace, a half-sent one timed out (408), an idle connection holds no thread"
else
    fail "the refusal beyond capacity"
fi
stop_server

# 20 participants on 8 threads, on keep-alive connections, beside 10 slow
# clients: 6 that send half a request and then nothing, 2 that send a header
# line every read timeout + 1 s, and 2 that trickle a byte every 1 s for 8 s
# (all get their 408 at the read timeout, from the event thread, and the
# first two come back at once until the participants finish). Every request
# of a participant must be answered or refused within the read timeout (2 s)
# + the grace (0.3 s) + 1 s; none waits for the slow clients, which hold no
# thread (503s, if any, come from the participants' own requests at once).
n=20
before=$failures
start_server s.sqlite --threads 8 --read-timeout 2 --keep-alive-timeout 2
"$client" load "$url" --participants $n --silent 6 --slow-headers 2 --tricklers 2 --trickle-for 8 \
    --read-timeout 2 --bound-ms 3300 | tee load.out || fail "the load run beyond capacity failed"
stop_server
"$hrc" study export --db s.sqlite --out exp || fail "export"
[[ $(awk -F, 'NR > 1 && $6 == 1' exp/participants.csv | wc -l) == "$n" ]] || fail "not all $n participants finished"
[[ $(tail -n +2 exp/trials.csv | wc -l) == $((n * 45)) ]] || fail "trials.csv has $(tail -n +2 exp/trials.csv | wc -l) rows"
((failures == before)) &&
    ok "$n participants on 8 threads beside 10 slow clients: all finished, each request answered or refused within 3.3 s"
# A stop while clients trickle their requests: the requests still arriving
# are closed at once (the server waited for the trickle's end, 30 s here,
# before the refusals; 2 s since), and the server exits within 4 s.
start_server t.sqlite --read-timeout 20
"$client" load "$url" --participants 0 --tricklers 2 --trickle-for 30 --read-timeout 2 >trickle.out &
client_pid=$!
sleep 2
stop_start=$(date +%s%N)
stop_server
stop_ms=$((($(date +%s%N) - stop_start) / 1000000))
((stop_ms < 4000)) || fail "with 2 trickling clients the stop took $stop_ms ms"
grep -q "hrc serve: stopped" server.err || fail "the server did not say it stopped"
gone_within_10s $client_pid || fail "the trickling clients were not cut off"
client_pid=""
ok "a stop beside 2 trickling clients took $stop_ms ms"
if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
