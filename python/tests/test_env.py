"""hrc.env.Collaboration (docs/python.md "The environment"): its contract
(spaces, seeding, termination, masking), the exact optimum it reports (the
optimal plan played out is its makespan; no episode beats the bound), and
agents moving the robot as hrc's fixed, reactive and bayesian robots would
meeting the trials hrc.simulate runs with those robots."""

import os
import subprocess
import sys
import types

import numpy
import pytest

import hrc
import hrc.env

SRC = os.environ["HRC_SOURCE_DIR"]


def play(env, choose, seed=None, layout=None):
    """One episode -> (the infos and rewards of every step, the first info)."""
    obs, info = env.reset(seed=seed, options={"layout": layout} if layout is not None else None)
    first, steps = info, []
    while True:
        obs, reward, terminated, truncated, info = env.step(choose(obs, info))
        steps.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            return steps, first


def random_choice(rng):
    return lambda obs, info: int(rng.choice(numpy.flatnonzero(info["action_mask"])))


def line_layout(tasks, human=(0, 0), robot=(10, 0)):
    """Tasks [(id, x, joint)] on the x axis."""
    return hrc.layout_from_dict({
        "name": "line", "speed": 1.0, "human": list(human), "robot": list(robot),
        "tasks": [{"id": i, "pos": [x, 0], "type": "joint" if j else "single"} for i, x, j in tasks]})


def test_the_spaces_describe_every_observation():
    env = hrc.env.Collaboration(seed=3, belief=True, history=4)
    n = max(len(l.tasks) for l in env.layouts)
    assert env.action_space == {"type": "discrete", "n": n + 1} and env.stand == n
    rng = numpy.random.default_rng(3)
    obs, info = env.reset()
    for episode in range(5):
        steps, _ = play(env, random_choice(rng))
        for obs, reward, terminated, truncated, info in steps:
            assert set(obs) == set(env.observation_space)
            for key, space in env.observation_space.items():
                assert obs[key].shape == space["shape"], key
                assert obs[key].dtype == numpy.dtype(space["dtype"]), key
                if "low" in space:
                    assert (obs[key] >= space["low"]).all(), key
                if "high" in space:
                    assert (obs[key] <= space["high"]).all(), key
            assert reward <= 0
            mask = info["action_mask"]
            assert mask.shape == (n + 1,) and mask.dtype == numpy.int8
            if not (terminated or truncated):
                tasks = len(env.layout.tasks)
                assert list(mask[:tasks]) == list(obs["remaining"][:tasks]) and mask[env.stand] == 1
                assert not mask[tasks:n].any()
                assert abs(obs["belief"].sum() - 1) < 1e-9
                assert (obs["belief"][obs["remaining"] == 0] == 0).all()
            else:
                assert not mask.any()
    assert "belief" not in hrc.env.Collaboration(seed=3).reset()[0]


def test_episodes_are_determined_by_the_seed():
    def episodes(env_seed, reset_seed=None):
        env = hrc.env.Collaboration(seed=env_seed)
        rng = numpy.random.default_rng(0)
        out = []
        for e in range(6):
            steps, first = play(env, random_choice(rng), seed=reset_seed if e == 0 else None)
            out.append((first["layout"], first["seed"], [(r, info["time"]) for _, r, _, _, info in steps],
                        [o["human"].tolist() for o, *_ in steps]))
        return out

    a = episodes(11)
    assert a == episodes(11)
    assert a != episodes(12)
    assert episodes(99, reset_seed=11) == a  # reset(seed=) restarts the stream
    assert len({(layout, seed) for layout, seed, _, _ in a}) == 6


