#!/usr/bin/env bash
# CLI tests of `hrc trajectory` and `hrc infer`: paths end exactly on the
# target at the exact arrival time, trajectory | infer converges to the target,
# a hand-computed case end to end, and robustness against malformed input.
# Usage: bash inference.sh HRC_BINARY SOURCE_DIR   (ctest runs it as cli.inference)
source "$(dirname "$0")/lib.bash" "$@"
cd "$src"
near_tolerance=1e-12

# rows_sum_to_one FILE: every data row's probability columns (5 .. NF-1) sum to 1.
rows_sum_to_one() {
    awk -F, 'NR > 1 { s = 0; for (i = 5; i < NF; ++i) { if ($i < 0) exit 1; s += $i }
                      if (s < 1 - 1e-12 || s > 1 + 1e-12) exit 1 }' "$1"
}

# column FILE NAME: the values of the column NAME of a CSV file with a header.
column() {
    awk -F, -v name="$2" 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == name) c = i; next } c { print $c }' "$1"
}

g=data/layouts/examples/grid.json  # human at (1,2); s1 (1,5), s2 (9,5), s3 (5,5), j1 (5,8), j2 (5,2), j3 (9,8)

# --- hrc trajectory ------------------------------------------------------------
# Straight from the human start to s1, 3 units at speed 1: t = 0, 0.05, ..., 3.
expect 0 '^t,x,y$' trajectory $g --to s1 --side none
check "trajectory --side none: 62 lines" test "$(wc -l <<<"$out")" -eq 62
check "trajectory --side none: starts at the human start" test "$(sed -n 2p <<<"$out")" = "0,1,2"
check "trajectory --side none: row 3 is t = 0.1 at (1, 2.1)" test "$(sed -n 4p <<<"$out")" = "0.1,1,2.1"
check "trajectory --side none: ends at t = 3 exactly on s1" test "$(tail -n 1 <<<"$out")" = "3,1,5"
# --bezier-b 0 is straight too; --b is its deprecated spelling.
expect 0 '^3,1,5$' trajectory $g --to s1 --bezier-b 0
expect 0 '^3,1,5$' trajectory $g --to s1 --b 0
check "--b: one deprecation line" test "$err" = "hrc: --b is deprecated, use --bezier-b"
expect 2 '' trajectory $g --to s1 --b 0 --bezier-b 0

# Curved (default: left, a = 0.25, b = 0.35): the last row is the exact arrival on
# the target, the same whatever dt.
expect 0 '' trajectory $g --to s2
cp "$captured/out" "$tmp/s2.csv"
last=$(tail -n 1 "$tmp/s2.csv")
check "trajectory --to s2: ends exactly on s2 ($last)" test "${last#*,}" = "9,5"
arrival=${last%%,*}
# The curve is longer than the chord (sqrt(73) = 8.544...) and shorter than the control polygon.
check "trajectory --to s2: arrival $arrival is beyond the chord" awk -v t="$arrival" 'BEGIN { exit !(t > 8.5440037453 && t < 10.5) }'
for dt in 0.013 0.5 1 100; do
    expect 0 '' trajectory $g --to s2 --dt $dt
    check "trajectory --dt $dt: last row $(tail -n 1 <<<"$out"), expected $last" test "$(tail -n 1 <<<"$out")" = "$last"
done
# Left first veers to the left of the direction of travel (cross > 0), right to the right.
side_of_row2() {  # the sign of cross(target - start, p - start) at the first sample after the start
    awk -F, -v tx="$1" -v ty="$2" 'NR == 2 { sx = $2; sy = $3 } NR == 3 { c = (tx - sx) * ($3 - sy) - (ty - sy) * ($2 - sx); print (c > 0 ? "left" : c < 0 ? "right" : "none") }'
}
expect 0 '' trajectory $g --to s2 --side left
check "trajectory --side left veers left" test "$(side_of_row2 9 5 <<<"$out")" = left
expect 0 '' trajectory $g --to s2 --side right
check "trajectory --side right veers right" test "$(side_of_row2 9 5 <<<"$out")" = right
# Constant speed: consecutive samples are at most V dt apart and nearly exactly so.
check "trajectory: samples dt apart along the path" awk -F, 'NR > 2 && prev { d = sqrt(($2 - x) ^ 2 + ($3 - y) ^ 2); dt = $1 - t
    if (d > dt + 1e-9 || d < dt * (1 - 1e-3)) exit 1 } NR > 1 { x = $2; y = $3; t = $1; prev = 1 }' "$tmp/s2.csv"
