#!/usr/bin/env bash
# CLI tests of `hrc allocate` and `hrc layouts check`: the README's worked
# example, hand-checked layouts, and robustness against malformed input.
# Usage: bash allocate.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.allocate)
source "$(dirname "$0")/lib.bash" "$@"
cd "$src"
run_timeout=10
# `layouts check` fails with one line per bad file, then their count.
error_lines() { if [[ $1 == layouts ]]; then echo 2; else echo 1; fi; }

# json_field NAME: the raw value of a top-level scalar field of $out.
json_field() { sed -nE "s/.*\"$1\":(null|-?[0-9.eE+-]+|\"[^\"]*\").*/\\1/p" <<<"$out"; }

# expect_plan MAKESPAN TOTAL ARGS...: an optimal plan with these objectives.
expect_plan() {
    local makespan=$1 total=$2
    shift 2
    expect 0 '"status":"optimal"' "$@"
    ((rc == 0)) || return
    [[ $(wc -l <<<"$out") -eq 1 ]] || fail "hrc $*: output is not one line"
    near "$(json_field makespan)" "$makespan" || fail "hrc $*: makespan $(json_field makespan), expected $makespan"
    near "$(json_field total)" "$total" || fail "hrc $*: total $(json_field total), expected $total"
}

examples=data/layouts/examples

