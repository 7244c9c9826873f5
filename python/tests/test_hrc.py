"""The Python module against the command line (the same inputs, the same
numbers), by hand (docs/model.md's worked examples), and its own contract:
errors, determinism, Python robot policies (docs/python.md)."""

import copy
import csv
import io
import json
import os
import subprocess
import sys
import threading

import numpy
import pytest

import hrc

HRC = os.environ["HRC_BINARY"]
SRC = os.environ["HRC_SOURCE_DIR"]
PAPER = os.path.join(SRC, "data", "layouts", "paper")
EXAMPLES = os.path.join(SRC, "data", "layouts", "examples")


def cli(*args):
    return subprocess.run([HRC, *args], check=True, capture_output=True, text=True).stdout


def cli_error(*args):
    r = subprocess.run([HRC, *args], capture_output=True, text=True)
    assert r.returncode != 0
    return r.stderr.strip()


def without(d, *keys):
    return {k: v for k, v in d.items() if k not in keys}


# --- layouts ---------------------------------------------------------------------

def test_layouts_load_and_the_shipped_stimuli():
    names = hrc.stimuli()
    assert len(names) == 15 and names == sorted(names)
    layout = hrc.stimulus(names[0])
    assert layout.name and len(layout.tasks) == 5
    assert layout.tasks[0].id == "s1" and not layout.tasks[0].joint
    same = hrc.load_layout(os.path.join(PAPER, names[0] + ".json"))
    assert same.to_json() == layout.to_json()
    d = json.loads(layout.to_json())
    assert hrc.layout_from_dict(d).to_json() == layout.to_json()
    assert layout.task_index("s2") == 1


def test_errors_are_hrc_errors_with_the_cli_messages(tmp_path):
    for cls in (hrc.InputError, hrc.ParameterError, hrc.ProblemError, hrc.SolverError, hrc.LogicError):
        assert issubclass(cls, hrc.Error) and issubclass(cls, RuntimeError)
    missing = str(tmp_path / "missing.json")
    with pytest.raises(hrc.InputError) as e:
        hrc.load_layout(missing)
    assert cli_error("allocate", missing) == "hrc: " + str(e.value)
    bad = tmp_path / "bad.json"
    bad.write_text('{"human": [0, 0], "robot": [1, 1], "tasks": [{"id": "a", "type": "nope", "pos": [2, 2]}]}')
    with pytest.raises(hrc.InputError) as e:
        hrc.load_layout(str(bad))
    assert cli_error("allocate", str(bad)) == "hrc: " + str(e.value)
    with pytest.raises(hrc.ParameterError, match="human model \"nobody\""):
        hrc.simulate(hrc.stimulus("candidate-011"), "fixed", human="nobody")
    with pytest.raises(hrc.ParameterError, match="gamma"):
        hrc.simulate(hrc.stimulus("candidate-011"), "bayesian", gamma=2)
    with pytest.raises(hrc.ParameterError, match="unknown keyword \"colour\""):
        hrc.simulate(hrc.stimulus("candidate-011"), "fixed", colour="red")
    with pytest.raises(hrc.InputError, match="stimulus"):
        hrc.stimulus("nothing")


# --- allocation, inference ---------------------------------------------------------

@pytest.mark.parametrize("name", ["candidate-011", "candidate-012"])
@pytest.mark.parametrize("allocator", ["search", "milp"])
def test_allocate_is_hrc_allocate(name, allocator):
    path = os.path.join(PAPER, name + ".json")
    want = json.loads(cli("allocate", path, "--allocator", allocator))
    got = hrc.allocate(hrc.load_layout(path), allocator=allocator)
    assert without(got, "solve_ms") == without(want, "solve_ms")
    want = json.loads(cli("allocate", path, "--done", "s1", "--human-first", "j2", "--human-pos", "3,4"))
    got = hrc.allocate(hrc.load_layout(path), done=["s1"], human_first="j2", human_pos=(3, 4))
    assert without(got, "solve_ms") == without(want, "solve_ms")


