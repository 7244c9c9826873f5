#!/usr/bin/env bash
# The numbered examples are the documentation, so they are tested as a user
# would build them (ctest package.examples):
#  (a) against the installed package: cmake --install, then examples/CMakeLists.txt
#      with find_package(hrc); every example runs and succeeds (04 on the
#      installed stimuli under share/hrc/layouts/paper);
#  (b) header-only, the ones that need only hrc::hrc: the plain compiler command
#      of their first lines, no CMake, and the same output as (a).
# Usage: bash examples.sh SOURCE_DIR BINARY_DIR
set -euo pipefail

src=$(realpath "$1")
bin=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
jobs=$(nproc)
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$bin/CMakeCache.txt")
cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$bin/CMakeCache.txt")

echo "== (a) examples against the installed package"
cmake --install "$bin" --prefix "$tmp/prefix" >"$tmp/install.log"
cmake -S "$src/examples" -B "$tmp/a" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE="${build_type:-Release}" \
    >"$tmp/a.log" || { cat "$tmp/a.log"; exit 1; }
cmake --build "$tmp/a" -j"$jobs"
for example in 01_allocate_layout 02_infer_goal 03_online_replanning 05_own_human_model; do
    echo "-- $example"
    "$tmp/a/$example" | tee "$tmp/$example.a.out"
done
echo "-- 04_own_robot_policy on the installed stimuli"
"$tmp/a/04_own_robot_policy" "$tmp/prefix/share/hrc/layouts/paper" | tee "$tmp/04.out"
grep -q '^patient ' "$tmp/04.out"

echo "== (b) header-only, with the plain compiler command"
for example in 01_allocate_layout 02_infer_goal 03_online_replanning; do
    echo "-- $example"
    # The command each example's header shows, with the source tree's headers;
    # it is the same command for all three, so 01 and 02 are compiled without
    # optimisation (a third of the time; the output must be the same all the same).
    optimise=-O2
    [[ $example == 03_online_replanning ]] || optimise=-O0
    # shellcheck disable=SC2046 # pkg-config gives several flags
    (cd "$src" && "${cxx:-c++}" -std=c++20 $optimise -I include $(pkg-config --cflags eigen3) "examples/$example.cpp" \
        -o "$tmp/$example.h")
    "$tmp/$example.h" >"$tmp/$example.b.out"
    cmp "$tmp/$example.a.out" "$tmp/$example.b.out" ||
        { echo "FAIL: $example prints differently header-only"; diff "$tmp/$example.a.out" "$tmp/$example.b.out"; exit 1; }
done
echo "examples: all ran; header-only output identical"