def test_the_return_is_minus_the_completion_time_and_the_end_is_final():
    env = hrc.env.Collaboration(seed=5)
    with pytest.raises(hrc.LogicError):
        env.step(0)
    rng = numpy.random.default_rng(5)
    for e in range(10):
        steps, first = play(env, lambda obs, info: info["optimal_robot"][0] if info["optimal_robot"] else env.stand)
        *_, (obs, reward, terminated, truncated, info) = steps
        assert terminated and not truncated and info["result"]["status"] == "ok"
        assert sum(r for _, r, *_ in steps) == pytest.approx(-info["result"]["completion_time"], abs=1e-9)
        assert not obs["remaining"].any()
        with pytest.raises(hrc.LogicError):
            env.step(0)


def test_invalid_actions_are_refused_and_change_nothing():
    env = hrc.env.Collaboration(seed=2)
    obs, info = env.reset(options={"layout": 0})
    first = env.layout.tasks[0].id
    _, _, _, _, info = env.step(0)
    while 0 in numpy.flatnonzero(info["action_mask"]):  # until task 0 is done
        _, _, _, _, info = env.step(0)
    before = info["time"]
    for bad in (0, -1, env.stand + 1, 1.5, len(env.layout.tasks) + 7):
        with pytest.raises(ValueError):
            env.step(bad)
    assert env.action_mask()[0] == 0 and env.reset is not None and first
    _, _, _, _, info = env.step(int(numpy.flatnonzero(info["action_mask"])[0]))
    assert info["time"] >= before


def test_staying_in_a_deadlock_truncates_and_leaving_ends_it():
    # The scripted human waits on j1 from t = 2; sent to j2, the robot waits there from 3.
    layout = line_layout([("j1", 2, True), ("j2", 7, True)])
    env = hrc.env.Collaboration(layout, human="scripted", order=["j1", "j2"], bezier_b=0, time_limit=30)
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(1)
    assert reward == pytest.approx(-3) and list(obs["waiting"]) == [1, 1] and not (terminated or truncated)
    assert info["optimal_robot"] == [0, 1]  # the waiting human's task is forced first
    stays = env.step(1)
    assert stays[3] and not stays[2] and stays[1] == pytest.approx(-27) and stays[4]["result"]["status"] == "failed"
    env.reset(seed=1)
    env.step(1)
    obs, reward, terminated, truncated, info = env.step(0)  # to j1 (at 8), then asked again
    assert reward == pytest.approx(-5) and not terminated
    obs, reward, terminated, truncated, info = env.step(1)
    assert terminated and info["result"]["completion_time"] == pytest.approx(13)


def test_standing_waits_for_the_human():
    layout = line_layout([("s1", 3, False), ("s2", -3, False)])
    env = hrc.env.Collaboration(layout, human="scripted", order=["s1", "s2"], bezier_b=0)
    obs, info = env.reset(seed=1)
    obs, reward, *_ = env.step(env.stand)
    assert reward == pytest.approx(-3) and list(obs["robot"]) == [10, 0]
    obs, reward, terminated, truncated, info = env.step(env.stand)
    assert terminated and reward == pytest.approx(-6)


@pytest.mark.parametrize("name", hrc.stimuli())
def test_the_optimal_plan_played_out_takes_its_makespan(name):
    # A human that follows the plan on straight paths needs no re-plan: the robot's part of the
    # plan made at the start, played by the agent, completes at exactly the plan's makespan. (A
    # scripted human's order has every task: after its own part it heads for the robot's singles,
    # which can only make them done sooner, and no plan is faster than the optimum.)
    layout = hrc.stimulus(name)
    plan = hrc.allocate(layout)
    order = plan["human"] + [t for t in plan["robot"] if t not in plan["human"]]
    env = hrc.env.Collaboration(layout, human="scripted", order=order, bezier_b=0)
    obs, info = env.reset(seed=4)
    assert info["optimal_makespan"] == plan["makespan"]
    index = {t.id: i for i, t in enumerate(layout.tasks)}
    todo = [index[t] for t in plan["robot"]]

    def follow(obs, info):
        while todo and not info["action_mask"][todo[0]]:
            todo.pop(0)
        return todo[0] if todo else env.stand

    steps, _ = play(env, follow, seed=4)
    assert steps[-1][2]
    assert -sum(r for _, r, *_ in steps) == pytest.approx(plan["makespan"], rel=0, abs=1e-9)