def test_inference_by_hand_and_as_hrc_infer(tmp_path):
    # docs/model.md §4.8: goals (4, 0) and (0, 4), one step from (0, 0) to (0.05, 0).
    layout = hrc.layout_from_dict({"human": [0, 0], "robot": [9, 9], "tasks": [
        {"id": "g0", "type": "single", "pos": [4, 0]}, {"id": "g1", "type": "single", "pos": [0, 4]}]})
    g = hrc.GoalInference(layout)
    g.observe((0, 0), (0.05, 0))
    assert g.posterior[0] == pytest.approx(0.517428, abs=1e-6)
    assert g.map_goal == 0
    posterior = hrc.infer(layout, numpy.array([[0, 0, 0], [0.05, 0.05, 0]]))
    assert posterior.shape == (2, 2) and posterior[1, 0] == g.posterior[0]
    # Against hrc infer on a whole path, column by column, bit for bit.
    path = os.path.join(EXAMPLES, "grid.json")
    trajectory = cli("trajectory", path, "--to", "s3")
    (tmp_path / "t.csv").write_text(trajectory)
    rows = list(csv.DictReader(io.StringIO(cli("infer", path, "--trajectory", str(tmp_path / "t.csv")))))
    points = numpy.array([[float(r["t"]), float(r["x"]), float(r["y"])] for r in csv.DictReader(io.StringIO(trajectory))])
    grid = hrc.load_layout(path)
    got = hrc.infer(grid, points)
    assert got.shape == (len(rows), len(grid.tasks))
    for k, row in enumerate(rows):
        assert [float(row[t.id]) for t in grid.tasks] == list(got[k])


# --- trials ------------------------------------------------------------------------

@pytest.mark.parametrize("robot", ["fixed", "reactive", "oracle", "bayesian"])
@pytest.mark.parametrize("human", ["sees-robot", "boltzmann", "steering"])
def test_simulate_is_hrc_simulate(robot, human):
    for name, seed in (("candidate-011", 3), ("candidate-020", 11)):
        path = os.path.join(PAPER, name + ".json")
        want = json.loads(cli("simulate", path, "--robot", robot, "--human", human, "--seed", str(seed)))
        got = hrc.simulate(path, robot, human=human, seed=seed)
        assert without(got, "allocator_ms") == without(want, "allocator_ms")
    inference = {"beta": 3} if robot == "bayesian" else {}  # hrc simulate refuses them for the others
    want = json.loads(cli("simulate", path, "--robot", robot, "--beta-choice", "2", "--dt", "0.1",
                          *[a for k, v in inference.items() for a in ("--" + k, str(v))]))
    got = hrc.simulate(path, robot, beta_choice=2, dt=0.1, **inference)
    assert without(got, "allocator_ms") == without(want, "allocator_ms")


def test_a_scripted_human_is_hrc_simulate_s():
    path = os.path.join(PAPER, "candidate-011.json")
    order = ["j2", "s1", "j1", "s2", "j3"]
    want = json.loads(cli("simulate", path, "--robot", "reactive", "--human", "scripted", "--order", ",".join(order)))
    got = hrc.simulate(path, "reactive", human="scripted", order=order)
    assert without(got, "allocator_ms") == without(want, "allocator_ms")
    with pytest.raises(hrc.ParameterError, match="only the scripted human"):
        hrc.simulate(path, "reactive", order=order)
    with pytest.raises(hrc.ParameterError, match="many layouts"):
        hrc.experiment(participants=1, human="scripted", order=order)


