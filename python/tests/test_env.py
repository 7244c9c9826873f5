"""hrc.env.Collaboration (docs/python.md "The environment"): its contract
(spaces, seeding, termination, masking), the observation for learners (its
canonical slots and frame by hand), that every valid action can lead to the
end (masked random episodes are never truncated; the masked traps by hand),
the exact optimum it reports (the optimal plan played out is its makespan; no
episode beats the bound), its errors, pickling and deep copies mid-episode,
and agents moving the robot as hrc's fixed, reactive and bayesian robots would
meeting the trials hrc.simulate runs with those robots, with either
observation.

HRC_ENV_EPISODES sets the masked random episodes per decision mode (default
100; 1000 is the issue's check)."""

import copy
import json
import os
import pickle
import random
import subprocess
import sys
import types

import numpy
import pytest

import hrc
import hrc.env

SRC = os.environ["HRC_SOURCE_DIR"]
EPISODES = int(os.environ.get("HRC_ENV_EPISODES", "100"))


def play(env, choose, seed=None, layout=None):
    """One episode -> (the (obs, reward, terminated, truncated, info) of every step, the first info)."""
    obs, info = env.reset(seed=seed, options={"layout": layout} if layout is not None else None)
    first, steps = info, []
    while True:
        obs, reward, terminated, truncated, info = env.step(choose(obs, info))
        steps.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            return steps, first


def random_choice(rng):
    return lambda obs, info: int(rng.choice(numpy.flatnonzero(info["action_mask"])))


def first_valid(obs, info):
    return int(numpy.flatnonzero(info["action_mask"])[0])


def plan_following(env):
    return lambda obs, info: info["optimal_robot"][0] if info["optimal_robot"] else env.stand


def line_layout(tasks, human=(0, 0), robot=(10, 0)):
    """Tasks [(id, x, joint)] on the x axis."""
    return hrc.layout_from_dict({
        "name": "line", "speed": 1.0, "human": list(human), "robot": list(robot),
        "tasks": [{"id": i, "pos": [x, 0], "type": "joint" if j else "single"} for i, x, j in tasks]})


def table(env, obs):
    """The slots observation's per-slot features: {name: column over the slots}."""
    rows = obs["observation"][len(env.global_features):].reshape(env.max_tasks, len(env.slot_features))
    return {name: rows[:, k] for k, name in enumerate(env.slot_features)}


@pytest.mark.parametrize("observation", ["slots", "raw"])
def test_the_spaces_describe_every_observation(observation):
    env = hrc.env.Collaboration(seed=3, belief=True, history=4, observation=observation)
    n = max(len(l.tasks) for l in env.layouts)
    assert env.action_space == {"type": "discrete", "n": n + 1} and env.stand == n == env.max_tasks
    rng = numpy.random.default_rng(3)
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
            k = len(env.layout.tasks)
            if observation == "slots":
                assert (obs["action_mask"] == mask).all()
                t = table(env, obs)
                assert list(t["present"]) == [1] * k + [0] * (n - k)
                assert not obs["observation"][len(env.global_features) + k * len(env.slot_features):].any()
                remaining, belief = t["remaining"][:k], t["belief"][:k]
                assert sum(t["robot_target"]) == (info.get("robot_target", -1) >= 0)
                if info.get("robot_target", -1) >= 0:
                    assert t["robot_target"][info["robot_target"]] == 1
            else:
                remaining, belief = obs["remaining"][:k], obs["belief"][:k]
                assert not obs["remaining"][k:].any() and not obs["tasks"][k:].any()
            if not (terminated or truncated):
                assert (mask[:k] <= remaining).all() and not mask[k:n].any() and mask.any()
                assert not info["optimal_robot"] or mask[info["optimal_robot"][0]]  # the plan's next: valid
                if info["asked"] != "deadlock":  # where only the human's joint task and the singles are valid
                    assert (mask[:k] == remaining).all()
                assert abs(belief.sum() - 1) < 1e-6
                assert (belief[remaining == 0] == 0).all()
            else:
                assert not mask.any()
    plain = hrc.env.Collaboration(seed=3, observation=observation)
    assert "belief" not in plain.observation_space and "belief" not in plain.slot_features


