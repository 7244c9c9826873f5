#!/usr/bin/env bash
# Checks the repository's references into its documentation:
#  1. every section sign in any text file (code comments, --help strings,
#     README.md, docs/, scripts) names a section of docs/model.md that exists,
#     one section sign per number ("S2, S3", not "S2, 3", S the section sign);
#  2. every relative Markdown link and image in README.md and docs/*.md points
#     to a file that exists and, for a link into a Markdown file with #anchor,
#     to a heading of that file (GitHub's anchors);
#  3. no file mentions the internal specification note by its old name.
# Every section sign in the repository is a citation of docs/model.md: the
# code and docs cite other documents by file name.
# Usage: bash check.sh [ROOT]   (default: the repository this script is in)
# Prints FILE:LINE: what is wrong, for every problem; exit 1 if any.
# Needs only bash, coreutils, grep and a POSIX awk (mawk is enough).
set -uo pipefail
export LC_ALL=C
# The section sign, spelt as bytes so that this file has none of its own.
sign=$'\302\247'

root=${1:-$(cd "$(dirname "$0")/../.." && pwd)}
cd "$root" || exit 2
[[ -f docs/model.md ]] || { echo "docs/model.md: missing"; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The files to check: tracked ones in a git checkout, else everything but
# build trees; text only (grep -I skips binary files).
if git rev-parse --is-inside-work-tree >/dev/null 2>&1 && [[ $(git rev-parse --show-toplevel) == "$(pwd -P)" ]]; then
    git ls-files -z --cached --others --exclude-standard | xargs -0 -r grep -Il '' -- 2>/dev/null >"$tmp/files"
else
    find . \( -name .git -o -name 'build*' -o -name out \) -prune -o -type f -print |
        sed 's|^\./||' | tr '\n' '\0' | xargs -0 -r grep -Il '' -- 2>/dev/null >"$tmp/files"
fi
sort -o "$tmp/files" "$tmp/files"

# The section numbers of docs/model.md: headings "## 2. Title", "### 2.3 Title".
awk '/^```/ { fence = !fence; next }
     !fence && /^#+ [0-9]+(\.[0-9]+)*\.? / {
         n = $2; sub(/\.$/, "", n); print n
     }' docs/model.md | sort -u >"$tmp/sections"
if [[ ! -s $tmp/sections ]]; then
    echo "docs/model.md: no numbered headings (## 1. Title, ### 1.1 Title) found"
    exit 1
fi