def test_a_recorded_trajectory_is_hrc_simulate_human_trajectory(tmp_path):
    path = os.path.join(PAPER, "candidate-011.json")
    cli("simulate", path, "--robot", "reactive", "--human", "steering", "--samples", str(tmp_path / "s.csv"))
    samples = numpy.array([[float(r["t"]), float(r["x"]), float(r["y"])]
                           for r in csv.DictReader(open(tmp_path / "s.csv"))])
    for robot in ("fixed", "reactive", "bayesian"):
        want = json.loads(cli("simulate", path, "--robot", robot, "--human", "trajectory", "--trajectory",
                              str(tmp_path / "s.csv")))
        got = hrc.simulate(path, robot, human="trajectory", trajectory=samples)
        assert without(got, "allocator_ms") == without(want, "allocator_ms")


class PythonReactive:
    """hrc's reactive robot (docs/model.md §6.3) in Python: re-plans at every arrival of the human."""
    name = "reactive"

    def __init__(self):
        self.arrivals = 0

    def on_human_arrived(self, context, task):
        self.arrivals += 1
        context.replan()


def test_a_python_policy_reproduces_the_reactive_robot():
    for name in hrc.stimuli()[:5]:
        for seed in (1, 2, 3):
            want = hrc.simulate(hrc.stimulus(name), "reactive", seed=seed)
            got = hrc.simulate(hrc.stimulus(name), PythonReactive(), seed=seed)
            assert without(got, "allocator_ms") == without(want, "allocator_ms")
    # In an experiment, in the reactive slots, on two threads: hrc experiment's rows.
    mine = hrc.experiment(participants=4, seed=3, jobs=2, dataframe=False,
                          policy=lambda robot: PythonReactive() if robot == "reactive" else None)
    theirs = list(csv.DictReader(io.StringIO(cli("experiment", "--participants", "4", "--seed", "3"))))
    assert len(mine) == len(theirs) == 4 * 15 * 3
    assert mine == [{k: hrc._cell(k, v) for k, v in b.items()} for b in theirs]


def test_a_python_policy_sees_the_state_and_its_copies_are_its_own():
    seen = []

    class Watcher:
        def on_start(self, context):
            seen.append(("start", context.time, context.tasks_left, context.human_activity))

        def on_tasks_completed(self, context, tasks):
            seen.append(("completed", tuple(tasks), all(context.done(t) for t in tasks)))

        def on_observation(self, context, previous, current):
            self.steps = getattr(self, "steps", 0) + 1

    watcher = Watcher()
    hrc.simulate(hrc.stimulus("candidate-011"), watcher, seed=1)
    assert seen[0] == ("start", 0.0, 5, "idle")  # the initial plan comes before the human's first pick
    # Every completion but the last instant's, which ends the trial (no policy is asked then).
    assert 1 <= sum(len(s[1]) for s in seen if s[0] == "completed") < 5
    assert all(s[2] for s in seen if s[0] == "completed")
    assert not hasattr(watcher, "steps")  # the trial ran a deep copy of it


def test_an_error_in_a_python_policy_reaches_the_caller():
    class Broken:
        def on_human_arrived(self, context, task):
            raise ValueError("policy broke at %d" % task)

    with pytest.raises(ValueError, match="policy broke"):
        hrc.simulate(hrc.stimulus("candidate-011"), Broken(), seed=1)


# --- experiments ---------------------------------------------------------------------

def test_experiment_is_hrc_experiment_and_deterministic():
    args = ("--participants", "6", "--seed", "9", "--design", "all", "--human", "steering")
    theirs = cli("experiment", *args)
    records = hrc.experiment(participants=6, seed=9, design="all", human="steering", jobs=1, dataframe=False)
    assert records == [{k: hrc._cell(k, v) for k, v in b.items()} for b in csv.DictReader(io.StringIO(theirs))]
    df = hrc.experiment(participants=6, seed=9, design="all", human="steering", jobs=2)
    assert tuple(df.columns) == hrc.EXPERIMENT_COLUMNS == tuple(theirs.splitlines()[0].split(","))
    pandas = pytest.importorskip("pandas")
    assert df.equals(pandas.DataFrame.from_records(records, columns=hrc.EXPERIMENT_COLUMNS))
    # What a pandas user of the CLI's file reads: the same values (numbers bit for bit).
    # (pandas' default float parser is not exact: float_precision="round_trip" is.)
    pandas.testing.assert_frame_equal(df, pandas.read_csv(io.StringIO(theirs), float_precision="round_trip"),
                                      check_dtype=False, check_exact=True)
    records = hrc.experiment(participants=1, dataframe=False)
    assert isinstance(records, list) and set(records[0]) == set(hrc.EXPERIMENT_COLUMNS)
    assert records[0]["avoid_penalty"] == float("inf")


