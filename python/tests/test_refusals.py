"""One table of refusals, run against both front-ends (issue: one trial setup):
every refusal hrc simulate / hrc experiment makes, the module makes too, as
the matching hrc.Error subclass with the same message, the options named the
Python way. The CLI's message is turned into the module's terms by the
library's own table of names (hrc._hrc._trial_parameters), so a front-end
that words a refusal its own way fails here."""

import os
import re
import subprocess

import numpy
import pytest

import hrc
from hrc import _hrc

HRC = os.environ["HRC_BINARY"]
SRC = os.environ["HRC_SOURCE_DIR"]
PAPER = os.path.join(SRC, "data", "layouts", "paper")
LAYOUT = os.path.join(PAPER, "candidate-011.json")
TRAJECTORY = numpy.array([[0.0, 1.0, 2.0]])  # never read: each case below is refused before


def python_terms(message):
    """A CLI message in the module's terms: `add --human X` -> `add human="X"`, `--human X needs` ->
    `human="X" needs`, then every option of the table its keyword (the longest first)."""
    message = re.sub(r"(add|^)(\s*)--(human|robot) ([a-z-]+)", lambda m: '%s%s%s="%s"' % (
        m.group(1), m.group(2), m.group(3), m.group(4)), message)
    pairs = sorted(((o, k) for _, o, k in _hrc._trial_parameters if o and k), key=lambda p: -len(p[0]))
    for option, keyword in pairs:
        message = re.sub(re.escape(option) + r"(?![a-z-])", keyword, message)
    return message


# (CLI arguments after the command, the module's call, the exception the module raises; exit 2 <->
# ParameterError, exit 1 <-> InputError)
SIMULATE = [
    (["--robot", "fixed", "--alpha", "0.5"], dict(robot="fixed", alpha=0.5), hrc.ParameterError),
    (["--robot", "fixed", "--order", "s1"], dict(robot="fixed", order=["s1"]), hrc.ParameterError),
    (["--robot", "fixed", "--human", "optimal", "--beta-choice", "2"],
     dict(robot="fixed", human="optimal", beta_choice=2), hrc.ParameterError),
    (["--robot", "fixed", "--human", "boltzmann", "--avoid-penalty", "2"],
     dict(robot="fixed", human="boltzmann", avoid_penalty=2), hrc.ParameterError),
    (["--robot", "fixed", "--step-beta", "3"], dict(robot="fixed", step_beta=3), hrc.ParameterError),
    (["--robot", "fixed", "--change-rate", "1"], dict(robot="fixed", change_rate=1), hrc.ParameterError),
    (["--robot", "fixed", "--human", "boltzmann", "--reach-radius", "0.3"],
     dict(robot="fixed", human="boltzmann", reach_radius=0.3), hrc.ParameterError),
    (["--robot", "fixed", "--human", "steering", "--bezier-b", "0.1"],
     dict(robot="fixed", human="steering", bezier_b=0.1), hrc.ParameterError),
    (["--robot", "fixed", "--human", "steering", "--bezier-a", "0.4"],
     dict(robot="fixed", human="steering", bezier_a=0.4), hrc.ParameterError),
    (["--robot", "fixed", "--gamma", "0.5"], dict(robot="fixed", gamma=0.5), hrc.ParameterError),
    (["--robot", "reactive", "--beta", "2"], dict(robot="reactive", beta=2), hrc.ParameterError),
    (["--robot", "oracle", "--headings", "8"], dict(robot="oracle", headings=8), hrc.ParameterError),
    (["--robot", "fixed", "--human", "scripted"], dict(robot="fixed", human="scripted"), hrc.ParameterError),
    (["--robot", "fixed", "--human", "trajectory"], dict(robot="fixed", human="trajectory"), hrc.ParameterError),
    (["--robot", "fixed", "--trajectory", "t.csv"], dict(robot="fixed", trajectory=TRAJECTORY), hrc.ParameterError),
    # Ranges: the library's messages, the parameter spelled each front-end's way.
    (["--robot", "fixed", "--beta-choice", "-1"], dict(robot="fixed", beta_choice=-1), hrc.ParameterError),
    (["--robot", "fixed", "--human", "epsilon", "--alpha", "2"],
     dict(robot="fixed", human="epsilon", alpha=2), hrc.ParameterError),
    (["--robot", "fixed", "--avoid-penalty", "-1"], dict(robot="fixed", avoid_penalty=-1), hrc.ParameterError),
    (["--robot", "fixed", "--dt", "0"], dict(robot="fixed", dt=0), hrc.ParameterError),
    (["--robot", "fixed", "--trial-time-limit", "0"], dict(robot="fixed", time_limit=0), hrc.ParameterError),
    (["--robot", "reactive", "--replan-latency", "1e-12"], dict(robot="reactive", replan_latency=1e-12),
     hrc.ParameterError),
    (["--robot", "reactive", "--replan-latency", "-1"], dict(robot="reactive", replan_latency=-1),
     hrc.ParameterError),
    (["--robot", "fixed", "--allocator-time-limit", "0"], dict(robot="fixed", allocator_time_limit=0),
     hrc.ParameterError),
    (["--robot", "fixed", "--human", "steering", "--reach-radius", "100"],
     dict(robot="fixed", human="steering", reach_radius=100), hrc.ParameterError),
    (["--robot", "fixed", "--human", "steering", "--step-beta", "-1"],
     dict(robot="fixed", human="steering", step_beta=-1), hrc.ParameterError),
]