# --from overrides the start; a start on the target is a single row.
expect 0 '^0,-1,2$' trajectory $g --to s1 --from -1,2 --side none
check "trajectory --from -1,2: ends at t = 3.6055512754639891" test "$(tail -n 1 <<<"$out")" = "3.605551275463989,1,5"
expect 0 '^t,x,y'$'\n''0,1,5$' trajectory $g --to s1 --from 1,5
check "trajectory from the target: one row" test "$(wc -l <<<"$out")" -eq 2
# Speed 2 halves the time.
sed 's/"speed": 1.0/"speed": 2.0/' $g >"$tmp/fast.json"
expect 0 '^1.5,1,5$' trajectory "$tmp/fast.json" --to s1 --side none

# --- trajectory | infer ----------------------------------------------------------
# Walking to each task makes it the MAP before arrival and near-certain at the end.
# belief_problems WALK BELIEF ID FROM: one line per violated property (awk, one process).
belief_problems() {
    awk -F, -v id="$3" -v from="$4" '
        NR == FNR { walk[FNR] = $0; nwalk = FNR; next }
        FNR == 1 { for (i = 1; i <= NF; ++i) if ($i == id) col = i; next }
        {
            step = FNR - 2
            if ($1 != step) print "row " step ": step " $1
            if ($2 "," $3 "," $4 != walk[FNR]) print "row " step ": t,x,y " $2 "," $3 "," $4 " differ from the input " walk[FNR]
            s = 0
            for (i = 5; i < NF; ++i) {
                if ($i < 0) print "row " step ": negative probability " $i
                if (step == 0 && $i != "0.16666666666666666") print "row 0: " $i " is not 1/6"
                s += $i
            }
            if (s < 1 - 1e-12 || s > 1 + 1e-12) print "row " step ": probabilities sum to " s
            if (step == 0 && $NF != "s1") print "row 0: the uniform tie goes to " $NF ", not s1"
            map[step] = $NF; p = $col; last = $0; rows = step + 1
        }
        END {
            if (rows != nwalk - 1) print rows " rows for " nwalk - 1 " observations"
            if (map[rows - 1] != id) print "the MAP at arrival is " map[rows - 1] ": " last
            if (!(p > 0.5)) print "P(" id ") = " p " at arrival"
            for (k = 0; k < rows; ++k) if (k >= from * (rows - 1) && map[k] != id) { print "MAP " map[k] " at step " k " of " rows - 1; break }
        }' "$1" "$2" 2>&1
}
for id in s1 s2 s3 j1 j2 j3; do
    for side in left right none; do
        "$hrc" trajectory $g --to $id --side $side >"$tmp/walk.csv" 2>"$tmp/err" || fail "trajectory --to $id: $(cat "$tmp/err")"
        stdin="$tmp/walk.csv"
        expect 0 "^step,t,x,y,s1,s2,s3,j1,j2,j3,map\$" infer $g --trajectory -
        stdin=/dev/null
        printf '%s\n' "$out" >"$tmp/belief.csv"
        # The MAP is the target over the last 30% of a straight walk and the last 15%
        # of a curved one (measured: from 0% to 60% and to 79% of the way on this
        # layout; the right-hand curve to j3 passes s2 on the way).
        from=$([[ $side == none ]] && echo 0.7 || echo 0.85)
        problems=$(belief_problems "$tmp/walk.csv" "$tmp/belief.csv" $id $from)
        check "infer $id $side: $problems" test -z "$problems"
    done
done
# From a file too, and with the t column anywhere plus extra columns (infer's own output).
"$hrc" trajectory $g --to j3 >"$tmp/walk.csv"
expect 0 ',j3$' infer $g --trajectory "$tmp/walk.csv"
printf '%s\n' "$out" >"$tmp/belief.csv"
expect 0 ',j3$' infer $g --trajectory "$tmp/belief.csv"

# beta = 0: observations carry no information, every row is uniform, MAP the first task.
expect 0 '' infer $g --trajectory "$tmp/walk.csv" --beta 0
check "infer --beta 0: uniform throughout" awk -F, 'NR > 1 { for (i = 5; i < NF; ++i) if ($i != "0.16666666666666666") exit 1; if ($NF != "s1") exit 1 }' <<<"$out"

