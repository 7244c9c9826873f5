#!/usr/bin/env bash
# hrc header-only (ctest package.header_only): the umbrella header with a plain
# compiler command, no CMake and no hrc library, Eigen found by pkg-config:
#   c++ -std=c++20 -I include $(pkg-config --cflags eigen3) file.cpp
# nlohmann/json.hpp and glpk.h are made empty (their include guards defined),
# so a core header that reaches for either fails to compile here. Two
# translation units, so a definition that is not inline fails to link.
# The output is kept in OUTPUT when given: package.consumer compares the
# installed, precompiled core's with it.
# Usage: bash header_only.sh SOURCE_DIR [CXX [OUTPUT]]
set -euo pipefail

src=$(realpath "$1")
cxx=${2:-c++}
output=${3:-}
here=$(dirname "$(realpath "$0")")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

command -v pkg-config >/dev/null || { echo "FAIL: pkg-config is not installed: run scripts/setup"; exit 1; }
eigen=$(pkg-config --cflags eigen3) || { echo "FAIL: pkg-config finds no eigen3"; exit 1; }
# shellcheck disable=SC2086 # eigen holds several flags
"$cxx" -std=c++20 -O1 -Wall -Wextra -Wpedantic -Wshadow -Werror -I "$src/include" $eigen \
    -DINCLUDE_NLOHMANN_JSON_HPP_ -DGLPK_H \
    "$here/header_only.cpp" "$here/header_only_second.cpp" -o "$tmp/header_only"
"$tmp/header_only" | tee "$tmp/out.txt"
grep -q '^all passed$' "$tmp/out.txt"
[[ -z $output ]] || cp "$tmp/out.txt" "$output"
echo "package.header_only: 1 passed, 0 failed"