# GitHub's heading anchors of every Markdown file: lower case, every character
# but letters, digits, spaces, '-' and '_' dropped (byte-wise here: the UTF-8
# punctuation the docs use is dropped, other non-ASCII bytes kept), spaces to
# '-', repeats numbered -1, -2, ...
grep '\.md$' "$tmp/files" | while IFS= read -r f; do
    awk -v file="$f" '
        /^```/ { fence = !fence; next }
        !fence && /^#+ / {
            h = $0; sub(/^#+ +/, "", h); sub(/ +#* *$/, "", h)
            h = tolower(h)
            gsub(/\302\247|\302\260|\342\200[\223\224\230\231\234\235\246]|\303\227|\342\206\222/, "", h)
            s = ""
            for (i = 1; i <= length(h); i++) {
                c = substr(h, i, 1)
                if (c ~ /[a-z0-9_-]/ || c > "\177") s = s c
                else if (c == " ") s = s "-"
            }
            if (s in seen) { seen[s]++; s = s "-" seen[s] } else seen[s] = 0
            print file "#" s
        }' "$f"
done >"$tmp/anchors"

# Section signs and links, line by line. Out: "sec FILE LINE NUMBER",
# "list FILE LINE TEXT", "link FILE LINE TARGET", "old FILE LINE".
old_name='MODEL''\.md'
tr '\n' '\0' <"$tmp/files" | xargs -0 -r awk -v old="$old_name" '
    FNR == 1 { fence = 0; md = (FILENAME ~ /^(README\.md|docs\/[^\/]*\.md)$/) }
    index($0, "\302\247") {
        rest = $0
        while ((p = index(rest, "\302\247")) > 0) {
            rest = substr(rest, p + 2)
            if (match(rest, /^[0-9]+(\.[0-9]+)*/)) {
                num = substr(rest, 1, RLENGTH); sub(/\.$/, "", num)
                print "sec\t" FILENAME "\t" FNR "\t" num
                after = substr(rest, RLENGTH + 1)
                # "S2, 3" or "S2 and 3": a number without its own section sign.
                if (match(after, /^(,|, and| and|-|,? or) *[0-9]+(\.[0-9]+)*([,;:)]| and| or|$)/))
                {
                    t = substr(after, 1, RLENGTH); sub(/([,;:)]| and| or)$/, "", t)
                    print "list\t" FILENAME "\t" FNR "\t" "\302\247" num t
                }
            } else {
                print "sec\t" FILENAME "\t" FNR "\t"
            }
        }
    }
    $0 ~ old { print "old\t" FILENAME "\t" FNR }
    md && /^ *```/ { fence = !fence; next }
    md && !fence {
        line = $0
        gsub(/`[^`]*`/, "", line)  # links inside code spans are not links
        while (match(line, /\]\([^) ]+/)) {
            target = substr(line, RSTART + 2, RLENGTH - 2)
            line = substr(line, RSTART + RLENGTH)
            if (target ~ /^[a-zA-Z][a-zA-Z0-9+.-]*:/) continue  # http:, mailto:, ...
            print "link\t" FILENAME "\t" FNR "\t" target
        }
    }' >"$tmp/refs"

problems=0
report() {
    echo "$1"
    problems=$((problems + 1))
}

# Resolves a relative path against a directory: a/b/../c -> a/c.
normalise() {
    local IFS=/ part out=()
    for part in $1; do
        case $part in
            '' | .) ;;
            ..) [[ ${#out[@]} -gt 0 ]] && unset 'out[${#out[@]}-1]' ;;
            *) out+=("$part") ;;
        esac
    done
    local joined="${out[*]}"
    echo "${joined:-.}"
}

while IFS=$'\t' read -r kind file line what; do
    case $kind in
        sec)
            if [[ -z $what ]]; then
                report "$file:$line: a section sign without a section number (cite docs/model.md ${sign}N)"
            elif ! grep -qxF -- "$what" "$tmp/sections"; then
                report "$file:$line: cites docs/model.md ${sign}$what, which does not exist (its sections: $(tr '\n' ' ' <"$tmp/sections" | sed 's/ $//'))"
            fi
            ;;
        list)
            report "$file:$line: \"$what\": write a section sign before every section number (${sign}2, ${sign}3)"
            ;;
        old)
            report "$file:$line: mentions ${old_name//\\/}, which is not part of the repository (cite docs/model.md)"
            ;;
        link)
            path=${what%%#*}
            anchor=
            [[ $what == *"#"* ]] && anchor=${what#*#}
            dir=$(dirname "$file")
            if [[ -z $path ]]; then
                resolved=$file
            else
                resolved=$(normalise "$dir/$path")
            fi
            if [[ ! -e $resolved ]]; then
                report "$file:$line: link to $what: no such file $resolved"
            elif [[ -n $anchor && $resolved == *.md ]] && ! grep -qxF -- "$resolved#$anchor" "$tmp/anchors"; then
                report "$file:$line: link to $what: $resolved has no heading with anchor #$anchor"
            fi
            ;;
    esac
done <"$tmp/refs"

if ((problems > 0)); then
    echo "check.sh: $problems problem(s) in the references to docs/model.md and the Markdown links"
    exit 1
fi
echo "check.sh: $(grep -c '^sec' "$tmp/refs") section citations and $(grep -c '^link' "$tmp/refs") Markdown links ok ($(wc -l <"$tmp/files") files)"
