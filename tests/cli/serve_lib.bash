# Shared by tests/cli/serve*.sh, sourced once they have set hrc and src: the
# preamble (client, a fresh $tmp to work in, removed at exit with any server
# or client still running, fail and ok), and starting and stopping `hrc serve`
# on a free loopback port. (Not a test itself: ctest runs tests/cli/*.sh only.)

client="$(dirname "$hrc")/hrc_study_client"
tmp=$(mktemp -d)
server_pid=""
client_pid=""    # a client run in the background, killed at exit with the server
cleanup_pids=()  # others (a proxy: serve_proxy.sh), ended with SIGTERM at exit
trap '[[ -n $server_pid ]] && kill -KILL $server_pid 2>/dev/null; [[ -n $client_pid ]] && kill -KILL $client_pid 2>/dev/null; for p in "${cleanup_pids[@]}"; do kill -TERM "$p" 2>/dev/null; done; rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
failures=0
fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}
ok() { echo "ok: $* (${SECONDS} s)"; }

# start_server DB [options...]: sets server_pid and url; fails the test when no URL appears.
start_server() {
    local db=$1
    shift
    "$hrc" serve --db "$db" --port 0 "$@" >server.out 2>>server.err &
    server_pid=$!
    url=""
    for _ in $(seq 1 300); do
        url=$(grep -o 'http://[^ ]*' server.out 2>/dev/null | head -1)
        [[ -n $url ]] && break
        kill -0 "$server_pid" 2>/dev/null || break
        sleep 0.1
    done
    [[ -n $url ]] || { echo "FAIL: hrc serve printed no URL: $(cat server.err)"; exit 1; }
    url=${url%/}
}

# gone_within_10s PID: waits for the process to exit; when it has not after
# 10 s, kills it and returns 1.
gone_within_10s() {
    for _ in $(seq 1 100); do
        kill -0 "$1" 2>/dev/null || return 0
        sleep 0.1
    done
    kill -KILL "$1"
    wait "$1" 2>/dev/null
    return 1
}

# stop_server: SIGTERM, and the server must exit 0 within 10 s.
stop_server() {
    kill -TERM "$server_pid"
    if ! gone_within_10s "$server_pid"; then
        fail "hrc serve did not stop within 10 s of SIGTERM"
        return
    fi
    wait "$server_pid"
    local rc=$?
    [[ $rc == 0 ]] || fail "hrc serve exited $rc after SIGTERM: $(tail -3 server.err)"
}
