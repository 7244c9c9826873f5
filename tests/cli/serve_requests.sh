#!/usr/bin/env bash
# `hrc serve` against requests that would hold a worker thread (docs/study.md
# "Requests"): a body announced too large or sent chunked gets the JSON 413 at
# once, not after reading it (or waiting for it to the read timeout); a
# Content-Length that is no number a JSON 400; a connection left idle is
# closed within --keep-alive-timeout, a request left half-sent gets its 408
# within --read-timeout; every answer carries its security headers once.
# Usage: bash serve_requests.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.serve_requests)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
source "$src/tests/cli/serve_lib.bash"

start_server s.sqlite --read-timeout 1 --keep-alive-timeout 1
port=${url##*:}
p=$(curl -sS -X POST -d '{}' "$url/api/participants" | jq -r .participant)
[[ $p =~ ^[0-9a-f]{32}$ ]] || fail "participant id $p"

# Raw sockets: curl cannot announce a body and then not send it.
cat >probe.py <<'EOF'
import json, socket, sys, time

port, participant = int(sys.argv[1]), sys.argv[2]
failures = 0

def fail(what):
    global failures
    failures += 1
    print("FAIL: " + what)

def exchange(head, body_chunks=(), wait=10):
    """Sends head (and chunks), reads until the answer is complete or the
    connection closes; returns (seconds to the answer or the close, status, headers, body, closed)."""
    s = socket.create_connection(("127.0.0.1", port))
    s.settimeout(wait)
    start = time.monotonic()
    s.sendall(head)
    try:
        for chunk in body_chunks:
            s.sendall(chunk)
    except OSError:
        pass  # the server answered and closed while we were still sending: what it should do
    data, closed = b"", False
    try:
        while True:
            b = s.recv(65536)
            if not b:
                closed = True
                break
            data += b
            if b"\r\n\r\n" in data:
                head_part, rest = data.split(b"\r\n\r\n", 1)
                length = [int(l.split(b":")[1]) for l in head_part.split(b"\r\n") if l.lower().startswith(b"content-length:")]
                if length and len(rest) >= length[0]:
                    break
    except ConnectionResetError:
        closed = True
    except socket.timeout:
        pass
    seconds = time.monotonic() - start
    s.close()
    if b"\r\n\r\n" not in data:
        return seconds, None, [], b"", closed
    head_part, body = data.split(b"\r\n\r\n", 1)
    lines = head_part.decode("latin-1").split("\r\n")
    length = [int(l.split(":")[1]) for l in lines if l.lower().startswith("content-length:")]
    return seconds, int(lines[0].split()[1]), lines[1:], body[:length[0]] if length else body, closed

def check_error(name, answer, status, max_seconds):
    seconds, got, headers, body, _ = answer
    if got != status:
        fail("%s: status %s, expected %d" % (name, got, status))
        return
    if seconds > max_seconds:
        fail("%s: answered after %.2f s, expected within %.1f s" % (name, seconds, max_seconds))
    try:
        if not isinstance(json.loads(body)["error"], str):
            raise ValueError
    except Exception:
        fail("%s: no JSON error: %r" % (name, body[:200]))
    csp = [h for h in headers if h.lower().startswith("content-security-policy:")]
    if len(csp) != 1:
        fail("%s: %d Content-Security-Policy headers" % (name, len(csp)))
    print("ok: %s: %d in %.3f s" % (name, got, seconds))

post = "POST /api/participants/%s/consent HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n" % participant
check_error("a body of 50 MB announced, none sent",
            exchange((post + "Content-Length: 50000000\r\n\r\n").encode()), 413, 0.5)
check_error("a chunked body of 50 MB",
            exchange((post + "Transfer-Encoding: chunked\r\n\r\n").encode(),
                     (b"4000\r\n" + b"a" * 0x4000 + b"\r\n" for _ in range(3200))), 413, 5)
check_error("Content-Length: abc", exchange((post + "Content-Length: abc\r\n\r\n").encode()), 400, 0.5)
check_error("a 404", exchange(b"GET /nothing HTTP/1.1\r\nHost: x\r\n\r\n"), 404, 0.5)
# The security headers once on a handler's own error too (they were sent twice).
check_error("a handler's own 400", exchange((post + "Content-Length: 2\r\n\r\n{}").encode()), 400, 0.5)

check_error("a request line and headers over 16 KiB",
            exchange(b"GET / HTTP/1.1\r\nHost: x\r\nX-Long: " + b"a" * 17000 + b"\r\n\r\n"), 431, 0.5)
# A request httplib cannot read: its 400, and the connection closed (what
# follows it, a good request here, is not taken as one).
s = socket.create_connection(("127.0.0.1", port))
s.settimeout(5)
s.sendall(b"NOT HTTP\r\n\r\nGET /favicon.ico HTTP/1.1\r\nHost: x\r\n\r\n")
data = b""
try:
    while True:
        b = s.recv(65536)
        if not b:
            break
        data += b
except (socket.timeout, ConnectionResetError):
    pass
s.close()
if not data.startswith(b"HTTP/1.1 400") or data.count(b"HTTP/1.1") != 1 or b"\"error\"" not in data:
    fail("a malformed request line: %r" % data[:300])
else:
    print("ok: a malformed request line: 400, then closed")

# Idle and half-sent: the server gives up on it within its timeouts (1 s
# here): an idle connection is closed, a half-sent request refused (408).
for name, head, want in [("an idle connection", b"", None),
                         ("a request line and no more", b"POST /api/participants HTTP/1.1\r\nHost: x\r\n", 408),
                         ("headers and half the body", (post + "Content-Length: 100\r\n\r\n{\"con").encode(), 408)]:
    seconds, status, _, _, closed = exchange(head, wait=10)
    if not (status == want if want else closed and status is None) or seconds > 3:
        fail("%s: %s after %.1f s, expected %s within 3 s" %
             (name, "status %s" % status if status else "closed" if closed else "nothing", seconds,
              "a %d" % want if want else "closed"))
    else:
        print("ok: %s: %s after %.2f s" % (name, "refused (%d)" % status if status else "closed", seconds))
sys.exit(1 if failures else 0)
EOF
python3 probe.py "$port" "$p" || fail "the probe found the failures above"
# A client that waits for a 100 Continue before its body (curl does, for
# bodies over 1 KiB; it gives up waiting after 1 s) gets it at once.
python3 -c 'import json; print(json.dumps({"consent": True, "note": "x" * 3000}))' >big.json
got=$(curl -sS -o /dev/null -w '%{http_code} %{time_total}' -H 'Expect: 100-continue' \
    -H 'Content-Type: application/json' --data-binary @big.json "$url/api/participants/$p/consent")
awk -v got="$got" 'BEGIN {split(got, g, " "); exit !(g[1] == 200 && g[2] < 0.5)}' ||
    fail "a 3 KB body after Expect: 100-continue: $got (status, seconds)"
# The server is still well: it answers, and stops cleanly.
[[ $(curl -sS -o /dev/null -w '%{http_code}' "$url/") == 200 ]] || fail "the server stopped answering"
stop_server
# New participants: a burst of 3, then 1 per second here; the others get a JSON 429 with Retry-After.
start_server s3.sqlite --new-burst 3 --new-per-second 1
made=0 refused=0
for _ in $(seq 1 10); do
    code=$(curl -sS -D headers.txt -o resp.json -w '%{http_code}' -X POST -d '{}' "$url/api/participants")
    if [[ $code == 200 ]]; then
        made=$((made + 1))
    elif [[ $code == 429 ]]; then
        refused=$((refused + 1))
        jq -e '.error | test("too many new participants")' resp.json >/dev/null || fail "429 without its JSON error: $(cat resp.json)"
        grep -qi '^Retry-After: [1-9]' headers.txt || fail "429 without Retry-After: $(cat headers.txt)"
    else
        fail "a new participant: status $code"
    fi
done
# Ten requests take well under a second: the burst and at most one refill.
((made >= 3 && made <= 4 && refused == 10 - made)) || fail "10 new participants at once: $made made, $refused refused"
sleep 1.2
[[ $(curl -sS -o /dev/null -w '%{http_code}' -X POST -d '{}' "$url/api/participants") == 200 ]] ||
    fail "no new participant a second later"
ok "new participants: $made of 10 at once, the rest refused (429), one more a second later"
stop_server
"$hrc" serve --db s2.sqlite --read-timeout 0 >/dev/null 2>err.txt && fail "--read-timeout 0 accepted"
grep -q -- "--read-timeout" err.txt || fail "--read-timeout 0: $(cat err.txt)"
((failures == 0)) || exit 1
echo "all serve request tests passed"
