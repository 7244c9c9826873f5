"""The type hints against the module (docs/python.md "Type hints"): mypy's stubtest on the package; the keyword
names of every compiled function and method against its stub, which stubtest cannot see (pybind11's functions
have no inspectable signature, only the one in their docstring); and a docstring on every public name."""

import ast
import inspect
import os
import subprocess
import sys

import pytest

import hrc

HERE = os.path.dirname(os.path.realpath(hrc.__file__))
# Names of the stubs that are not at runtime by design: none (hrc.env's type aliases are private, _Info and
# _Observation, which stubtest leaves).
ALLOWLIST: list = []


def test_stubtest_passes(tmp_path):
    import importlib.util
    assert importlib.util.find_spec("mypy"), "mypy is not installed (scripts/setup installs Debian's python3-mypy)"
    allowlist = tmp_path / "allowlist.txt"
    allowlist.write_text("\n".join(ALLOWLIST) + "\n")
    env = dict(os.environ, MYPY_CACHE_DIR=str(tmp_path / "mypy-cache"),
               PYTHONPATH=os.pathsep.join([os.path.dirname(HERE), os.environ.get("PYTHONPATH", "")]))
    r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "hrc", "--allowlist", str(allowlist)],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr


def stub_functions():
    """(dotted name, the stub's parameter names without self) of every function in hrc/__init__.pyi."""
    tree = ast.parse(open(os.path.join(HERE, "__init__.pyi")).read())
    out = []

    def params(f):
        a = f.args
        names = [p.arg for p in a.posonlyargs + a.args + a.kwonlyargs]
        return [n for n in names if n != "self"]

    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            out.append((node.name, params(node)))
        elif isinstance(node, ast.ClassDef):
            for f in node.body:
                if isinstance(f, ast.FunctionDef) and not any(
                        isinstance(d, ast.Name) and d.id == "property" for d in f.decorator_list):
                    out.append((node.name + "." + f.name, params(f)))
    return out


def runtime(name):
    obj = hrc
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


def docstring_names(obj):
    """The parameter names of pybind11's signature line, "name(self: T, a: int, b: str = 'x') -> R"."""
    line = obj.__doc__.splitlines()[0]
    inside = line[line.index("(") + 1:line.rindex(")")]
    names, depth, current = [], 0, ""
    for c in inside + ",":
        if c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        if c == "," and depth == 0:
            if current.strip():
                names.append(current.split(":")[0].strip())
            current = ""
        else:
            current += c
    return [n for n in names if n != "self"]


@pytest.mark.parametrize("name,names", stub_functions(), ids=[n for n, _ in stub_functions()])
def test_the_stubs_keyword_names_are_the_module_s(name, names):
    obj = runtime(name)
    try:
        got = [p for p in inspect.signature(obj).parameters if p != "self"]  # a Python function
        got = [p for p in got if inspect.signature(obj).parameters[p].kind != inspect.Parameter.VAR_KEYWORD]
        names = [n for n in names if n != "options"]
    except ValueError:  # compiled: the names in pybind11's signature line, which are its py::arg names
        got = docstring_names(obj)
    assert got == names
    assert not any(n.startswith("arg") and n[3:].isdigit() for n in got)  # a py::arg left out


def public_names():
    out = []
    for name in hrc.__all__:
        obj = getattr(hrc, name)
        out.append((name, obj))
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            for member, value in vars(obj).items():
                if not member.startswith("_"):
                    out.append((name + "." + member, value))
    return out


@pytest.mark.parametrize("name,obj", public_names(), ids=[n for n, _ in public_names()])
def test_every_public_name_has_a_docstring(name, obj):
    if isinstance(obj, (str, tuple)):  # EXPERIMENT_COLUMNS: its comment is in the source and the stub
        return
    doc = obj.__doc__ or ""
    lines = doc.strip().splitlines()
    if lines and "(" in lines[0] and lines[0].split("(")[0].strip() == name.split(".")[-1]:
        lines = lines[1:]  # pybind11's signature line is not a docstring
    assert "".join(lines).strip(), name