def test_no_episode_beats_the_optimum_and_the_bound_only_rises():
    # The optimum from a state is a lower bound on any continuation (straight paths are the
    # shortest, the human keeps the joint task it waits on), so along an episode it never falls.
    # (Not for the steering human, which completes a task on reaching its disc, short of the
    # centre the plan goes to: docs/python.md.)
    for human, options in (("sees-robot", {}), ("boltzmann", {}), ("optimal", {}), ("epsilon", {"alpha": 0.5})):
        env = hrc.env.Collaboration(seed=21, human=human, **options)
        rng = numpy.random.default_rng(21)
        for e in range(12):
            policy = random_choice(rng) if e % 2 else (
                lambda obs, info: info["optimal_robot"][0] if info["optimal_robot"] else env.stand)
            steps, first = play(env, policy)
            *_, (_, _, terminated, _, end) = steps
            if not terminated:
                continue
            bounds = [first["optimal_completion"]] + [info["optimal_completion"] for *_, info in steps[:-1]]
            assert all(b <= end["result"]["completion_time"] + 1e-9 for b in bounds), (human, e)
            assert all(a <= b + 1e-9 for a, b in zip(bounds, bounds[1:])), (human, e)


ROBOTS = [("fixed", "idle"), ("fixed", "arrivals"), ("fixed", "steps"), ("reactive", "arrivals"),
          ("reactive", "steps"), ("bayesian", "steps")]


@pytest.mark.parametrize("name", hrc.stimuli())
@pytest.mark.parametrize("robot,decisions", ROBOTS)
def test_hrc_s_robots_in_the_environment_meet_hrc_simulate_s_trials(name, robot, decisions):
    # HrcRobot moves the robot from the observation (the belief for the bayesian robot) through the
    # external-robot engine; hrc.simulate runs hrc's own robot through its re-planner. The same
    # episode, the same seed: the same trial.
    layout = hrc.stimulus(name)
    env = hrc.env.Collaboration(layout, seed=len(name), decisions=decisions, belief=robot == "bayesian")
    policy = hrc.env.HrcRobot(env, robot)
    for e in range(3):
        steps, first = play(env, policy)
        result = steps[-1][4]["result"]
        cli = hrc.simulate(layout, robot, seed=first["seed"])
        for key in ("status", "completion_time", "robot_single", "human_single", "both_single", "contested"):
            assert result[key] == cli[key], (key, e)


def test_the_decision_modes_ask_when_they_say():
    layout = hrc.stimulus("candidate-020")
    for decisions in ("idle", "arrivals", "steps"):
        env = hrc.env.Collaboration(layout, seed=8, decisions=decisions)
        policy = hrc.env.HrcRobot(env, "fixed")
        asked = []
        for e in range(4):
            steps, first = play(env, lambda obs, info: (asked.append(info["asked"]), policy(obs, info))[1])
            if decisions == "steps":  # at every step boundary, dt apart
                times = [0.0] + [info["time"] for *_, info in steps[:-1]]
                assert all(b - a <= 0.05 + 1e-9 for a, b in zip(times, times[1:]))
        assert ("human_arrived" in asked) == (decisions != "idle"), decisions
        assert ("step" in asked) == (decisions == "steps"), decisions
        assert "idle" in asked


def test_a_bayesian_agent_with_another_belief_meets_other_trials():
    # The check above can fail: an agent whose inference differs from the trial robot's (beta 2)
    # meets other trials on most stimuli.
    differ = 0
    for name in hrc.stimuli():
        layout = hrc.stimulus(name)
        env = hrc.env.Collaboration(layout, seed=len(name), decisions="steps", belief=True,
                                    inference={"beta": 2.0})
        policy = hrc.env.HrcRobot(env, "bayesian")
        times = []
        for e in range(3):
            steps, first = play(env, policy)
            cli = hrc.simulate(layout, "bayesian", seed=first["seed"])
            times.append(steps[-1][4]["result"]["completion_time"] != cli["completion_time"])
        differ += any(times)
    assert differ >= 5