def test_the_slots_are_in_one_order_whatever_the_file_s():
    # The same layout with its tasks in another order in the file: the same slots (the same
    # tasks in each), the same observation, to the bit.
    for name in hrc.stimuli()[:6]:
        layout = hrc.stimulus(name)
        d = json.loads(layout.to_json())
        random.Random(name).shuffle(d["tasks"])
        d["tasks"].reverse()
        shuffled = hrc.layout_from_dict(d)
        assert [t.id for t in shuffled.tasks] != [t.id for t in layout.tasks]
        envs = [hrc.env.Collaboration(l, seed=1, belief=True) for l in (layout, shuffled)]
        (a, _), (b, _) = (env.reset() for env in envs)
        assert (a["observation"] == b["observation"]).all()
        ids = [[env.layout.tasks[i].id for i in env.slots] for env in envs]
        assert ids[0] == ids[1]
        # By the distance from the robot's start, then from the human's.
        key = [(numpy.hypot(*numpy.subtract(layout.tasks[layout.task_index(i)].pos, layout.robot)),
                numpy.hypot(*numpy.subtract(layout.tasks[layout.task_index(i)].pos, layout.human))) for i in ids[0]]
        assert key == sorted(key)


def test_the_observation_by_hand():
    # j1 (joint) at -2, s1 at 3; the human at 0, the robot at 10: the box is x in [-2, 10], so the
    # origin is (-2, 0), the unit of length 12 and of time 12 s. Slot 0 is s1 (7 from the robot),
    # slot 1 j1 (12). The scripted human does s1 (t = 3) then waits on j1 (t = 8).
    layout = line_layout([("j1", -2, True), ("s1", 3, False)])
    env = hrc.env.Collaboration(layout, human="scripted", order=["s1", "j1"], bezier_b=0, history=2)
    assert env.global_features == ("human_x", "human_y", "robot_x", "robot_y", "time",
                                   "history_0_x", "history_0_y", "history_1_x", "history_1_y")
    assert env.slot_features == hrc.env.SLOT_FEATURES
    obs, info = env.reset(seed=1)
    assert env.slots == [1, 0]
    g = obs["observation"][:len(env.global_features)]
    assert g.tolist() == pytest.approx([2 / 12, 0, 1, 0, 0, 2 / 12, 0, 2 / 12, 0])
    t = table(env, obs)
    assert t["present"].tolist() == [1, 1] and t["joint"].tolist() == [0, 1]
    assert t["x"].tolist() == pytest.approx([5 / 12, 0]) and t["y"].tolist() == [0, 0]
    assert t["remaining"].tolist() == [1, 1] and not t["robot_target"].any()
    assert obs["action_mask"].tolist() == [1, 1, 1]  # the human moves: standing waits for it
    obs, reward, *_, info = env.step(env.stand)
    assert reward == pytest.approx(-3) and info["asked"] == "idle"
    t = table(env, obs)
    assert obs["observation"][0] == pytest.approx(5 / 12) and obs["observation"][4] == pytest.approx(3 / 12)
    assert t["remaining"].tolist() == [0, 1] and obs["action_mask"].tolist() == [0, 1, 1]  # it picks j1 next
    obs, reward, *_, info = env.step(env.stand)
    assert reward == pytest.approx(-5) and info["time"] == pytest.approx(8)
    t = table(env, obs)
    assert t["human_waits"].tolist() == [0, 1] and not t["robot_waits"].any()
    assert obs["action_mask"].tolist() == [0, 1, 0]  # standing now would wait for ever
    assert info["optimal_robot"] == [1] and info["optimal_makespan"] == pytest.approx(12)
    assert info["human"] == (-2, 0) and info["robot"] == (10, 0)
    obs, reward, terminated, truncated, info = env.step(1)
    assert terminated and reward == pytest.approx(-12) and info["result"]["completion_time"] == pytest.approx(20)


