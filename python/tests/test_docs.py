"""The Python snippets of docs/python.md and README.md, run as written (issue 34, item 9): every ```python
block of a file, in order, in one namespace, in a fresh interpreter in an empty folder; what each prints must
be the ```text block right after it, or nothing when none follows. No block is skipped."""

import os
import re
import subprocess
import sys

import pytest

SRC = os.environ["HRC_SOURCE_DIR"]
FENCE = re.compile(r"^```(\w*)\s*$")
SEPARATOR = "----- hrc docs: block %d -----"


def blocks(path):
    """[(line, code, expected output or None)] of the file's python blocks."""
    lines = open(path, encoding="utf-8").read().splitlines()
    fenced, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m:
            start, i = i, i + 1
            body = []
            while i < len(lines) and not lines[i].startswith("```"):
                body.append(lines[i])
                i += 1
            fenced.append((start + 1, m.group(1), "\n".join(body) + "\n"))
        i += 1
    out = []
    for k, (line, kind, body) in enumerate(fenced):
        if kind != "python":
            continue
        following = fenced[k + 1] if k + 1 < len(fenced) else None
        # The output block is the next fence when nothing but blank lines is between them.
        expected = None
        if following and following[1] == "text":
            between = lines[line + body.count("\n") + 1:following[0] - 1]
            if not any(s.strip() for s in between):
                expected = following[2]
        out.append((line, body, expected))
    return out


def run(path, tmp_path):
    """Runs the file's python blocks in one interpreter -> [(line, expected, printed)]."""
    found = blocks(path)
    assert found, path + ": no python blocks"
    program = ["import sys"]
    for k, (line, code, _) in enumerate(found):
        program.append("print(%r, flush=True)" % (SEPARATOR % k))
        program.append("exec(compile(%r, %r, 'exec'))" % (code, "%s:%d" % (os.path.basename(path), line)))
    # The folder is another one: the module's path, when relative, made absolute.
    path_dirs = [os.path.abspath(p) for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(path_dirs))
    r = subprocess.run([sys.executable, "-c", "\n".join(program)], capture_output=True, text=True, cwd=tmp_path,
                       env=env, timeout=300)
    printed = re.split(r"^----- hrc docs: block \d+ -----\n", r.stdout, flags=re.M)[1:]
    assert r.returncode == 0 and len(printed) == len(found), \
        "%s: the block at line %d failed:\n%s" % (path, found[len(printed) - 1][0], r.stderr)
    return [(line, expected, got) for (line, _, expected), got in zip(found, printed)]


@pytest.mark.parametrize("name", ["docs/python.md", "README.md"])
def test_every_snippet_runs_as_written_and_prints_what_it_shows(name, tmp_path):
    for line, expected, got in run(os.path.join(SRC, name), tmp_path):
        where = "%s:%d" % (name, line)
        if expected is None:
            assert got == "", "%s prints, but no ```text block after it shows it:\n%s" % (where, got)
        else:
            assert got == expected, "%s prints\n%s\nwhere its ```text block shows\n%s" % (where, got, expected)


def test_the_runner_reads_blocks_and_their_output(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("```python\nprint(1 + 1)\n```\n\n```text\n2\n```\n\n```sh\nls\n```\n\n"
                    "```python\nx = 3\n```\ntext\n```text\nnot its output\n```\n")
    assert blocks(str(page)) == [(1, "print(1 + 1)\n", "2\n"), (13, "x = 3\n", None)]
    assert run(str(page), tmp_path) == [(1, "2\n", "2\n"), (13, None, "")]
