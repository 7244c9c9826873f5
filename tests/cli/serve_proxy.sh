#!/usr/bin/env bash
# The reverse proxy of docs/study.md ("Running a study"), as written there:
# its nginx block, taken from the document (the one ```nginx block), run by
# Debian's nginx as an unprivileged user on a free loopback port, with a
# self-signed certificate in place of the real one and the test's ports in
# place of 443 and 8080 (nothing else changed). Through it: the page and a
# participant are served, the monitor is not (however its path is spelled),
# and the upstream is sent X-Forwarded-For; beside it, `hrc serve
# --behind-proxy` takes even a loopback request without it as remote.
# Usage: bash serve_proxy.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.serve_proxy)
set -uo pipefail

hrc=$(realpath "$1")
src=$(realpath "$2")
source "$src/tests/cli/serve_lib.bash"

nginx=$(command -v nginx || echo /usr/sbin/nginx)
[[ -x $nginx ]] || { echo "FAIL: nginx is not installed: run scripts/setup"; exit 1; }

awk '/^```nginx$/ {inside = 1; next} /^```/ {inside = 0} inside' "$src/docs/study.md" >block.conf
grep -q "proxy_pass http://127.0.0.1:8080;" block.conf || { echo "FAIL: no nginx block in docs/study.md"; exit 1; }

# nginx runs as nobody when the test is root: its folder must be theirs.
chmod 755 "$tmp"
mkdir ngx
openssl req -x509 -newkey rsa:2048 -nodes -subj /CN=localhost -days 1 -keyout ngx/key.pem -out ngx/cert.pem \
    2>/dev/null || fail "openssl made no certificate"
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
as_user=()
if ((EUID == 0)); then
    chown -R nobody ngx
    as_user=(setpriv --reuid=nobody --regid=nogroup --clear-groups)
fi

# start_proxy UPSTREAM_PORT: nginx with the document's block in front of it; sets proxy (its URL).
start_proxy() {
    local port
    port=$(free_port)
    sed -e "s|listen 443 ssl;|listen 127.0.0.1:$port ssl;|" \
        -e "s|/etc/letsencrypt/live/study.example.org/fullchain.pem|$tmp/ngx/cert.pem|" \
        -e "s|/etc/letsencrypt/live/study.example.org/privkey.pem|$tmp/ngx/key.pem|" \
        -e "s|127.0.0.1:8080|127.0.0.1:$1|" block.conf >ngx/study.conf
    cat >ngx/nginx.conf <<EOF
daemon off;
pid $tmp/ngx/nginx.pid;
error_log $tmp/ngx/error.log;
events {}
http {
    client_body_temp_path $tmp/ngx/body;
    proxy_temp_path $tmp/ngx/proxy;
    fastcgi_temp_path $tmp/ngx/fastcgi;
    uwsgi_temp_path $tmp/ngx/uwsgi;
    scgi_temp_path $tmp/ngx/scgi;
    include $tmp/ngx/study.conf;
}
EOF
    "${as_user[@]}" "$nginx" -e "$tmp/ngx/error.log" -c "$tmp/ngx/nginx.conf" -p "$tmp/ngx" &
    nginx_pid=$!
    cleanup_pids+=("$nginx_pid")
    proxy="https://127.0.0.1:$port"
    for _ in $(seq 1 50); do
        curl -sk -o /dev/null "$proxy/" 2>/dev/null && return
        kill -0 "$nginx_pid" 2>/dev/null || break
        sleep 0.1
    done
    echo "FAIL: nginx did not start: $(cat ngx/error.log 2>/dev/null)"
    exit 1
}
stop_proxy() {
    kill -TERM "$nginx_pid"
    gone_within_10s "$nginx_pid" || fail "nginx did not stop"
}

# What the upstream is sent: a server that answers with the request's headers.
cat >echo.py <<'EOF'
import http.server, json, sys
class Echo(http.server.BaseHTTPRequestHandler):
    def do_GET(self):
        body = json.dumps({k.lower(): v for k, v in self.headers.items()}).encode()
        self.send_response(200)
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)
    def log_message(self, *args):
        pass