def test_fit_is_hrc_fit(tmp_path):
    choices = str(tmp_path / "choices.csv")
    cli("experiment", "--participants", "8", "--seed", "3", "--choices", choices)
    assert hrc.fit(choices) == json.loads(cli("fit", choices))
    assert hrc.fit(choices, model="blind") == json.loads(cli("fit", choices, "--model", "blind"))
    by = hrc.fit(choices, by="participant")
    assert by == [json.loads(line) for line in cli("fit", choices, "--by", "participant").splitlines()]
    assert [p["participant"] for p in by] == list(range(8))
    population = hrc.fit(choices, model="all", random_effects=True, quadrature_nodes=8)
    assert population == json.loads(cli("fit", choices, "--model", "all", "--random-effects",
                                         "--quadrature-nodes", "8"))
    assert [m["model"] for m in population["models"]] == ["blind", "sees-robot", "mixture"]
    # A DataFrame of the file: the same fit (read exactly, as docs/python.md says).
    pandas = pytest.importorskip("pandas")
    df = pandas.read_csv(choices, float_precision="round_trip", keep_default_na=False)
    assert without(hrc.fit(df), "choices") == without(hrc.fit(choices), "choices")
    assert hrc.fit(df)["choices"] == "DataFrame"
    # Errors: the CLI's messages.
    missing = str(tmp_path / "missing.csv")
    with pytest.raises(hrc.InputError) as e:
        hrc.fit(missing)
    assert cli_error("fit", missing) == "hrc: " + str(e.value)
    with pytest.raises(hrc.ParameterError, match="mixture"):
        hrc.fit(choices, model="mixture")
    with pytest.raises(hrc.ParameterError, match="not one of"):
        hrc.fit(choices, model="nobody")
    with pytest.raises(hrc.ParameterError):
        hrc.fit(choices, by="layout")
    with pytest.raises(hrc.InputError):
        hrc.fit(choices, layouts=EXAMPLES)  # the paper's layouts are not there


def test_replanner_by_hand():
    # One single task at 3 on a line, the human at 0 and the robot at 10: the
    # initial plan gives it to the human; once the human has done it, finished.
    layout = hrc.layout_from_dict({"human": [0, 0], "robot": [10, 0],
                                   "tasks": [{"id": "a", "type": "single", "pos": [3, 0]}]})
    r = hrc.Replanner(layout, "reactive")
    out = r.update(0.0, (0, 0), (10, 0))
    assert out.status == "replanned" and out.human_sequence == [0] and out.robot_target == -1
    out = r.update(3.0, (3, 0), (10, 0), done=[0])
    assert out.status == "finished"
    with pytest.raises(hrc.ParameterError):
        r.update(1.0, (3, 0), (10, 0), done=[0])  # time going back


def test_long_work_releases_the_gil():
    # Two experiments on two Python threads at once finish, and give what one gives alone.
    alone = hrc.experiment(participants=3, seed=5, jobs=1, dataframe=False)
    results = [None, None]

    def run(i):
        results[i] = hrc.experiment(participants=3, seed=5, jobs=1, dataframe=False)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert results[0] == results[1] == alone


def test_the_examples_run():
    # docs/python.md's examples, as a user runs them (a small experiment).
    example = os.path.join(SRC, "python", "examples", "robot_policy.py")
    out = subprocess.run([sys.executable, example, "2"], check=True, capture_output=True, text=True).stdout
    assert "heading" in out and "mean completion time" in out
