"""hrc.env.register() (docs/python.md "The environment"): Gymnasium's registration, against a stand-in
gymnasium package put on sys.path (Gymnasium is not packaged in Debian 12) that records the calls, and
without Gymnasium for real. Each case runs in its own interpreter, so no import is left behind."""

import importlib.util
import os
import subprocess
import sys
import textwrap

import pytest

# The stand-in: register() as Gymnasium's (an id and an entry point, kept in ``registry``, the call
# recorded), make() as Gymnasium's (the entry point called with make's keywords), and the Env base and
# spaces that hrc.env.as_gymnasium builds on.
FAKE_GYMNASIUM = {
    "__init__.py": '''
        calls = []
        registry = {}

        class Env:
            def reset(self, seed=None, options=None):
                self.seeded = seed

        def register(id, entry_point=None, **kwargs):
            calls.append((id, entry_point, kwargs))
            registry[id] = entry_point

        def make(id, **kwargs):
            return registry[id](**kwargs)
    ''',
    "spaces.py": '''
        class Space:
            def __init__(self, *args, **kwargs):
                self.args, self.kwargs = args, kwargs

        class Discrete(Space): pass
        class Box(Space): pass
        class Dict(Space): pass
    ''',
}


def run(code, path=()):
    """``code`` in a fresh interpreter with ``path`` first on sys.path -> (return code, stdout, stderr)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(list(path) + [p for p in [env.get("PYTHONPATH")] if p])
    done = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env, capture_output=True, text=True,
                          timeout=120)
    return done.returncode, done.stdout, done.stderr


def fake_gymnasium(tmp_path, files=FAKE_GYMNASIUM):
    package = tmp_path / "gymnasium"
    package.mkdir()
    for name, text in files.items():
        (package / name).write_text(textwrap.dedent(text))
    return str(tmp_path)


def test_register_registers_the_environment_with_gymnasium(tmp_path):
    path = fake_gymnasium(tmp_path)
    code, out, err = run('''
        import gymnasium, numpy
        import hrc, hrc.env
        assert gymnasium.__file__.startswith(%r), gymnasium.__file__  # the stand-in, not a real one

        ids = hrc.env.register()
        assert ids == ["hrc/Collaboration-v0"], ids
        assert [(c[0], c[2]) for c in gymnasium.calls] == [("hrc/Collaboration-v0", {})], gymnasium.calls
        assert callable(gymnasium.calls[0][1])
        assert hrc.env.register() == ids and len(gymnasium.calls) == 1  # again: registered once

        # make's keywords reach the constructor: the made environment plays the episodes of
        # Collaboration(the same keywords), not those of the default human, under the optimal plan.
        def returns(env, mask):
            out = []
            for episode in range(3):
                _, info = env.reset()
                total = 0.0
                while True:
                    plan = info["optimal_robot"]
                    action = plan[0] if plan else int(numpy.flatnonzero(mask())[-1])
                    _, reward, terminated, truncated, info = env.step(action)
                    total += reward
                    if terminated or truncated:
                        break
                out.append(total)
            return out

        made = gymnasium.make("hrc/Collaboration-v0", human="boltzmann", beta_choice=0.1, seed=3)
        direct = hrc.env.Collaboration(human="boltzmann", beta_choice=0.1, seed=3)
        default = hrc.env.Collaboration(seed=3)
        got = returns(made, made.action_masks)
        assert got == returns(direct, direct.action_mask), got
        assert got != returns(default, default.action_mask), got
        print("ok")
    ''' % path, [path])
    assert code == 0, err
    assert out.strip() == "ok"


def test_register_says_gymnasium_is_not_installed():
    if importlib.util.find_spec("gymnasium") is not None:
        pytest.skip("Gymnasium is installed here: its absence cannot be tested for real")
    code, out, err = run('''
        import hrc, hrc.env
        try:
            hrc.env.register()
        except hrc.Error as e:
            print(type(e).__name__, e)
    ''')
    assert code == 0, err
    assert out.strip() == ("Error hrc.env.register: Gymnasium is not installed (pip install gymnasium); "
                           "hrc.env.Collaboration works without it")


def test_register_passes_on_a_broken_gymnasium_error(tmp_path):
    # Gymnasium there but missing a dependency of its own: its error, not "not installed".
    path = fake_gymnasium(tmp_path, {"__init__.py": "import a_dependency_gymnasium_lacks\n"})
    code, out, err = run('''
        import hrc, hrc.env
        try:
            hrc.env.register()
        except ModuleNotFoundError as e:
            print(e.name)
    ''', [path])
    assert code == 0, err
    assert out.strip() == "a_dependency_gymnasium_lacks"
