#!/usr/bin/env bash
# hrc as a dependency (ctest runs it as package.consumer and, with --shared,
# package.consumer_shared):
#  (a) cmake --install the build tree, then find_package(hrc CONFIG) from the
#      prefix: the consumer (hrc::hrc, hrc::io, hrc::glpk) and consumer_core
#      (hrc::hrc alone) whose output must equal the header-only build's; the
#      shipped layouts are installed under share/hrc/layouts;
#  (b) add_subdirectory(hrc source), where hrc's tests, apps and benchmarks stay out.
# With --shared, (a) on a fresh build of hrc's libraries with
# BUILD_SHARED_LIBS=ON instead of the given build tree, without the
# header-only build (the installed headers are the same). With
# HRC_TEST_SHARED_CLI=1 (scripts/test --shared-cli) also the CLI, which must
# then run from the prefix (its RPATH) and read the installed stimuli: the
# CLI's build is most of this test's time, so CI leaves it out.
# Usage: bash run.sh SOURCE_DIR BINARY_DIR [--shared]
set -euo pipefail

src=$(realpath "$1")
bin=$(realpath "$2")
shared=${3:-}
here=$(dirname "$(realpath "$0")")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
layout=$src/data/layouts/examples/grid.json
jobs=$(nproc)
build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$bin/CMakeCache.txt")
with_glpk=$(sed -n 's/^HRC_WITH_GLPK:[A-Z]*=//p' "$bin/CMakeCache.txt")
cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$bin/CMakeCache.txt")

if [[ $shared == --shared ]]; then
    echo "== hrc with BUILD_SHARED_LIBS=ON"
    # No build type: no optimisation, the quickest compile of the whole library.
    apps=OFF
    [[ ${HRC_TEST_SHARED_CLI:-0} == 1 ]] && apps=ON
    # A unity build (what is exported does not depend on it): half the compile time.
    cmake -S "$src" -B "$tmp/shared" -DBUILD_SHARED_LIBS=ON -DCMAKE_BUILD_TYPE= -DHRC_BUILD_TESTS=OFF \
        -DHRC_BUILD_BENCHMARKS=OFF -DHRC_BUILD_APPS=$apps -DHRC_WITH_GLPK="${with_glpk:-ON}" \
        -DCMAKE_UNITY_BUILD=ON >"$tmp/shared.log" ||
        { cat "$tmp/shared.log"; exit 1; }
    # The libraries, and with the apps the CLI (which depends on all three); not the study's test client.
    if [[ $apps == ON ]]; then
        cmake --build "$tmp/shared" -j"$jobs" --target hrc_cli
    else
        cmake --build "$tmp/shared" -j"$jobs"
    fi
    bin=$tmp/shared
    build_type=
fi

echo "== (a) installed package: find_package(hrc CONFIG)"
cmake --install "$bin" --prefix "$tmp/prefix" >"$tmp/install.log"
test -f "$tmp/prefix/lib/cmake/hrc/hrcConfig.cmake" || test -f "$tmp/prefix/lib64/cmake/hrc/hrcConfig.cmake"
test -f "$tmp/prefix/include/hrc/allocation.hpp"
test -f "$tmp/prefix/include/hrc/impl/layout_inl.hpp"
diff -r "$src/data/layouts" "$tmp/prefix/share/hrc/layouts"
test -f "$tmp/prefix/share/hrc/layouts/paper/candidate-011.json"
if [[ $shared == --shared ]]; then
    ls "$tmp"/prefix/lib*/libhrc.so "$tmp"/prefix/lib*/libhrc_io.so >/dev/null
    if [[ ${HRC_TEST_SHARED_CLI:-0} == 1 ]]; then
        # The installed CLI runs from its prefix (RPATH) and reads the installed stimuli.
        "$tmp/prefix/bin/hrc" --version
        "$tmp/prefix/bin/hrc" layouts check "$tmp"/prefix/share/hrc/layouts/paper/candidate-*.json >/dev/null
        echo "the installed CLI runs on the installed shared libraries"
    fi
