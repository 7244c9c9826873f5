#!/usr/bin/env bash
# `hrc serve` under bursts of connections and slow clients (issue 35;
# docs/study.md "Security and robustness", docs/performance.md): the listen
# backlog is --backlog (cpp-httplib's own was 5); (threads + 16) connections
# opened at once are every one answered within 0.5 s, served or refused (503)
# at the grace; 70 half-sent requests, and 70 clients trickling theirs, hold
# no thread: a normal request beside them is answered within 1 s, and each of
# them gets its 408 at the read timeout, however it trickles; 30 participants
# steering with a new connection per request (as behind the reverse proxy)
# see no batch stall. HRC_SERVE_LONG=1: the long version of the figures in
# docs/performance.md (64 threads, 30 steering in real time through 4 trials).
# Usage: bash serve_bursts.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.serve_bursts)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
source "$src/tests/cli/serve_lib.bash"
long=${HRC_SERVE_LONG:-}

# The backlog the kernel was given: ss shows a listening socket's as its Send-Q.
backlog_of() { ss -Hltn "sport = :$1" | awk '{print $3; exit}'; }
start_server b.sqlite
[[ $(backlog_of "${url##*:}") == 512 ]] || fail "the default backlog: $(ss -ltn "sport = :${url##*:}")"
stop_server
start_server b2.sqlite --backlog 300
[[ $(backlog_of "${url##*:}") == 300 ]] || fail "--backlog 300: $(ss -ltn "sport = :${url##*:}")"
stop_server
((failures == 0)) && ok "the listen backlog is 512, or --backlog's"
"$hrc" serve --db b3.sqlite --backlog 0 >/dev/null 2>err.txt && fail "--backlog 0 accepted"
grep -q -- "--backlog" err.txt || fail "--backlog 0: $(cat err.txt)"

cat >probe.py <<'EOF'
import json, select, socket, sys, time
from collections import Counter

port, threads, read_timeout = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3])
failures = 0

def fail(what):
    global failures
    failures += 1
    print("FAIL: " + what)

def status_of(data):
    """The answer's status once it is whole, else None."""
    if b"\r\n\r\n" not in data:
        return None
    head, body = data.split(b"\r\n\r\n", 1)
    lines = head.decode("latin-1").split("\r\n")
    length = [int(l.split(":")[1]) for l in lines if l.lower().startswith("content-length:")]
    if length and len(body) < length[0]:
        return None
    return int(lines[0].split()[1]), body

def gather(socks, started, limit):
    """Reads every socket's answer (or its close); returns {socket: (seconds, status, body)}."""
    data = {s: b"" for s in socks}
    done = {}
    end = time.monotonic() + limit
    while len(done) < len(socks) and time.monotonic() < end:
        waiting = [s for s in socks if s not in done]
        ready, _, _ = select.select(waiting, [], [], max(0.0, end - time.monotonic()))
        for s in ready:
            try:
                b = s.recv(65536)
            except OSError:
                b = b""
            data[s] += b
            got = status_of(data[s])
            if got or not b:
                done[s] = (time.monotonic() - started[s], got[0] if got else 0, got[1] if got else b"")
    return done

def burst(request, n):
    """n connections opened at once, each sending `request` as soon as it is connected."""
    socks, started = [], {}
    for _ in range(n):
        s = socket.socket()
        s.setblocking(False)
        started[s] = time.monotonic()
        s.connect_ex(("127.0.0.1", port))
        socks.append(s)
    pending = list(socks)
    end = time.monotonic() + 10
    while pending and time.monotonic() < end:
        _, ready, _ = select.select([], pending, [], 0.5)
        for s in ready:
            s.setblocking(True)
            s.sendall(request)
            pending.remove(s)
    answers = gather(socks, started, 10)
    for s in socks:
        s.close()
    return [answers.get(s, (None, None, b"")) for s in socks]

def normal_request():
    """A request on a new connection: (seconds, status)."""
    start = time.monotonic()
    s = socket.create_connection(("127.0.0.1", port))
    s.sendall(b"GET /favicon.ico HTTP/1.1\r\nHost: x\r\n\r\n")
    got = gather([s], {s: start}, 10).get(s, (None, None, b""))
    s.close()
    return time.monotonic() - start, got[1]

def statuses(answers):
    """How many got which status, e.g. "64 got 204, 16 got none"."""
    counts = Counter(a[1] for a in answers)
    return ", ".join("%d got %s" % (k, status or "none") for status, k in sorted(counts.items(), key=lambda c: str(c[0])))

n = threads + 16
get = b"GET /favicon.ico HTTP/1.1\r\nHost: x\r\n\r\n"
answers = burst(get, n)
slowest = max(a[0] or 99 for a in answers)
if any(a[1] != 204 for a in answers) or slowest > 0.5:
    fail("a burst of %d connections: %s; slowest %.3f s" % (n, statuses(answers), slowest))
else:
    print("ok: a burst of %d connections: all served, the slowest in %.3f s" % (n, slowest))