# --- The hand-computed case of tests/test_inference.cpp, end to end -------------
# Goals g0 = (2,0), g1 = (0,2); K = 4; (0,0) -> (0.5,0.1) -> (1,0.3).
printf '{"human":[0,0],"robot":[5,5],"tasks":[{"id":"g0","type":"single","pos":[2,0]},{"id":"g1","type":"joint","pos":[0,2]}]}\n' >"$tmp/two.json"
printf 't,x,y\n0,0,0\n0.5,0.5,0.1\n1,1,0.3\n' >"$tmp/two.csv"
expect 0 '^step,t,x,y,g0,g1,map$' infer "$tmp/two.json" --trajectory "$tmp/two.csv" --headings 4
row1=$(sed -n 3p <<<"$out")
row2=$(sed -n 4p <<<"$out")
IFS=, read -r _ _ _ _ p0 p1 map <<<"$row1"
check "hand case step 1: P(g0) = $p0, expected 0.6920937555127517" near "$p0" 0.6920937555127517
check "hand case step 1: MAP $map" test "$map" = g0
IFS=, read -r _ _ _ _ p0 p1 map <<<"$row2"
check "hand case step 2: P(g0) = $p0, expected 0.8395919681543574" near "$p0" 0.8395919681543574
check "hand case step 2: P(g1) = $p1, expected 0.16040803184564245" near "$p1" 0.16040803184564245
# A zero-length step changes nothing; a single row is the prior alone.
printf 't,x,y\n0,0,0\n0.5,0.5,0.1\n0.7,0.5,0.1\n' >"$tmp/stay.csv"
expect 0 '' infer "$tmp/two.json" --trajectory "$tmp/stay.csv" --headings 4
check "zero step: rows 1 and 2 equal" test "$(sed -n 3p <<<"$out" | cut -d, -f5-)" = "$(sed -n 4p <<<"$out" | cut -d, -f5-)"
printf 't,x,y\n0,3,3\n' >"$tmp/one.csv"
expect 0 '^0,0,3,3,0.5,0.5,g0$' infer "$tmp/two.json" --trajectory "$tmp/one.csv"

# --- RFC 4180: R's write.csv (quoted header, row names), CRLF, a BOM -----------
"$hrc" trajectory $g --to j3 >"$tmp/walk.csv"
expect 0 '' infer $g --trajectory "$tmp/walk.csv"
plain=$out
awk -F, 'NR == 1 { print "\"\",\"t\",\"x\",\"y\""; next } { print "\"" NR - 1 "\"," $0 }' "$tmp/walk.csv" >"$tmp/rcsv.csv"
expect 0 '' infer $g --trajectory "$tmp/rcsv.csv"
check "infer: R's write.csv file gives the same beliefs" test "$out" = "$plain"
sed 's/$/\r/' "$tmp/walk.csv" >"$tmp/crlf.csv"
expect 0 '' infer $g --trajectory "$tmp/crlf.csv"
check "infer: a CRLF file gives the same beliefs" test "$out" = "$plain"
{ printf '\xef\xbb\xbf'; cat "$tmp/walk.csv"; } >"$tmp/bom.csv"
expect 0 '' infer $g --trajectory "$tmp/bom.csv"
check "infer: a file with a BOM gives the same beliefs" test "$out" = "$plain"