server = http.server.HTTPServer(("127.0.0.1", 0), Echo)
print(server.server_address[1], flush=True)
server.serve_forever()
EOF
python3 echo.py >echo.port &
client_pid=$!
for _ in $(seq 1 50); do [[ -s echo.port ]] && break; sleep 0.1; done
start_proxy "$(cat echo.port)"
sent=$(curl -sk "$proxy/anything")
jq -e '."x-forwarded-for" == "127.0.0.1"' <<<"$sent" >/dev/null || fail "nginx sends no X-Forwarded-For: $sent"
stop_proxy
kill "$client_pid"
client_pid=""
((failures == 0)) && ok "the document's nginx block sends X-Forwarded-For"

start_server s.sqlite
start_proxy "${url##*:}"
code() { curl -sk -o /dev/null -w '%{http_code}' "$@"; }
[[ $(code "$proxy/") == 200 ]] || fail "the page through the proxy: $(code "$proxy/")"
p=$(curl -sk -X POST -H 'Content-Type: application/json' -d '{}' "$proxy/api/participants" | jq -r .participant)
[[ $p =~ ^[0-9a-f]{32}$ ]] || fail "a participant through the proxy: $p"
[[ $(code -X POST -H 'Content-Type: application/json' -d '{"consent": true}' "$proxy/api/participants/$p/consent") == 200 ]] ||
    fail "consent through the proxy"
[[ $(curl -sk "$proxy/api/participants/$p" | jq -r .phase) == attention ]] || fail "the participant's state through the proxy"
((failures == 0)) && ok "the page and a participant are served through the proxy"

token=$(grep -o 'monitor#[0-9a-f]*' server.out | cut -d'#' -f2)
[[ $(code -H "X-Monitor-Token: $token" "${url}/api/monitor") == 200 ]] || fail "the monitor on loopback, beside the proxy"
for path in /monitor /monitor.js /api/monitor /api/monitor/enrolment //monitor /%6donitor /api/%6Donitor /./monitor; do
    got=$(code --path-as-is -H "X-Monitor-Token: $token" "$proxy$path")
    [[ $got == 404 ]] || fail "the monitor through the proxy: $path -> $got"
done
got=$(code -X POST -H "X-Monitor-Token: $token" -d '{"open": false}' "$proxy/api/monitor/enrolment")
[[ $got == 404 ]] || fail "the enrolment switch through the proxy -> $got"
((failures == 0)) && ok "the monitor is not reachable through the proxy, even with its token"
stop_proxy
stop_server

# --behind-proxy: a request from loopback without X-Forwarded-For is remote too.
start_server b.sqlite --behind-proxy
token=$(grep -o 'monitor#[0-9a-f]*' server.out | cut -d'#' -f2)
[[ $(code -H "X-Monitor-Token: $token" "$url/api/monitor") == 404 ]] || fail "--behind-proxy: the monitor answered loopback"
[[ $(code "$url/monitor") == 404 ]] || fail "--behind-proxy: the monitor's page answered loopback"
[[ $(code -X POST -d '{}' "$url/api/participants") == 200 ]] || fail "--behind-proxy: no participant"
stop_server
start_server b2.sqlite --behind-proxy --monitor-remote
token=$(grep -o 'monitor#[0-9a-f]*' server.out | cut -d'#' -f2)
[[ $(code -H "X-Monitor-Token: $token" "$url/api/monitor") == 200 ]] || fail "--behind-proxy --monitor-remote: no monitor"
[[ $(code "$url/api/monitor") == 403 ]] || fail "--behind-proxy --monitor-remote: the monitor without its token"
stop_server
((failures == 0)) && ok "--behind-proxy: every request is remote; the monitor only with --monitor-remote and its token"

if ((failures > 0)); then
    echo "$failures failure(s)"
    exit 1
fi
echo "serve proxy tests passed"
