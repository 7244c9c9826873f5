# The shared preamble of the CLI tests (tests/cli/*.sh), sourced first:
#   source "$(dirname "$0")/lib.bash" "$@"
# Each test runs as `bash NAME.sh HRC_BINARY SOURCE_DIR` (ctest: cli.NAME).
# (Not lib.sh: tests/CMakeLists.txt registers every cli/*.sh as a test.)
# Sets: hrc, src (absolute), tmp (a fresh directory, removed at exit),
# failures, checks, test_name (cli.NAME). Defines fail, ok, run, expect, check,
# expect_error, near and finish.
set -uo pipefail

test_name=cli.$(basename "$0" .sh)
[[ $# -ge 2 ]] || { echo "usage: bash $0 HRC_BINARY SOURCE_DIR"; exit 2; }
hrc=$(realpath "$1")
src=$(realpath "$2")
[[ -x $hrc ]] || { echo "$test_name: $hrc is not an executable"; exit 1; }
tmp=$(mktemp -d)
captured=$(mktemp -d)  # run's stdout and stderr, apart from the files a test makes in $tmp
trap 'rm -rf "$tmp" "$captured"' EXIT

failures=0
checks=0
fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}
ok() { echo "ok: $*"; }

# run ARGS...: runs hrc with a $run_timeout s limit (default 20), stdin from
# $stdin (default /dev/null); sets rc, out (stdout), err (stderr).
stdin=/dev/null
run_timeout=20
run() {
    timeout "$run_timeout" "$hrc" "$@" >"$captured/out" 2>"$captured/err" <"$stdin"
    rc=$?
    out=$(cat "$captured/out")
    err=$(cat "$captured/err")
}

# error_lines ARGS...: how many lines hrc ARGS... writes on stderr when it
# fails with exit 1 (one; a test may redefine it, say for a per-file report).
error_lines() { echo 1; }

# expect CODE PATTERN ARGS...: exit code CODE; for 0, PATTERN (grep -E)
# matches stdout; for 1, nothing on stdout and `error_lines` lines on stderr,
# the first matching PATTERN; for 2, a message on stderr matching PATTERN.
expect() {
    local code=$1 pattern=$2
    shift 2
    checks=$((checks + 1))
    run "$@"
    local what="hrc $*"
    if ((rc >= 124)); then
        fail "$what: crashed or hung (exit $rc); stderr: $err"
        return
    fi
    if ((rc != code)); then
        fail "$what: exit $rc, expected $code; stdout: ${out:0:300}; stderr: $err"
        return
    fi
    case $code in
    0) grep -Eaq -- "$pattern" <<<"$out" || fail "$what: stdout does not match /$pattern/: ${out:0:300}" ;;
    1)
        [[ -z $out ]] || fail "$what: printed on stdout: ${out:0:300}"
        local lines
        lines=$(error_lines "$@")
        [[ $(wc -l <"$captured/err") -eq $lines ]] || fail "$what: stderr is not $lines line(s): $err"
        head -1 <<<"$err" | grep -Eaq -- "$pattern" || fail "$what: stderr does not match /$pattern/: $err"
        ;;
    *)
        [[ -n $err ]] || fail "$what: usage error without a message"
        grep -Eaq -- "$pattern" <<<"$err" || fail "$what: stderr does not match /$pattern/: $err"
        ;;
    esac
}

# expect_error CODE PATTERN ARGS...: `expect` for a failure, with a 60 s limit,
# run in the current directory (out.txt and err.txt are left there).
expect_error() {
    local code=$1 pattern=$2
    shift 2
    local saved=$run_timeout
    run_timeout=60
    expect "$code" "$pattern" "$@"
    run_timeout=$saved
    cp "$captured/out" out.txt
    cp "$captured/err" err.txt
}

# check DESCRIPTION COMMAND...: one check that COMMAND succeeds.
check() {
    local what=$1
    shift
    checks=$((checks + 1))
    "$@" || fail "$what"
}

# near A B [TOL]: |A - B| <= TOL (default $near_tolerance, 1e-9).
near_tolerance=1e-9
near() { awk -v a="$1" -v b="$2" -v t="${3:-$near_tolerance}" 'BEGIN { d = a - b; exit !(d <= t && d >= -t) }'; }

# finish: the summary line; the test's exit status (0: no failures).
finish() {
    if ((checks > 0)); then
        echo "$test_name: $checks checks, $failures failures"
    else
        echo "$test_name: $failures failures"
    fi
    ((failures == 0))
}