# --- Bad trajectory CSV: exit 1, one line naming the file and the line --------
bad_csv() {  # NAME CONTENT PATTERN: PATTERN follows the file name in the message
    printf '%b' "$2" >"$tmp/$1.csv"
    expect 1 "^hrc: $tmp/$1.csv$3" infer $g --trajectory "$tmp/$1.csv"
}
bad_csv empty '' ': empty'
bad_csv header_only 't,x,y\n' ': no data rows'
bad_csv blank_lines '\n\n  \n' ': empty'
bad_csv missing_y 't,x\n0,1\n' ':1: .*"y"'
bad_csv missing_t 'x,y\n1,2\n' ':1: .*"t"'
bad_csv not_number 't,x,y\n0,1,2\n0.05,1,abc\n' ':3: column y: "abc" is not a number'
bad_csv trailing 't,x,y\n0,1,2x\n' ':2: column y: "2x" is not a number'
bad_csv empty_field 't,x,y\n0,,2\n' ':2: column x: "" is not a number'
bad_csv nan 't,x,y\n0,1,2\n0.05,nan,2\n' ':3: column x: "nan" is not finite'
bad_csv inf 't,x,y\n0,1,2\n0.05,1,-inf\n' ':3: column y: "-inf" is not finite'
bad_csv huge 't,x,y\n0,1e999,2\n' ':2: column x: "1e999" is not finite'
bad_csv short_row 't,x,y\n0,1,2\n0.05,1\n' ':3: expected 3 fields'
bad_csv long_row 't,x,y\n0,1,2,3\n' ':2: expected 3 fields'
bad_csv backwards 't,x,y\n1,1,2\n0.5,1,2\n' ':3: t = 0.5 is less than'
bad_csv open_quote 't,x,y\n0,"1,2\n' ':2: a quoted field is not closed'
bad_csv stray_quote 't,x,y\n0,1"5,2\n' ':2: a quote inside the unquoted field'
bad_csv binary_header '\x01\x02\xfft,x\n' ':1: header "\\x01\\x02\\xfft,x" has no column'
head -c 300 /dev/urandom >"$tmp/garbage.csv"
expect 1 "$tmp/garbage.csv" infer $g --trajectory "$tmp/garbage.csv"
check "infer garbage.csv: no binary bytes in the message" bash -c "! LC_ALL=C grep -q '[^[:print:]]' '$captured/err'"
expect 1 "$tmp/missing.csv: cannot open the trajectory file \(No such file or directory\)" infer $g --trajectory "$tmp/missing.csv"
mkdir "$tmp/dir.csv"
expect 1 "$tmp/dir.csv" infer $g --trajectory "$tmp/dir.csv"
printf 't,x,y\n0,1,2\nzz,1,2\n' >"$tmp/stdin.csv"
stdin="$tmp/stdin.csv"
expect 1 '<stdin>:3: column t: "zz" is not a number' infer $g --trajectory -
stdin=/dev/null
expect 1 "$tmp/nolayout.json" infer "$tmp/nolayout.json" --trajectory "$tmp/two.csv"

# --- Bad options: usage errors, exit 2 -------------------------------------------
for v in -1 nan inf; do expect 2 'beta' infer $g --trajectory "$tmp/two.csv" --beta $v; done
for v in 0 1 1.5 -0.1 nan; do expect 2 'gamma' infer $g --trajectory "$tmp/two.csv" --gamma $v; done
expect 2 'utility' infer $g --trajectory "$tmp/two.csv" --utility nan
expect 2 'cost' infer $g --trajectory "$tmp/two.csv" --cost inf
for v in 2 0 -5 100000000; do expect 2 'headings' infer $g --trajectory "$tmp/two.csv" --headings $v; done
# Bad options are reported before any file is read.
expect 2 'gamma' infer "$tmp/nolayout.json" --trajectory "$tmp/missing.csv" --gamma 2
expect 2 '--to: .* has no task with id "zz"' trajectory $g --to zz
for v in 0 -1 nan inf; do expect 2 '--dt' trajectory $g --to s1 --dt $v; done
expect 1 '10\^7 rows' trajectory $g --to s1 --dt 1e-9
for v in -0.1 1.5 nan; do expect 2 'parameter a' trajectory $g --to s1 --bezier-a $v; done
for v in -1 inf; do expect 2 'parameter b' trajectory $g --to s1 --bezier-b $v; done
expect 2 '--from: "1" is not a point' trajectory $g --to s1 --from 1
expect 2 '--from: "1,x" is not a point' trajectory $g --to s1 --from 1,x
expect 2 '--from: "1,2,3" is not a point' trajectory $g --to s1 --from 1,2,3
expect 2 '--from: "nan,1" is not a point' trajectory $g --to s1 --from nan,1
expect 2 '--from: "1e999,1" is not a point X,Y \("1e999" is out of range\)' trajectory $g --to s1 --from 1e999,1
expect 2 '--from: "\+-1,1" is not a point' trajectory $g --to s1 --from +-1,1
expect 1 "$tmp/nolayout.json" trajectory "$tmp/nolayout.json" --to s1

# Usage errors: exit 2.
expect 2 '' infer
expect 2 '' infer $g
expect 2 '' infer $g --trajectory
expect 2 '' infer $g --trajectory "$tmp/two.csv" --headings 2.5
expect 2 '' infer $g --trajectory "$tmp/two.csv" --beta abc
expect 2 '' infer $g --trajectory "$tmp/two.csv" --bogus
expect 2 '' trajectory
expect 2 '' trajectory $g
expect 2 '' trajectory $g --to s1 --side up
expect 2 '' trajectory $g --to s1 --dt abc
expect 0 'trajectory' infer --help
expect 0 '--side' trajectory --help

finish