EXPERIMENT = [
    (["--alpha", "0.5"], dict(alpha=0.5), hrc.ParameterError),
    (["--human", "scripted", "--order", "s1"], dict(human="scripted", order=["s1"]), hrc.ParameterError),
    (["--human", "optimal", "--avoid-penalty", "2"], dict(human="optimal", avoid_penalty=2), hrc.ParameterError),
    (["--human", "epsilon", "--beta-choice-spread", "0.5"], dict(human="epsilon", beta_choice_spread=0.5),
     hrc.ParameterError),
    (["--human", "steering", "--bezier-b-spread", "0.5"], dict(human="steering", bezier_b_spread=0.5),
     hrc.ParameterError),
    (["--human", "boltzmann", "--avoiders", "0.5"], dict(human="boltzmann", avoiders=0.5), hrc.ParameterError),
    (["--human", "optimal", "--beta-choice", "2"], dict(human="optimal", beta_choice=2), hrc.ParameterError),
    (["--gamma", "2"], dict(gamma=2), hrc.ParameterError),
]


def cli_refusal(command, args):
    r = subprocess.run([HRC, command, *args], capture_output=True, text=True)
    assert r.returncode in (1, 2), (args, r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert lines and lines[0].startswith("hrc: "), r.stderr
    return r.returncode, lines[0][len("hrc: "):]


def check(command, args, error, call):
    code, cli_message = cli_refusal(command, args)
    assert code == (2 if error is hrc.ParameterError else 1), (args, cli_message)
    with pytest.raises(hrc.Error) as e:
        call()
    assert type(e.value) is error, (args, type(e.value), str(e.value))
    assert str(e.value) == python_terms(cli_message), (args, cli_message)


@pytest.mark.parametrize("args,kwargs,error", SIMULATE, ids=[" ".join(c[0]) for c in SIMULATE])
def test_simulate_refuses_as_the_cli(args, kwargs, error):
    kwargs = dict(kwargs)
    robot = kwargs.pop("robot")
    check("simulate", [LAYOUT, *args], error, lambda: hrc.simulate(LAYOUT, robot, **kwargs))


@pytest.mark.parametrize("args,kwargs,error", EXPERIMENT, ids=[" ".join(c[0]) for c in EXPERIMENT])
def test_experiment_refuses_as_the_cli(args, kwargs, error):
    check("experiment", ["--layouts", PAPER, *args], error, lambda: hrc.experiment(PAPER, dataframe=False, **kwargs))


def test_the_mapping_can_fail():
    # The comparison is not vacuous: a message in other words is not the CLI's in Python's terms.
    assert python_terms("--alpha: only the epsilon human has alpha (--human is sees-robot; add --human epsilon)") == \
        'alpha: only the epsilon human has alpha (human is sees-robot; add human="epsilon")'
    assert python_terms("--trial-time-limit 0 must be > 0 seconds") == "time_limit 0 must be > 0 seconds"
    assert python_terms("--alpha: only") != "alpha: Only"


def test_unknown_keywords_and_wrong_types_are_refused_by_name():
    with pytest.raises(hrc.ParameterError, match='unknown keyword "alhpa"'):
        hrc.simulate(LAYOUT, "fixed", alhpa=0.5)
    with pytest.raises(hrc.ParameterError, match="beta_choice: 'x' is not a number"):
        hrc.simulate(LAYOUT, "fixed", beta_choice="x")
    with pytest.raises(hrc.ParameterError, match="headings: 2.5 is not a whole number"):
        hrc.simulate(LAYOUT, "bayesian", headings=2.5)
    with pytest.raises(hrc.ParameterError, match="beta_choice_spread"):
        hrc.simulate(LAYOUT, "fixed", beta_choice_spread=0.5)  # an experiment's, not a trial's
