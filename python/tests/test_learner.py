"""python/examples/learner.py, the reference learner (docs/python.md "A reference learner"): its
look-ahead feature by hand, that a short training improves on the untrained policy (uniform over
the valid actions) on fixed evaluation episodes, that it is deterministic with a seed, and that
the script runs (not how fast it learns: the long run is in the docs)."""

import importlib.util
import os
import subprocess
import sys

import numpy
import pytest

SRC = os.environ["HRC_SOURCE_DIR"]
EXAMPLE = os.path.join(SRC, "python", "examples", "learner.py")


@pytest.fixture(scope="module")
def learner():
    spec = importlib.util.spec_from_file_location("learner", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_look_ahead_by_hand(learner):
    # Robot at 0, human at 1 on a line; single tasks at 0.25 and 0.75 (lengths are times here).
    tasks = numpy.array([[0.25, 0.0], [0.75, 0.0]])
    robot, human, single = numpy.array([0.0, 0.0]), numpy.array([1.0, 0.0]), numpy.zeros(2)
    g = learner.greedy_completion
    assert g(robot, human, tasks, single, [0, 1], 0, None) == pytest.approx(0.25)  # each the nearer
    assert g(robot, human, tasks, single, [0, 1], 1, None) == pytest.approx(0.75)  # crossed
    # Standing: the human takes 0.75 (at 0.25), then the robot goes to 0.25 (there at 0.5).
    assert g(robot, human, tasks, single, [0, 1], None, None) == pytest.approx(0.5)
    # Only 0.75 is left: the robot there at 0.75 (the human cannot take the robot's task).
    assert g(robot, human, tasks, single, [1], 1, None) == pytest.approx(0.75)
    # A joint task at 0.5 and a single one at 0.25: both to the joint one (0.5), then the robot
    # back to 0.25 (0.75) or the human (1.0): the nearer one takes it.
    joint = numpy.array([[0.25, 0.0], [0.5, 0.0]])
    assert g(robot, human, joint, numpy.array([0.0, 1.0]), [0, 1], 1, None) == pytest.approx(0.75)
    # The human waits on the joint task and the robot does the single one first: 0.25 + 0.25.
    assert g(robot, numpy.array([0.5, 0.0]), joint, numpy.array([0.0, 1.0]), [0, 1], 0, 1) == pytest.approx(0.5)


def test_training_improves_on_the_untrained_policy(learner):
    seeds = range(10000, 10040)
    weights, curve = learner.train(300, 1, seeds, 300)
    env = learner.make_env()
    rng = numpy.random.default_rng(7)
    uniform = [learner.play(env, numpy.zeros(len(learner.FEATURES)), seed=s, rng=rng)[0] for s in seeds]
    trained = [learner.play(env, weights, seed=s)[0] for s in seeds]
    assert curve[-1][1] == pytest.approx(numpy.mean(trained))
    # Uniform over the valid actions averages 37.4 s on these 40 episodes, 300 episodes' greedy
    # policy 25.6 (the reactive robot 23.7 over 200): 11.9 s better, paired on the same episodes,
    # the paired differences' standard error 1.3 s. Required: 6 s, and 4 standard errors.
    difference = numpy.array(uniform) - numpy.array(trained)
    assert difference.mean() > 6.0, (numpy.mean(uniform), numpy.mean(trained))
    assert difference.mean() > 4 * difference.std(ddof=1) / numpy.sqrt(len(seeds))


def test_training_is_deterministic_with_a_seed(learner):
    a, curve_a = learner.train(40, 5, range(3), 20)
    b, curve_b = learner.train(40, 5, range(3), 20)
    assert (a == b).all() and curve_a == curve_b
    c, _ = learner.train(40, 6, range(3), 20)
    assert not (a == c).all()


def test_the_script_runs(tmp_path):
    figure = tmp_path / "curve.png"
    out = subprocess.run([sys.executable, EXAMPLE, "--episodes", "20", "--evaluation", "5", "--every", "10",
                          "--figure", str(figure)], check=True, capture_output=True, text=True).stdout
    for name in ("fixed", "reactive", "bound", "final"):
        assert name in out
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = subprocess.run([sys.executable, EXAMPLE, "--episodes", "0"], capture_output=True, text=True)
    assert bad.returncode != 0 and "at least 1" in bad.stderr