def test_episodes_are_determined_by_the_seed():
    def episodes(env_seed, reset_seed=None):
        env = hrc.env.Collaboration(seed=env_seed)
        rng = numpy.random.default_rng(0)
        out = []
        for e in range(6):
            steps, first = play(env, random_choice(rng), seed=reset_seed if e == 0 else None)
            out.append((first["layout"], first["seed"], [(r, info["time"]) for _, r, _, _, info in steps],
                        [info["human"] for *_, info in steps]))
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
    for e in range(10):
        steps, first = play(env, plan_following(env))
        *_, (obs, reward, terminated, truncated, info) = steps
        assert terminated and not truncated and info["result"]["status"] == "ok"
        assert sum(r for _, r, *_ in steps) == pytest.approx(-info["result"]["completion_time"], abs=1e-9)
        assert not table(env, obs)["remaining"].any()
        with pytest.raises(hrc.LogicError):
            env.step(0)


def test_invalid_actions_are_refused_with_what_is_wrong_and_change_nothing():
    env = hrc.env.Collaboration(seed=2, observation="raw")
    obs, info = env.reset(options={"layout": "candidate-011"})  # 5 tasks; the environment has 6 slots
    assert env.layout.name == "candidate-011" and env.max_tasks == 6
    _, _, _, _, info = env.step(numpy.int64(0))  # a numpy integer is an action
    while info["action_mask"][0]:  # until task 0 is done
        _, _, _, _, info = env.step(0)
    before, mask = info["time"], info["action_mask"]
    for bad, message in ((0, "0, task s1, is done"), (-1, "-1 is not one of 0 to 6"), (7, "7 is not one of 0 to 6"),
                         (5, "5 is no task of candidate-011, which has 5"), (1.0, ": 1.0 is not an integer"),
                         (True, ": True is not an integer"), (numpy.bool_(True), ": True is not an integer"),
                         ("1", ": '1' is not an integer"), (None, ": None is not an integer")):
        with pytest.raises(hrc.ParameterError, match="step: action" + ("" if message[0] == ":" else " ") + message):
            env.step(bad)
    assert (env.action_mask() == mask).all() and env._trial.time == before
    _, _, _, _, info = env.step(numpy.flatnonzero(mask)[0])
    assert info["time"] >= before


def test_traps_are_masked_and_say_why():
    # The scripted human waits on j1 from t = 2; sent to j2, the robot waits there from 3: a
    # deadlock, where neither staying nor standing could ever end the trial.
    layout = line_layout([("j1", 2, True), ("j2", 7, True)])
    env = hrc.env.Collaboration(layout, human="scripted", order=["j1", "j2"], bezier_b=0, observation="raw")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(1)
    assert reward == pytest.approx(-3) and list(obs["waiting"]) == [1, 1] and info["asked"] == "deadlock"
    assert info["action_mask"].tolist() == [1, 0, 0]
    assert info["optimal_robot"] == [0, 1]  # the waiting human's task is forced first
    with pytest.raises(hrc.ParameterError, match="task j2, is not valid now: in the deadlock, the human waits on "
                                                 "joint task j1, which it never leaves, so the robot would only wait "
                                                 "again at j2"):
        env.step(1)
    with pytest.raises(hrc.ParameterError, match="stand, is not valid now: the human waits on joint task j1"):
        env.step(env.stand)
    obs, reward, terminated, truncated, info = env.step(0)  # to j1 (at 8), then asked again
    assert reward == pytest.approx(-5) and not terminated
    obs, reward, terminated, truncated, info = env.step(1)
    assert terminated and info["result"]["completion_time"] == pytest.approx(13)

    # The optimal human leaves singles at 9 and 11 to the robot (at 10): it has nothing to do, so
    # standing is masked; it looks again at each completion, after the robot's decision, so then
    # standing is valid, and answered by being asked again at once.
    env = hrc.env.Collaboration(line_layout([("s1", 9, False), ("s2", 11, False)]), human="optimal",
                                bezier_b=0, observation="raw")
    obs, info = env.reset(seed=1)
    assert info["action_mask"].tolist() == [1, 1, 0]
    with pytest.raises(hrc.ParameterError, match="the human has nothing to do either"):
        env.step(env.stand)
    obs, reward, terminated, truncated, info = env.step(0)
    assert info["time"] == pytest.approx(1) and info["action_mask"].tolist() == [0, 1, 1]
    obs, reward, terminated, truncated, info = env.step(env.stand)
    assert reward == 0 and info["asked"] == "idle" and info["action_mask"].tolist() == [0, 1, 0]
    obs, reward, terminated, truncated, info = env.step(1)
    assert terminated and info["result"]["completion_time"] == pytest.approx(3)


