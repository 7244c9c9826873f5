#!/usr/bin/env bash
# hrc as a dependency, both ways (ctest runs it as package.consumer):
#  (a) cmake --install the build tree, then find_package(hrc CONFIG) from the prefix;
#  (b) add_subdirectory(hrc source), where hrc's tests, apps and benchmarks stay out.
# Usage: bash run.sh SOURCE_DIR BINARY_DIR
set -euo pipefail

src=$(realpath "$1")
bin=$(realpath "$2")
here=$(dirname "$(realpath "$0")")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
layout=$src/data/layouts/examples/grid.json
jobs=$(nproc)
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$bin/CMakeCache.txt")
with_glpk=$(sed -n 's/^HRC_WITH_GLPK:[A-Z]*=//p' "$bin/CMakeCache.txt")

echo "== (a) installed package: find_package(hrc CONFIG)"
cmake --install "$bin" --prefix "$tmp/prefix" >"$tmp/install.log"
test -f "$tmp/prefix/lib/cmake/hrc/hrcConfig.cmake" || test -f "$tmp/prefix/lib64/cmake/hrc/hrcConfig.cmake"
test -f "$tmp/prefix/include/hrc/allocation.hpp"
cmake -S "$here" -B "$tmp/a" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE="${build_type:-Release}" >"$tmp/a.log" ||
    { cat "$tmp/a.log"; exit 1; }
cmake --build "$tmp/a" -j"$jobs"
"$tmp/a/consumer" "$layout" 18 | tee "$tmp/a.out"
if [[ ${with_glpk^^} == ON ]]; then
    grep -q '^milp: ' "$tmp/a.out" || { echo "hrc was built with GLPK, but the installed hrc::glpk is missing"; exit 1; }
fi

echo "== (b) add_subdirectory(hrc)"
# No build type: no optimisation, the quickest compile of the whole library.
cmake -S "$here" -B "$tmp/b" -DHRC_SOURCE_DIR="$src" -DCMAKE_BUILD_TYPE= -DHRC_WITH_GLPK="${with_glpk:-ON}" \
    >"$tmp/b.log" || { cat "$tmp/b.log"; exit 1; }
cmake --build "$tmp/b" -j"$jobs" --target consumer
"$tmp/b/consumer" "$layout" 18
if find "$tmp/b" -name 'hrc_tests' -o -name 'hrc_bench' -o -name 'CTestTestfile.cmake' | grep -q .; then
    echo "hrc as a subproject built or registered its own tests"
    exit 1
fi
echo "package.consumer: 2 passed, 0 failed"