fi
# The Python module (-DHRC_PYTHON=ON, docs/python.md): `import hrc` from the
# prefix, the shipped stimuli found there (not in the source tree).
if [[ $(sed -n 's/^HRC_PYTHON:[A-Z]*=//p' "$bin/CMakeCache.txt") == ON ]]; then
    python=$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$bin/CMakeCache.txt")
    site=$tmp/prefix/$(sed -n 's/^HRC_PYTHON_INSTALL_DIR:[A-Z]*=//p' "$bin/CMakeCache.txt")
    (cd "$tmp" && env -u HRC_DATA_DIR PYTHONPATH="$site" "$python" -c "
import hrc, hrc.env, os
assert hrc.stimuli_dir().startswith(os.path.realpath('$tmp/prefix')), hrc.stimuli_dir()
r = hrc.simulate(hrc.stimulus('candidate-011'), 'bayesian', seed=7)
obs, info = hrc.env.Collaboration(seed=1).reset()
print('python: import hrc from', os.path.dirname(hrc.__file__), '->', r['status'], r['completion_time'],
      '; env:', info['layout'], round(info['optimal_makespan'], 3))
") || { echo "FAIL: import hrc from the installed prefix"; exit 1; }
fi
cmake -S "$here" -B "$tmp/a" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE="${build_type:-Release}" >"$tmp/a.log" ||
    { cat "$tmp/a.log"; exit 1; }
cmake --build "$tmp/a" -j"$jobs"
"$tmp/a/consumer" "$layout" 18 | tee "$tmp/a.out"
if [[ ${with_glpk^^} == ON ]]; then
    grep -q '^milp: ' "$tmp/a.out" || { echo "hrc was built with GLPK, but the installed hrc::glpk is missing"; exit 1; }
fi
"$tmp/a/consumer_core" >"$tmp/core.out" || { cat "$tmp/core.out"; exit 1; }
if [[ $shared == --shared ]]; then
    echo "package.consumer_shared: 1 passed, 0 failed"
    exit 0
fi
# The same program header-only (package.header_only, this test's fixture, ran
# it and kept its output): the same output, bit for bit.
# The installed headers are the source tree's (but the study's, not installed), so that build stands for them too.
diff -r -x study "$src/include/hrc" "$tmp/prefix/include/hrc" || { echo "FAIL: the installed headers differ from include/hrc"; exit 1; }
header_only_out=$bin/header_only.out
[[ -s $header_only_out ]] || { echo "FAIL: no $header_only_out: package.header_only did not run"; exit 1; }
cmp "$tmp/core.out" "$header_only_out" || { diff "$tmp/core.out" "$header_only_out"; exit 1; }
echo "consumer_core: the precompiled and the header-only core agree"

echo "== (b) add_subdirectory(hrc)"
# No build type: no optimisation, the quickest compile of the whole library.
cmake -S "$here" -B "$tmp/b" -DHRC_SOURCE_DIR="$src" -DCMAKE_BUILD_TYPE= -DHRC_WITH_GLPK="${with_glpk:-ON}" \
    -DCMAKE_UNITY_BUILD=ON >"$tmp/b.log" || { cat "$tmp/b.log"; exit 1; }
# The core's program only: compiling hrc::io and hrc::glpk once more at -O0
# would test nothing that (a) does not (tests/consumer/CMakeLists.txt checks
# that the subproject defines them).
cmake --build "$tmp/b" -j"$jobs" --target consumer_core
"$tmp/b/consumer_core" >"$tmp/b.out" || { cat "$tmp/b.out"; exit 1; }
grep -q '^all passed$' "$tmp/b.out" || { cat "$tmp/b.out"; exit 1; }
if find "$tmp/b" -name 'hrc_tests' -o -name 'hrc_bench' -o -name 'CTestTestfile.cmake' | grep -q .; then
    echo "hrc as a subproject built or registered its own tests"
    exit 1
fi
echo "package.consumer: 2 passed, 0 failed"