def test_a_policy_that_stands_on_purpose_meets_the_time_limit():
    # The time limit stays: a robot that stands whenever it may leaves the human to walk to every
    # single task alone, and a short limit ends the trial first.
    env = hrc.env.Collaboration(seed=3, time_limit=4)
    lazy = lambda obs, info: env.stand if info["action_mask"][env.stand] else first_valid(obs, info)
    steps, _ = play(env, lazy)
    *_, (obs, reward, terminated, truncated, info) = steps
    assert truncated and not terminated and info["result"]["status"] == "failed"
    assert sum(r for _, r, *_ in steps) == pytest.approx(-4)
    assert play(hrc.env.Collaboration(seed=3), lazy)[0][-1][2]  # it ends, given the time


def test_standing_waits_for_the_human():
    layout = line_layout([("s1", 3, False), ("s2", -3, False)])
    env = hrc.env.Collaboration(layout, human="scripted", order=["s1", "s2"], bezier_b=0, observation="raw")
    obs, info = env.reset(seed=1)
    obs, reward, *_ = env.step(env.stand)
    assert reward == pytest.approx(-3) and list(obs["robot"]) == [10, 0]
    obs, reward, terminated, truncated, info = env.step(env.stand)
    assert terminated and reward == pytest.approx(-6)


