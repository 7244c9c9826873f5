#!/usr/bin/env bash
# The documentation's references hold (ctest docs.citations): check.sh passes
# on the repository, and it fails, naming file, line and culprit, on a copy of
# docs/model.md with broken citations, links and the old note's name planted
# in files beside it.
# Usage: bash citations.sh SOURCE_DIR
set -uo pipefail
export LC_ALL=C

src=$(realpath "${1:?usage: citations.sh SOURCE_DIR}")
check="$src/tests/docs/check.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sign=$'\302\247'  # the section sign, as bytes: this file cites nothing itself
failures=0
fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}

# 1. The repository itself.
if ! bash "$check" "$src" >"$tmp/repo.out" 2>&1; then
    cat "$tmp/repo.out"
    fail "check.sh finds problems in the repository (above)"
else
    cat "$tmp/repo.out"
fi

# 2. A small tree that is correct: it must pass (the checker is not always failing).
good="$tmp/good"
mkdir -p "$good/docs" "$good/src"
cp "$src/docs/model.md" "$good/docs/model.md"
# The other pages model.md links to, reduced to their headings (the anchors).
for f in "$src"/docs/*.md; do
    [[ $(basename "$f") == model.md ]] || grep '^#' "$f" >"$good/docs/$(basename "$f")"
done
printf '# Readme\n\nSee [the model](docs/model.md#2-time-and-motion) and docs/model.md %s2.6, %s5.4.\n' \
    "$sign" "$sign" >"$good/README.md"
printf '// Timing (docs/model.md %s5.3), lists (docs/model.md %s2, %s3 and %s7).\n' \
    "$sign" "$sign" "$sign" "$sign" >"$good/src/a.cpp"
printf '# Notes\n\n[up](../README.md), [self](#notes), `[not a link](nowhere.md)`\n' >"$good/docs/notes.md"
if ! bash "$check" "$good" >"$tmp/good.out" 2>&1; then
    cat "$tmp/good.out"
    fail "check.sh rejects a correct tree"
fi

# 3. A broken tree: every kind of problem, each reported with file and line.
bad="$tmp/bad"
cp -r "$good" "$bad"
printf 'int x;\n\n// the allocator (docs/model.md %s42)\n' "$sign" >"$bad/src/b.cpp"
printf '// a list without signs (docs/model.md %s2, 3, 6)\n' "$sign" >"$bad/src/c.cpp"
printf '# Other\n\ntext\n[gone](missing.md) and ![pic](img/none.svg)\n[anchor](../README.md#no-such-heading)\nsee docs/model.md %s5.99\n' \
    "$sign" >"$bad/docs/other.md"
printf 'specified in ../shared/%s\n' "MODEL"".md" >"$bad/src/d.txt"
if bash "$check" "$bad" >"$tmp/bad.out" 2>&1; then
    cat "$tmp/bad.out"
    fail "check.sh passes a tree with broken references"
fi
expect() {  # expect PATTERN DESCRIPTION: the broken tree's report has a line matching PATTERN (grep -E)
    if grep -qE -- "$1" "$tmp/bad.out"; then
        echo "ok: reports $2"
    else
        fail "check.sh does not report $2 (no line matching $1)"
    fi
}
expect "^src/b\.cpp:3: cites docs/model\.md ${sign}42, which does not exist" "a missing section with file and line"
expect "^docs/other\.md:6: cites docs/model\.md ${sign}5\.99, which does not exist" "a missing subsection in a Markdown file"
expect "^src/c\.cpp:1: \"${sign}2, 3\": write a section sign" "a number without its section sign"
expect "^docs/other\.md:4: link to missing\.md: no such file docs/missing\.md" "a link to a missing file"
expect "^docs/other\.md:4: link to img/none\.svg: no such file docs/img/none\.svg" "an image that does not exist"
expect "^docs/other\.md:5: link to \.\./README\.md#no-such-heading: README\.md has no heading" "a link to a missing heading"
expect "^src/d\.txt:1: mentions MODEL\.md" "the old note's name"
n=$(grep -cE '^[^ ]+:[0-9]+: ' "$tmp/bad.out")
[[ $n -eq 7 ]] || { cat "$tmp/bad.out"; fail "expected 7 problems in the broken tree, got $n"; }

if ((failures > 0)); then
    echo "docs.citations: $failures failure(s)"
    exit 1
fi
echo "docs.citations: ok"