# Each request holds its worker 0.4 s (as a slow disk would): the first
# `threads` are served at 0.4 s, the others refused at the grace (0.3 s).
held = b"GET /favicon.ico HTTP/1.1\r\nHost: x\r\nX-Test-Hold-Ms: 400\r\n\r\n"
answers = burst(held, n)
served = [a for a in answers if a[1] == 204]
refused = [a for a in answers if a[1] == 503]
slowest = max(a[0] or 99 for a in answers)
full = all(json.loads(a[2])["error"].startswith("the study is full at the moment") for a in refused)
if len(served) + len(refused) != n or len(served) < threads or not refused or not full or slowest > 0.5:
    fail("a burst of %d connections on %d busy threads: %s; slowest %.3f s" % (n, threads, statuses(answers), slowest))
else:
    print("ok: a burst of %d connections on %d threads held 0.4 s each: %d served (by %.3f s), %d refused (503, "
          "%.3f to %.3f s); every one answered within %.3f s" %
          (n, threads, len(served), max(a[0] for a in served), len(refused), min(a[0] for a in refused),
           max(a[0] for a in refused), slowest))

def slow_clients(kind):
    """70 clients sending half a request (`half`) or trickling one a byte every 0.25 s (`trickle`)."""
    socks, started = [], {}
    for _ in range(70):
        s = socket.create_connection(("127.0.0.1", port))
        started[s] = time.monotonic()
        s.sendall(b"GET /favicon.ico HTTP/1.1\r\nHost: x\r\n" + (b"X-Trickle: " if kind == "trickle" else b""))
        socks.append(s)
    time.sleep(0.3)
    seconds, status = normal_request()
    ended, data = {}, {s: b"" for s in socks}
    end = time.monotonic() + read_timeout + 5
    while len(ended) < len(socks) and time.monotonic() < end:
        waiting = [s for s in socks if s not in ended]
        ready, _, _ = select.select(waiting, [], [], 0.25)
        for s in ready:
            try:
                b = s.recv(65536)
            except OSError:
                b = b""
            data[s] += b
            if not b:
                ended[s] = (time.monotonic() - started[s], (status_of(data[s]) or (0,))[0])
        if kind == "trickle":
            for s in waiting:
                if s not in ended:
                    try:
                        s.send(b"x")
                    except OSError:
                        pass
    for s in socks:
        s.close()
    timed_out = [e for e in ended.values() if e[1] == 408]
    latest = max((e[0] for e in ended.values()), default=99)
    name = "70 half-sent requests" if kind == "half" else "70 trickling clients"
    if status != 204 or seconds > 1:
        fail("%s: a normal request beside them got %s after %.2f s" % (name, status, seconds))
    elif len(timed_out) != 70 or latest > read_timeout + 1.5:
        fail("%s: %d got their 408, the last end after %.2f s (read timeout %.0f s)" %
             (name, len(timed_out), latest, read_timeout))
    else:
        print("ok: %s: a normal request beside them answered in %.3f s; each got its 408 by %.2f s" %
              (name, seconds, latest))

slow_clients("half")
slow_clients("trickle")
sys.exit(1 if failures else 0)
EOF
threads=8
[[ -n $long ]] && threads=64
HRC_SERVE_TEST_HOLD=1 start_server p.sqlite --threads $threads --read-timeout 2
python3 probe.py "${url##*:}" $threads 2 || fail "the probe found the failures above"
# The server is still well: a participant is made.
[[ $(curl -sS -o /dev/null -w '%{http_code}' -X POST -d '{}' "$url/api/participants") == 200 ]] ||
    fail "no participant after the bursts"
stop_server

# 30 participants steering, each request on a new connection: no batch waits
# for a SYN retry (1 s; 36 of 10,215 batches did behind the proxy with a
# backlog of 5): in CI one practice trial at 4 times the speed (a pilot),
# no request over 1 s; the long version through 4 trials in real time, no
# batch over 0.25 s.
if [[ -n $long ]]; then
    start_server k.sqlite --control keys --threads 40
    steer=(--participants 30 --trials 4 --rate 15)
else
    start_server k.sqlite --control keys --pilot --threads 40
    steer=(--participants 30 --trials 1 --speed 4 --rate 15 --bound-ms 1000)
fi
overflows() { awk '/^TcpExt:/ {if (!n) {n = split($0, names); next} for (i = 2; i <= NF; i++) if (names[i] == "ListenOverflows") print $i}' /proc/net/netstat; }
before=$(overflows)
"$client" steer "$url" "${steer[@]}" --new-connections | tee steer.out || fail "the steering run with new connections failed"
# The machine's counter (other programs' listeners too): reported, not checked.
echo "listen queue overflows on this machine during the run: $(($(overflows) - before))"
if [[ -n $long ]]; then
    grep -q ", 0 over 250 ms" steer.out || fail "batches over 0.25 s: $(grep -o '[0-9]* over 250 ms' steer.out)"
fi
stop_server
((failures == 0)) && ok "30 participants steering on new connections"

if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "serve burst tests passed"