@pytest.mark.parametrize("decisions", ["idle", "arrivals", "steps"])
def test_masked_random_episodes_end(decisions):
    # Every valid action can lead to the end (docs/python.md "The environment"): random ones,
    # among the valid, end every episode on the shipped stimuli, over a few seeds.
    truncated = 0
    for seed in range(4):
        env = hrc.env.Collaboration(seed=seed, decisions=decisions)
        rng = numpy.random.default_rng(seed)
        for e in range(EPISODES // 4):
            steps, _ = play(env, random_choice(rng))
            truncated += steps[-1][3]
    assert truncated == 0
    # ... and so does always taking the first valid action, in either observation.
    for observation in ("slots", "raw"):
        env = hrc.env.Collaboration(seed=1, decisions=decisions, observation=observation)
        steps, _ = play(env, first_valid, seed=3)
        assert steps[-1][2] and len(steps) < 1000


@pytest.mark.parametrize("human,options", [("optimal", {}), ("epsilon", {"alpha": 0.5}), ("boltzmann", {}),
                                           ("steering", {})])
def test_masked_random_episodes_end_with_every_human(human, options):
    # The optimal and epsilon humans may have nothing to do; the steering one moves by its samples.
    env = hrc.env.Collaboration(seed=7, human=human, **options)
    rng = numpy.random.default_rng(7)
    for e in range(15):
        steps, _ = play(env, random_choice(rng))
        assert steps[-1][2], (human, e)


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
    todo = [env.slots.index(layout.task_index(t)) for t in plan["robot"]]  # as actions: slots
    assert info["optimal_robot"] == todo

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
            steps, first = play(env, random_choice(rng) if e % 2 else plan_following(env))
            *_, (_, _, terminated, _, end) = steps
            assert terminated, (human, e)
            bounds = [first["optimal_completion"]] + [info["optimal_completion"] for *_, info in steps[:-1]]
            assert all(b <= end["result"]["completion_time"] + 1e-9 for b in bounds), (human, e)
            assert all(a <= b + 1e-9 for a, b in zip(bounds, bounds[1:])), (human, e)


ROBOTS = [("fixed", "idle"), ("fixed", "arrivals"), ("fixed", "steps"), ("reactive", "arrivals"),
          ("reactive", "steps"), ("bayesian", "steps")]


@pytest.mark.parametrize("observation", ["slots", "raw"])
@pytest.mark.parametrize("name", hrc.stimuli())
@pytest.mark.parametrize("robot,decisions", ROBOTS)
def test_hrc_s_robots_in_the_environment_meet_hrc_simulate_s_trials(name, robot, decisions, observation):
    # HrcRobot moves the robot from the observation (the belief for the bayesian robot) through the
    # external-robot engine; hrc.simulate runs hrc's own robot through its re-planner. The same
    # episode, the same seed: the same trial.
    layout = hrc.stimulus(name)
    env = hrc.env.Collaboration(layout, seed=len(name), decisions=decisions, belief=robot == "bayesian",
                                observation=observation)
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
        env = hrc.env.Collaboration(layout, seed=8, decisions=decisions, observation="raw")
        policy = hrc.env.HrcRobot(env, "fixed")
        asked, waited_through = [], 0
        for e in range(4):
            steps, first = play(env, lambda obs, info: (asked.append(info["asked"]), policy(obs, info))[1])
            if decisions == "steps":  # at every step boundary, dt apart, while the human moves
                for (obs, *_, a), (*_, b) in zip(steps, steps[1:]):
                    if not obs["waiting"][0]:
                        assert b["time"] - a["time"] <= 0.05 + 1e-9
                    waited_through += b["time"] - a["time"] > 0.05 + 1e-9
        assert ("human_arrived" in asked) == (decisions != "idle"), decisions
        assert ("step" in asked) == (decisions == "steps"), decisions
        assert "idle" in asked
        if decisions == "steps":
            assert waited_through > 0  # not asked while the human waits on a joint task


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


def same_steps(a, b):
    """Two runs of steps ((obs, reward, terminated, truncated, info) each) are the same, to the bit
    (but the allocator's wall time in the final record)."""
    assert len(a) == len(b)
    for (oa, ra, ta, ua, ia), (ob, rb, tb, ub, ib) in zip(a, b):
        assert set(oa) == set(ob) and all((oa[k] == ob[k]).all() for k in oa)
        assert (ra, ta, ua) == (rb, tb, ub)
        ia, ib = dict(ia), dict(ib)
        if "result" in ia:
            ia["result"], ib["result"] = ({k: v for k, v in i["result"].items() if k != "allocator_ms"}
                                          for i in (ia, ib))
        assert ia.keys() == ib.keys()
        for k in ia:
            assert numpy.array_equal(ia[k], ib[k]) if k == "action_mask" else ia[k] == ib[k], k


@pytest.mark.parametrize("observation,decisions", [("slots", "steps"), ("raw", "idle"), ("slots", "arrivals")])
def test_a_copy_or_a_pickle_mid_episode_goes_on_as_the_original(observation, decisions):
    # A planner's branch: copied (or pickled) after some decisions, the copy and the original,
    # given the same actions, give the same observations, rewards and infos; stepping one leaves
    # the other as it was.
    env = hrc.env.Collaboration(seed=13, belief=True, decisions=decisions, observation=observation, history=3)
    rng = numpy.random.default_rng(13)
    for episode in range(4):
        obs, info = env.reset()
        for _ in range(3 + episode):
            obs, reward, terminated, truncated, info = env.step(random_choice(rng)(obs, info))
            if terminated:
                break
        if terminated:
            continue
        copies = [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]
        actions = numpy.random.default_rng(episode)
        picks = []

        def choose(obs, info):
            picks.append(int(actions.choice(numpy.flatnonzero(info["action_mask"]))))
            return picks[-1]

        def go_on(e, replay):
            out = []
            for a in replay:
                out.append(e.step(a))
            return out

        # The first copy runs ahead on its own (random valid actions); then the original, untouched
        # meanwhile, and the pickled copy follow with the same actions.
        ahead = []
        obs_c, info_c = obs, info
        while True:
            step = copies[0].step(choose(obs_c, info_c))
            ahead.append(step)
            obs_c, _, terminated, truncated, info_c = step
            if terminated or truncated:
                break
        assert (env.action_mask() == info["action_mask"]).all() and env._trial.time == info["time"]
        same_steps(ahead, go_on(env, picks))
        same_steps(ahead, go_on(copies[1], picks))


def test_copies_before_and_after_an_episode():
    env = hrc.env.Collaboration(seed=6, observation="raw")
    fresh = [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]  # never reset: nothing to play again
    for e in fresh:
        with pytest.raises(hrc.LogicError, match="before reset"):
            e.step(0)
    first = [e.reset()[1] for e in [env] + fresh]
    assert len({(i["layout"], i["seed"]) for i in first}) == 1  # the stream was copied too
    steps, _ = play(env, plan_following(env), seed=6)
    ended = [copy.deepcopy(env), pickle.loads(pickle.dumps(env))]
    following = env.reset()[1]
    for e in ended:
        with pytest.raises(hrc.LogicError, match="after the episode ended"):
            e.step(0)
        assert not e.action_mask().any()
        assert (e.reset()[1]["layout"], e._seed) == (following["layout"], following["seed"])


def test_a_layout_pickles_exactly():
    for name in hrc.stimuli()[:3]:
        layout = hrc.stimulus(name)
        again = pickle.loads(pickle.dumps(layout))
        assert again.to_json() == layout.to_json() and again.name == layout.name
        assert [(t.id, t.joint, t.pos) for t in again.tasks] == [(t.id, t.joint, t.pos) for t in layout.tasks]
    odd = line_layout([("a", 0.1 + 0.2, True), ("b", 1 / 3, False)], human=(1e-300, -0.0))
    again = copy.deepcopy(odd)
    assert [t.pos for t in again.tasks] == [t.pos for t in odd.tasks] and again.human == odd.human
    with pytest.raises(hrc.InputError, match="pickled hrc.Layout"):
        hrc.Layout.__new__(hrc.Layout).__setstate__(("x", 1.0, (0, 0), (1, 1), [("s", "single", 1.0)]))
    with pytest.raises(hrc.InputError, match="pickled hrc.Layout"):
        hrc.Layout.__new__(hrc.Layout).__setstate__(("x", 1.0, (0, 0), (1, 1), []))


def test_bad_settings_are_refused():
    with pytest.raises(hrc.ParameterError, match="unknown keyword \"speed\""):
        hrc.env.Collaboration(speed=2)
    with pytest.raises(hrc.ParameterError, match="trajectory"):
        hrc.env.Collaboration(human="trajectory")
    with pytest.raises(hrc.ParameterError):
        hrc.env.Collaboration(human="nobody")
    with pytest.raises(hrc.ParameterError, match="human 42"):
        hrc.env.Collaboration(human=42)
    with pytest.raises(hrc.ParameterError, match="no layouts"):
        hrc.env.Collaboration([])
    with pytest.raises(hrc.ParameterError, match=r"layouts\[1\] 'x' is not an hrc.Layout"):
        hrc.env.Collaboration([hrc.stimulus("candidate-011"), "x"])
    with pytest.raises(hrc.ParameterError, match="layouts 3"):
        hrc.env.Collaboration(3)
    with pytest.raises(hrc.ParameterError, match="history"):
        hrc.env.Collaboration(history=0)
    with pytest.raises(hrc.ParameterError, match="history: 2.5 is not an integer"):
        hrc.env.Collaboration(history=2.5)
    with pytest.raises(hrc.ParameterError, match="belief: 'yes' is not True or False"):
        hrc.env.Collaboration(belief="yes")
    with pytest.raises(hrc.ParameterError, match="dt: 'x' is not a number"):
        hrc.env.Collaboration(dt="x")
    with pytest.raises(hrc.ParameterError, match="dt"):
        hrc.env.Collaboration(dt=-1)
    with pytest.raises(hrc.ParameterError, match="seed: 'a' is not an integer"):
        hrc.env.Collaboration(seed="a")
    with pytest.raises(hrc.ParameterError, match="decisions"):
        hrc.env.Collaboration(decisions="always")
    with pytest.raises(hrc.ParameterError, match="observation 'pixels' is not one of \"slots\", \"raw\""):
        hrc.env.Collaboration(observation="pixels")
    with pytest.raises(hrc.ParameterError, match="max_tasks 5 is below the 6 tasks of layout candidate-"):
        hrc.env.Collaboration(max_tasks=5)
    with pytest.raises(hrc.ParameterError, match="inference"):
        hrc.env.Collaboration(inference=[1])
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
    env = hrc.env.Collaboration(os.path.join(SRC, "data", "layouts", "paper"), max_tasks=8)
    assert len(env.layouts) == 15 and env.action_space["n"] == 9


def test_bad_reset_options_are_refused_and_change_nothing():
    env = hrc.env.Collaboration(seed=4)
    big = line_layout([("s%d" % i, i + 1, False) for i in range(7)])
    for options, message in (({"layout": 99}, r'options\["layout"\] 99 is not the index of one of the '
                                                r"environment's 15 layouts \(0 to 14\)"),
                             ({"layout": -1}, r'options\["layout"\] -1 is not the index'),
                             ({"layout": "candidate-999"}, r'options\["layout"\] "candidate-999" is not the name of one'),
                             ({"layout": big}, r'options\["layout"\] line has 7 tasks, more than the environment.s max_tasks 6'),
                             ({"layout": 1.5}, r'options\["layout"\]: 1.5 is not an integer'),
                             ({"layout": True}, r'options\["layout"\]: True is not an integer'),
                             ({"layuot": 1}, "unknown option 'layuot' \\(the options: layout\\)"),
                             ([("layout", 1)], r"options \[\('layout', 1\)\] is not a dict")):
        with pytest.raises(hrc.ParameterError, match="reset: " + message):
            env.reset(options=options)
    with pytest.raises(hrc.ParameterError, match="reset: seed: 'x' is not an integer"):
        env.reset(seed="x")
    info, fresh = env.reset()[1], hrc.env.Collaboration(seed=4).reset()[1]
    assert (info["layout"], info["seed"]) == (fresh["layout"], fresh["seed"])  # the stream did not move
    assert env.reset(options={"layout": numpy.int32(3)})[1]["layout"] == env.layouts[3].name
    assert env.reset(options={"layout": "candidate-020"})[1]["layout"] == "candidate-020"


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
    assert (wrapped.action_masks() == obs["action_mask"].astype(bool)).all()
    assert len(wrapped.step(info["optimal_robot"][0])) == 5


def test_the_environment_example_runs():
    example = os.path.join(SRC, "python", "examples", "environment.py")
    out = subprocess.run([sys.executable, example, "6"], check=True, capture_output=True, text=True).stdout
    for robot in ("random", "optimal plan", "fixed", "bayesian", "bound"):
        assert robot in out
