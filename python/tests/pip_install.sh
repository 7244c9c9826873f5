#!/usr/bin/env bash
# hrc's Python package as a user installs it (ctest python.pip; docs/python.md "Build and install"),
# offline, into a fresh virtual environment that sees the system's packages (numpy):
#   python3 -m venv --system-site-packages VENV
#   VENV/bin/python -m pip install --no-build-isolation --no-index SOURCE_DIR
# then `import hrc, hrc.env`, importlib.metadata's version is CMakeLists.txt's (VERSION, CMake's
# PROJECT_VERSION), the shipped stimuli are found inside the installed package, and hrc.simulate on
# one of them prints what the build tree's module prints (but the allocator's time). Then:
# installing again (a reinstall, an incremental build), the wheel `pip wheel` makes (the module,
# every Python file of python/hrc, the layouts, the version in METADATA), `pip uninstall` (nothing
# left), and a source tree with nothing new but the ignored build-pip/. The first install builds
# the module (Release, unity) from scratch in a fresh clone; its time is printed.
# Usage: bash pip_install.sh SOURCE_DIR PYTHON VERSION BUILD_PYTHON_DIR
set -euo pipefail

src=$(realpath "$1")
python=$2
version=$3
build_python=$(realpath "$4")  # the build tree's package folder (PYTHONPATH of python.pytest)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Nothing from the caller's environment decides what is imported or where the stimuli are.
unset PYTHONPATH HRC_DATA_DIR PIP_INDEX_URL PIP_FIND_LINKS PIP_NO_INDEX
cd "$tmp"

# The source tree's untracked files that git does not ignore (none to compare outside a git checkout).
untracked() {
    [[ -e $src/.git ]] || return 0
    git -C "$src" status --porcelain --untracked-files=all | grep '^??' || true
}
untracked_before=$(untracked)

"$python" -m venv --system-site-packages "$tmp/venv"
venv=$tmp/venv/bin/python
site=$("$venv" -c "import sysconfig; print(sysconfig.get_path('platlib'))")
# Quiet (-q): pip shows warnings and errors, and a failed build's whole output.
pip=("$venv" -m pip --disable-pip-version-check --no-input -q)

# The installed package, run from outside the source tree; prints one trial's JSON.
check_installed() {
    "$venv" - "$version" "$site" "$src" <<'EOF'
import importlib.metadata, json, os, sys
import hrc, hrc.env
version, site, src = sys.argv[1], os.path.realpath(sys.argv[2]), sys.argv[3]
package = os.path.dirname(os.path.realpath(hrc.__file__))
assert package == os.path.join(site, "hrc"), package
assert importlib.metadata.version("hrc") == version == hrc.__version__, (importlib.metadata.version("hrc"), version)
assert hrc.stimuli_dir() == os.path.join(package, "data", "layouts", "paper"), hrc.stimuli_dir()
assert len(hrc.stimuli()) == 15, hrc.stimuli()
os.environ["HRC_DATA_DIR"] = os.path.join(src, "data")  # still first when set
assert hrc.stimuli_dir() == os.path.realpath(os.path.join(src, "data", "layouts", "paper")), hrc.stimuli_dir()
del os.environ["HRC_DATA_DIR"]
assert "register" in hrc.env.__all__
trial = hrc.simulate(hrc.stimulus("candidate-011"), "bayesian", seed=7)
del trial["allocator_ms"]  # the allocator's wall-clock time
print(json.dumps(trial, sort_keys=True))
EOF
}
PYTHONPATH=$build_python "$python" -c "
import hrc, json
trial = hrc.simulate(hrc.stimulus('candidate-011'), 'bayesian', seed=7)
del trial['allocator_ms']
print(json.dumps(trial, sort_keys=True))" >"$tmp/build.json"

echo "== pip install --no-build-isolation --no-index $src"
start=$SECONDS
"${pip[@]}" install --no-build-isolation --no-index "$src"
echo "pip install (the module's build included) took $((SECONDS - start)) s"
check_installed >"$tmp/installed.json"
cmp "$tmp/build.json" "$tmp/installed.json" || { echo "FAIL: the installed hrc.simulate differs from the build tree's"; exit 1; }

echo "== pip install again (a reinstall)"
start=$SECONDS
"${pip[@]}" install --no-build-isolation --no-index "$src"
echo "pip install again took $((SECONDS - start)) s"
check_installed >"$tmp/installed.json"
cmp "$tmp/build.json" "$tmp/installed.json"

echo "== pip wheel"
"${pip[@]}" wheel --no-build-isolation --no-deps --no-index -w "$tmp/wheel" "$src"
"$venv" - "$src" "$version" "$tmp"/wheel/hrc-*.whl <<'EOF'
import os, sys, sysconfig, zipfile
src, version, wheel = sys.argv[1:]
names = set(zipfile.ZipFile(wheel).namelist())
package = os.path.join(src, "python", "hrc")
want = {"hrc/_hrc" + sysconfig.get_config_var("EXT_SUFFIX")}
want |= {"hrc/" + f for f in os.listdir(package) if f.endswith((".py", ".pyi")) or f == "py.typed"}
layouts = os.path.join(src, "data", "layouts")
want |= {"hrc/data/layouts/" + os.path.relpath(os.path.join(d, f), layouts).replace(os.sep, "/")
         for d, _, files in os.walk(layouts) for f in files}
assert "hrc/data/layouts/paper/candidate-011.json" in want and "hrc/py.typed" in want
missing = sorted(want - names)
assert not missing, "the wheel lacks %s" % missing
metadata = zipfile.ZipFile(wheel).read("hrc-%s.dist-info/METADATA" % version).decode()
assert "\nVersion: %s\n" % version in metadata, metadata[:200]
print("the wheel holds the module, %d Python files and %d layouts; METADATA: version %s" % (
    sum(1 for n in want if not n.startswith("hrc/data") and not n.startswith("hrc/_hrc")),
    sum(1 for n in want if n.startswith("hrc/data")), version))
EOF

echo "== pip uninstall"
"${pip[@]}" uninstall -y hrc
[[ ! -e $site/hrc ]] || { echo "FAIL: pip uninstall left $site/hrc:"; find "$site/hrc"; exit 1; }
if "$venv" -c "import hrc" 2>/dev/null; then echo "FAIL: hrc still imports after pip uninstall"; exit 1; fi

# setuptools' build/ and hrc.egg-info went to build-pip/: the tree has nothing new that git sees.
[[ $(untracked) == "$untracked_before" ]] || { echo "FAIL: files left in the source tree:"; untracked; exit 1; }
[[ ! -e $src/hrc.egg-info && ! -e $src/python/hrc.egg-info ]] || { echo "FAIL: an hrc.egg-info in the source tree"; exit 1; }
if compgen -G "$src/python/hrc/_hrc*" >/dev/null || compgen -G "$src/build/lib.*" >/dev/null; then
    echo "FAIL: setuptools' output outside build-pip/"
    exit 1
fi
echo "python.pip: installed, reinstalled, the wheel checked, uninstalled"