def test_bad_settings_are_refused():
    with pytest.raises(hrc.ParameterError, match="unknown keyword \"speed\""):
        hrc.env.Collaboration(speed=2)
    with pytest.raises(hrc.ParameterError, match="trajectory"):
        hrc.env.Collaboration(human="trajectory")
    with pytest.raises(hrc.ParameterError):
        hrc.env.Collaboration(human="nobody")
    with pytest.raises(hrc.ParameterError, match="no layouts"):
        hrc.env.Collaboration([])
    with pytest.raises(hrc.ParameterError, match="history"):
        hrc.env.Collaboration(history=0)
    with pytest.raises(hrc.ParameterError, match="decisions"):
        hrc.env.Collaboration(decisions="always")
    with pytest.raises(hrc.ParameterError, match="arrivals"):
        hrc.env.HrcRobot(hrc.env.Collaboration(), "reactive")
    with pytest.raises(hrc.ParameterError, match="belief"):
        hrc.env.HrcRobot(hrc.env.Collaboration(decisions="steps"), "bayesian")
    with pytest.raises(hrc.ParameterError, match="oracle"):
        hrc.env.HrcRobot(hrc.env.Collaboration(), "oracle")
    with pytest.raises(hrc.ParameterError, match="order"):
        hrc.env.Collaboration(order=["s1"])
    with pytest.raises(hrc.ParameterError, match="nope"):
        hrc.env.Collaboration(hrc.stimulus(hrc.stimuli()[0]), human="scripted", order=["nope"])
    with pytest.raises(hrc.InputError, match="not a folder"):
        hrc.env.Collaboration(os.path.join(SRC, "missing-folder"))
    env = hrc.env.Collaboration(os.path.join(SRC, "data", "layouts", "paper"))
    assert len(env.layouts) == 15


def test_as_gymnasium_wraps_the_environment(monkeypatch):
    # Gymnasium is not packaged here: a stand-in with its constructors' signatures checks the
    # wrapper builds its spaces and passes reset and step through.
    made = []

    class Space:
        def __init__(self, *args, **kwargs):
            made.append((type(self).__name__, args, kwargs))

    spaces = types.SimpleNamespace(Discrete=type("Discrete", (Space,), {}), Box=type("Box", (Space,), {}),
                                   Dict=type("Dict", (Space,), {}))

    class Env:
        def reset(self, seed=None, options=None):
            self.seeded = seed

    gymnasium = types.ModuleType("gymnasium")
    gymnasium.Env, gymnasium.spaces = Env, spaces
    monkeypatch.setitem(sys.modules, "gymnasium", gymnasium)
    monkeypatch.setitem(sys.modules, "gymnasium.spaces", spaces)
    env = hrc.env.Collaboration(seed=1)
    wrapped = hrc.env.as_gymnasium(env)
    assert ("Discrete", (env.action_space["n"],), {}) in made
    boxes = [kw["shape"] for name, _, kw in made if name == "Box"]
    assert sorted(boxes) == sorted(v["shape"] for v in env.observation_space.values())
    obs, info = wrapped.reset(seed=4)
    assert wrapped.seeded == 4 and wrapped.action_masks().dtype == bool
    assert len(wrapped.step(info["optimal_robot"][0])) == 5


def test_the_environment_example_runs():
    example = os.path.join(SRC, "python", "examples", "environment.py")
    out = subprocess.run([sys.executable, example, "6"], check=True, capture_output=True, text=True).stdout
    for robot in ("random", "optimal plan", "fixed", "bayesian", "bound"):
        assert robot in out