# --- The README's worked example, verbatim ----------------------------------
# Every "$ hrc allocate ..." line of README.md is run from the source dir; its
# output must be the line that follows it, up to the measured solve_ms.
readme_runs=0
strip() { sed -E 's/"solve_ms":[0-9.eE+-]+/"solve_ms":_/'; }
while IFS= read -r line; do
    cmd=${line#\$ hrc }
    expected=$(grep -F -x -A1 -- "$line" README.md | sed -n 2p)
    read -r -a argv <<<"$cmd"
    run "${argv[@]}"
    readme_runs=$((readme_runs + 1))
    checks=$((checks + 1))
    if ((rc != 0)); then
        fail "README: $line: exit $rc: $err"
    elif [[ "$(strip <<<"$out")" != "$(strip <<<"$expected")" ]]; then
        fail "README: $line: output differs from README.md"$'\n'"  got:      $out"$'\n'"  expected: $expected"
    fi
done < <(grep -E '^\$ hrc allocate ' README.md)
((readme_runs >= 2)) || fail "README.md: expected at least 2 '\$ hrc allocate' examples, found $readme_runs"

# Hand-computed (README.md "Worked example"): the human takes s1 (3 s), the
# robot s2 (3 s); both meet at j2 ((1,5)->(5,2) and (9,5)->(5,2) are 5 s: 8 s);
# the human does s3 on the way to j1 (11 s, 14 s), the robot goes straight
# (6 s: 14 s); together to j3 (4 s): makespan 18, total 3+3+11+14+8+18 = 57.
expect_plan 18 57 allocate $examples/grid.json
# Forced human first task s3 (5 s), then j2 (8 s), s1 (13 s), j1 (18 s), j3 (22 s); robot s2 at 3.
expect_plan 22 69 allocate $examples/grid.json --human-first s3
expect 0 '"human":\["s1","j2","s3","j1","j3"\],"robot":\["s2","j2","j1","j3"\]' allocate $examples/grid.json

# --- Hand-checked small layouts ----------------------------------------------
# Human at 0, robot at 10 on a line.
line_layout() {  # NAME TASKS_JSON
    printf '{"name":"%s","human":[0,0],"robot":[10,0],"tasks":[%s]}\n' "$1" "$2" >"$tmp/$1.json"
}
line_layout single '{"id":"a","type":"single","pos":[3,0]}'
expect_plan 3 3 allocate "$tmp/single.json"
expect 0 '"human":\["a"\],"robot":\[\],"completion":\{"a":3(\.0)?\}' allocate "$tmp/single.json"
line_layout joint '{"id":"a","type":"joint","pos":[3,0]}'
expect_plan 7 7 allocate "$tmp/joint.json"
# Singles at 1, 2, 8, 9: each agent takes its two (makespan 2, total 1+2+1+2).
line_layout four '{"id":"a","type":"single","pos":[1,0]},{"id":"b","type":"single","pos":[2,0]},
                  {"id":"c","type":"single","pos":[8,0]},{"id":"d","type":"single","pos":[9,0]}'
expect_plan 2 6 allocate "$tmp/four.json"
expect 0 '"human":\["a","b"\],"robot":\["d","c"\]' allocate "$tmp/four.json"
# Speed 2 halves every time.
printf '{"human":[0,0],"robot":[10,0],"speed":2,"tasks":[{"id":"a","type":"joint","pos":[3,0]}]}\n' >"$tmp/fast.json"
expect_plan 3.5 3.5 allocate "$tmp/fast.json"
# Positions override the layout's starts: human at 9, robot at 0.
expect_plan 1 1 allocate "$tmp/four.json" --human-pos 9,0 --robot-pos 0,0 --done a,b,d
# A coordinate may carry a leading "+", as in `hrc trajectory --from` (one parser).
expect_plan 1 1 allocate "$tmp/four.json" --human-pos +9,0 --robot-pos 0,+0 --done a,b,d
# Done tasks leave the problem: grid.json without s1, s2, human on s3 (0 s);
# j2 at 4 (the robot's 4 s from (9,2)), j1 at 10, j3 at 14.
expect_plan 14 28 allocate $examples/grid.json --done s1,s2 --human-pos 5,5
expect_plan 14 28 allocate $examples/grid.json --done s1 --done s2 --human-pos 5,5
expect 0 '"completion":\{"s3":0(\.0)?,"j1":10(\.0)?,"j2":4(\.0)?,"j3":14(\.0)?\}' \
    allocate $examples/grid.json --done s1,s2 --human-pos 5,5
# The robot forced to the far single a: it reaches it at 9, the human takes d (9 s) ... both 9.
expect_plan 9 18 allocate "$tmp/four.json" --robot-first a --done b,c
# Infeasible: both agents forced to different joint tasks, or to the same single task.
expect 0 '^\{"makespan":null,"total":null,"human":\[\],"robot":\[\],"completion":\{\},"solver":"search","status":"infeasible","solve_ms":' \
    allocate $examples/grid.json --human-first j1 --robot-first j2
expect 0 '"status":"infeasible"' allocate $examples/grid.json --human-first s1 --robot-first s1
# Both forced to the same joint task is fine.
expect 0 '"human":\["j1".*"robot":\["j1"' allocate $examples/grid.json --human-first j1 --robot-first j1
expect 0 '"solver":"search"' allocate $examples/grid.json --allocator search --allocator-time-limit 0.5
# The deprecated spelling still works, with one line on stderr.
expect 0 '"status":"optimal"' allocate $examples/grid.json --time-limit 0.5
checks=$((checks + 1))
[[ $err == "hrc: --time-limit is deprecated, use --allocator-time-limit" ]] || fail "--time-limit: stderr: $err"
# 40 tasks: too many for the exact search; the heuristic's valid plan within the limit.
{
    printf '{"human":[0,0],"robot":[20,0],"tasks":['
    for i in $(seq 0 39); do
        ((i > 0)) && printf ','
        type=single
        ((i % 3 == 0)) && type=joint
        printf '{"id":"t%d","type":"%s","pos":[%d,%d]}' "$i" "$type" $((i % 8 * 3)) $((i / 8 * 3 + 1))
    done
    printf ']}\n'
} >"$tmp/forty.json"
expect 0 '"status":"heuristic"' allocate "$tmp/forty.json" --allocator-time-limit 2
checks=$((checks + 1))
ids=$(grep -oE '"t[0-9]+"' <<<"$out" | sort -u | wc -l)
((ids == 40)) || fail "40 tasks: the plan names $ids distinct tasks, expected 40"
awk -v ms="$(json_field solve_ms)" 'BEGIN { exit !(ms <= 2000 + 500) }' || fail "40 tasks: solve_ms $(json_field solve_ms) beyond the 2 s limit"
expect 0 'heuristic \(search only' allocate --help
# The deprecated --solver still works, with one line on stderr.
run allocate $examples/grid.json --solver search
checks=$((checks + 1))
[[ $rc == 0 && $out == *'"solver":"search"'* && $err == "hrc: --solver is deprecated, use --allocator" ]] ||
    fail "--solver search: exit $rc, stderr $err"
expect 2 'allocator' allocate $examples/grid.json --solver search --allocator milp
expect 2 'allocator-time-limit' allocate $examples/grid.json --time-limit 1 --allocator-time-limit 1
# milp: the same optimum, or a clear error when hrc was built without GLPK.
run allocate $examples/grid.json --allocator milp
checks=$((checks + 1))
if ((rc == 1)); then
    grep -q 'without GLPK' <<<"$err" || fail "--allocator milp: $err"
elif ((rc == 0)); then
    near "$(json_field makespan)" 18 || fail "--allocator milp: makespan $(json_field makespan), expected 18"
    near "$(json_field total)" 57 || fail "--allocator milp: total $(json_field total), expected 57"
    grep -q '"solver":"milp"' <<<"$out" || fail "--allocator milp: $out"
else
    fail "--allocator milp: exit $rc: $err"
fi

# --- layouts check ------------------------------------------------------------
expect 0 '^data/layouts/examples/grid.json: ok \(6 tasks: 3 single, 3 joint\)$' layouts check $examples/grid.json
for f in $examples/*.json; do
    expect 0 "^$f: ok \\([0-9]+ tasks: [0-9]+ single, [0-9]+ joint\\)\$" layouts check "$f"
done
run layouts check $examples/grid.json "$tmp/missing.json" $examples/scatter5.json
checks=$((checks + 1))
((rc == 1)) || fail "layouts check with a missing file: exit $rc"
[[ $(wc -l <<<"$out") -eq 2 ]] || fail "layouts check: expected 2 ok lines: $out"
grep -q "missing.json" <<<"$err" || fail "layouts check: the failed file is not named: $err"

# --- Bad input: exit 1, one line naming the file and the culprit ------------
bad() {  # NAME CONTENT PATTERN: the layout NAME with CONTENT is rejected by both commands
    printf '%s' "$2" >"$tmp/$1.json"
    expect 1 "$tmp/$1.json: .*$3" allocate "$tmp/$1.json"
    expect 1 "$tmp/$1.json: .*$3" layouts check "$tmp/$1.json"
}
ok_tasks='"tasks":[{"id":"a","type":"single","pos":[1,1]},{"id":"b","type":"joint","pos":[2,2]}]'
bad empty '' 'JSON'
bad whitespace $'  \n' 'JSON'
bad truncated '{"name":"x","human":[1,2],"robot":[3,' 'JSON'
bad not_object '[1,2,3]' 'object'
bad wrong_type_human '{"human":"here","robot":[1,1],'"$ok_tasks"'}' 'human'
bad wrong_type_speed '{"human":[0,0],"robot":[1,1],"speed":"fast",'"$ok_tasks"'}' 'speed'
bad wrong_type_tasks '{"human":[0,0],"robot":[1,1],"tasks":{"a":1}}' 'tasks'
bad wrong_type_id '{"human":[0,0],"robot":[1,1],"tasks":[{"id":7,"type":"single","pos":[1,1]}]}' 'id'
bad wrong_type_task_type '{"human":[0,0],"robot":[1,1],"tasks":[{"id":"a","type":"both","pos":[1,1]}]}' 'type'
bad short_pos '{"human":[0,0],"robot":[1,1],"tasks":[{"id":"a","type":"single","pos":[1]}]}' 'pos'
bad huge_number '{"human":[1e999,0],"robot":[1,1],'"$ok_tasks"'}' '1e999'
bad huge_speed '{"human":[0,0],"robot":[1,1],"speed":1e999,'"$ok_tasks"'}' '1e999'
bad unknown_key '{"human":[0,0],"robot":[1,1],"colour":"red",'"$ok_tasks"'}' 'colour'
bad unknown_task_key '{"human":[0,0],"robot":[1,1],"tasks":[{"id":"a","type":"single","pos":[1,1],"w":2}]}' '"w"'
bad missing_key '{"human":[0,0],'"$ok_tasks"'}' 'robot'
bad no_tasks '{"human":[0,0],"robot":[1,1],"tasks":[]}' 'tasks'
bad coincident '{"human":[0,0],"robot":[1,1],"tasks":[{"id":"a","type":"single","pos":[1,1]},{"id":"b","type":"joint","pos":[1,1]}]}' 'coincides'
bad zero_speed '{"human":[0,0],"robot":[1,1],"speed":0,'"$ok_tasks"'}' 'speed'
bad negative_speed '{"human":[0,0],"robot":[1,1],"speed":-1,'"$ok_tasks"'}' 'speed'
bad duplicate_ids '{"human":[0,0],"robot":[1,1],"tasks":[{"id":"a","type":"single","pos":[1,1]},{"id":"a","type":"joint","pos":[2,2]}]}' 'duplicate'
bad empty_id '{"human":[0,0],"robot":[1,1],"tasks":[{"id":"","type":"single","pos":[1,1]}]}' 'id'
head -c 200 /dev/urandom >"$tmp/garbage.json"
expect 1 "$tmp/garbage.json: " allocate "$tmp/garbage.json"
expect 1 "$tmp/garbage.json: " layouts check "$tmp/garbage.json"
LC_ALL=C grep -q '[^[:print:]]' "$captured/err" && fail "allocate garbage.json: the message echoes binary bytes: $(od -c "$captured/err" | head -3)"
grep -q 'json.exception' "$captured/err" && fail "allocate garbage.json: the JSON library's text in the message: $err"
printf '{"human":[0,0],\n "robot":[1,1]\n  x' >"$tmp/syntax.json"
expect 1 "$tmp/syntax.json: not valid JSON \(syntax error at line 3, column 3, after " allocate "$tmp/syntax.json"
head -c 4096 /dev/zero >"$tmp/zeros.json"
expect 1 "$tmp/zeros.json: " allocate "$tmp/zeros.json"
expect 1 "$tmp/missing.json: cannot open file \(No such file" allocate "$tmp/missing.json"
expect 1 "$tmp/missing.json" layouts check "$tmp/missing.json"
mkdir "$tmp/dir.json"
expect 1 "$tmp/dir.json: is a directory" allocate "$tmp/dir.json"
expect 1 "$tmp/dir.json: is a directory" layouts check "$tmp/dir.json"

# Bad options: exit 2 naming the option and the value.
g=$examples/grid.json
expect 2 '--human-first: unknown task id "zz"' allocate $g --human-first zz
expect 2 '--robot-first: unknown task id "s9"' allocate $g --robot-first s9
expect 2 '--done: unknown task id "zz"' allocate $g --done s1,zz
expect 2 '--done: unknown task id ""' allocate $g --done ''
expect 2 '--done: all 6 tasks .* are done' allocate $g --done s1,s2,s3,j1,j2,j3
expect 2 '--human-first: task "s1" is done' allocate $g --human-first s1 --done s1
expect 2 '--human-pos: "1" is not a point' allocate $g --human-pos 1
expect 2 '--human-pos: "1,x" is not a point' allocate $g --human-pos 1,x
expect 2 '--human-pos: "1,2,3" is not a point' allocate $g --human-pos 1,2,3
expect 2 '--robot-pos: "nan,1" is not a point' allocate $g --robot-pos nan,1
expect 2 '--robot-pos: "1e999,1" is not a point' allocate $g --robot-pos 1e999,1
expect 2 '--robot-pos: ",1" is not a point' allocate $g --robot-pos ,1
expect 2 '--robot-pos: "\+-1,1" is not a point X,Y \("\+-1" is not a number\)' allocate $g --robot-pos +-1,1
expect 2 '--robot-pos: "\+,1" is not a point' allocate $g --robot-pos +,1
expect 2 '--human-pos: "1e999,1" is not a point X,Y \("1e999" is out of range\)' allocate $g --human-pos 1e999,1
for t in -1 0 nan inf 1e300; do
    expect 2 "--allocator-time-limit: .* must be" allocate $g --allocator-time-limit "$t"
done
# Bad options are reported before the file is read.
expect 2 '--allocator-time-limit' allocate "$tmp/missing.json" --allocator-time-limit -1

# Usage errors: exit 2.
expect 2 '' allocate
expect 2 '' allocate $g $g
expect 2 '' allocate $g --bogus
expect 2 '' allocate $g --solver foo
expect 2 '' allocate $g --allocator-time-limit abc
expect 2 '' allocate $g --allocator foo
expect 2 '' allocate $g --time-limit abc
expect 2 '' allocate $g --human-first
expect 2 '' layouts check
# The deprecated `hrc layout check` still works, with one line on stderr.
run layout check $examples/grid.json
checks=$((checks + 1))
[[ $rc == 0 && $out == *": ok (6 tasks"* && $err == "hrc: layout check is deprecated, use layouts check" ]] ||
    fail "layout check: exit $rc, stderr $err"
expect 2 '' frobnicate
expect 2 ''
expect 0 'hrc allocate|allocate' --help
expect 0 'LAYOUT|layout' allocate --help
expect 0 '^hrc [0-9]+\.[0-9]+\.[0-9]+' --version

finish
