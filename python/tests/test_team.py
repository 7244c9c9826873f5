"""hrc.env.Team (docs/python.md "Two agents"): with hrc's models on both sides
it is hrc.simulate's trial; a caller's human picking as the scripted human
picks meets hrc.simulate's scripted trial beside each of hrc's robots; a
caller's robot moved as hrc's robots move meets Collaboration's episodes;
random agents on both sides end every episode; bad actions are refused naming
the agent."""

import random

import numpy
import pytest

import hrc
import hrc.env

ROBOTS = ["fixed", "reactive", "oracle", "bayesian"]


def same_trial(result, reference, who=("robot", "human")):
    # Every field of the record but the allocator's wall time, and the sides named "agent" here.
    assert set(result) == set(reference)
    for key in result:
        if key != "allocator_ms" and key not in who:
            assert result[key] == reference[key], key


def play(env, policies, seed=None, layout=None):
    """One episode, each asked agent's action from policies[agent](obs, info) -> (the steps'
    (rewards, terminations, truncations, infos), the first infos)."""
    obs, infos = env.reset(seed=seed, options={"layout": layout} if layout is not None else None)
    first, steps = infos, []
    while env.agents:
        actions = {agent: policies[agent](obs[agent], infos[agent]) for agent in env.agents}
        obs, rewards, terminations, truncations, infos = env.step(actions)
        steps.append((rewards, terminations, truncations, infos))
    return steps, first


@pytest.mark.parametrize("robot", ROBOTS)
def test_hrc_s_models_on_both_sides_are_hrc_simulate_s_trial(robot):
    for k, name in enumerate(hrc.stimuli()):
        layout = hrc.stimulus(name)
        env = hrc.env.Team(layout, human="boltzmann", robot=robot, seed=k)
        obs, infos = env.reset()
        assert env.agents == [] and set(infos) == {"human", "robot"}
        result = infos["robot"]["result"]
        assert result["robot"] == robot and result["human"] == "boltzmann"
        same_trial(result, hrc.simulate(layout, robot, human="boltzmann", seed=infos["robot"]["seed"]), ())
        with pytest.raises(hrc.LogicError):
            env.step({})


@pytest.mark.parametrize("robot", ROBOTS)
def test_a_caller_s_human_picking_as_the_scripted_human_meets_its_trial(robot):
    for k, name in enumerate(hrc.stimuli()):
        layout = hrc.stimulus(name)
        order = [t.id for t in layout.tasks]
        random.Random(k).shuffle(order)
        env = hrc.env.Team(layout, robot=robot, seed=k)
        assert env.possible_agents == ["human", "robot"]

        def scripted(obs, info):  # the first remaining task of the order, as a slot
            mask = info["action_mask"]
            ids = [t.id for t in env.layout.tasks]
            for task in order:
                slot = env.slots.index(ids.index(task))
                if mask[slot]:
                    return slot
            raise AssertionError("no remaining task")

        steps, first = play(env, {"human": scripted})
        result = steps[-1][3]["human"]["result"]
        assert result["human"] == "agent" and result["robot"] == robot
        same_trial(result, hrc.simulate(layout, robot, human="scripted", order=order, seed=first["human"]["seed"]))
        assert sum(r["human"] for r, *_ in steps) == pytest.approx(-result["completion_time"])


@pytest.mark.parametrize("robot,decisions", [("fixed", "idle"), ("fixed", "arrivals"), ("reactive", "arrivals"),
                                             ("reactive", "steps"), ("bayesian", "steps")])
def test_a_caller_s_robot_meets_collaboration_s_episodes(robot, decisions):
    belief = robot == "bayesian"
    team = hrc.env.Team(human="sees-robot", seed=5, decisions=decisions, belief=belief)
    collaboration = hrc.env.Collaboration(seed=5, decisions=decisions, belief=belief)
    mover, reference = hrc.env.HrcRobot(team, robot), hrc.env.HrcRobot(collaboration, robot)
    first_valid = lambda obs, info: int(numpy.flatnonzero(info["action_mask"])[0])
    for policy, other in ((mover, reference), (first_valid, first_valid)):
        for _ in range(4):  # the two side by side, step for step
            team_obs, infos = team.reset()
            obs, info = collaboration.reset()
            assert team.agents == ["robot"] and info["seed"] == infos["robot"]["seed"]
            while team.agents:
                numpy.testing.assert_array_equal(team_obs["robot"]["observation"], obs["observation"])
                numpy.testing.assert_array_equal(infos["robot"]["action_mask"], info["action_mask"])
                assert infos["robot"]["asked"] == info["asked"]
                team_obs, rewards, terminations, truncations, infos = team.step(
                    {"robot": policy(team_obs["robot"], infos["robot"])})
                obs, reward, terminated, truncated, info = collaboration.step(other(obs, info))
                assert rewards["robot"] == reward == rewards["human"]
                assert (terminations["robot"], truncations["robot"]) == (terminated, truncated)
            assert terminated or truncated
            same_trial(infos["robot"]["result"], info["result"])


def test_random_agents_on_both_sides_end_every_episode():
    env = hrc.env.Team(seed=11, decisions="arrivals")
    rng = random.Random(3)
    pick = lambda obs, info: rng.choice(list(numpy.flatnonzero(info["action_mask"])))
    both = 0
    for _ in range(200):
        obs, infos = env.reset()
        while env.agents:
            both += len(env.agents) == 2
            for agent in ("human", "robot"):  # asked or not, as its mask says
                assert infos[agent]["action_mask"].any() == (agent in env.agents)
            obs, rewards, terminations, truncations, infos = env.step({a: pick(obs[a], infos[a]) for a in env.agents})
        assert terminations["robot"] and not truncations["robot"], infos["robot"]["result"]
        assert infos["human"]["result"]["status"] == "ok"
    assert both > 200  # both agents are asked at once at every start, and at instants later on


def test_bad_actions_are_refused_naming_the_agent_and_change_nothing():
    env = hrc.env.Team(hrc.stimulus(hrc.stimuli()[0]), seed=2)
    obs, infos = env.reset()
    assert env.agents == ["human", "robot"]  # both at the start
    cases = [({"robot": 0}, "no action for the human"), ({"human": 0}, "no action for the robot"),
             ({"human": 0, "robot": 0, "nobody": 1}, "'nobody' is not an agent"),
             ({"human": 1.0, "robot": 0}, "the human's action: 1.0 is not an integer"),
             ({"human": True, "robot": 0}, "the human's action: True is not an integer"),
             ({"human": 0, "robot": "a"}, "the robot's action: 'a' is not an integer"),
             ({"human": env.max_tasks, "robot": 0}, "the human never stands"),
             ({"human": 0, "robot": env.max_tasks + 1}, "the robot's action"), ([0, 0], "not a dict")]
    for actions, message in cases:
        with pytest.raises(hrc.ParameterError, match=message):
            env.step(actions)
    fresh = hrc.env.Team(hrc.stimulus(hrc.stimuli()[0]), seed=2)
    fresh.reset()
    # The refusals changed nothing: the same step as a fresh episode's.
    (obs, _, _, _, infos), (fresh_obs, _, _, _, fresh_infos) = [t.step({"human": 0, "robot": 0}) for t in (env, fresh)]
    numpy.testing.assert_array_equal(obs["robot"]["observation"], fresh_obs["robot"]["observation"])
    assert infos["robot"]["time"] == fresh_infos["robot"]["time"] > 0
    # Play on until one agent alone is asked, with a task it may not take.
    k, rng = len(env.layout.tasks), random.Random(1)
    while len(env.agents) != 1 or infos[env.agents[0]]["action_mask"][:k].all():
        if not env.agents:
            obs, infos = env.reset()
        obs, _, _, _, infos = env.step({a: rng.choice(list(numpy.flatnonzero(infos[a]["action_mask"])))
                                        for a in env.agents})
    asked, = env.agents
    other = "robot" if asked == "human" else "human"
    with pytest.raises(hrc.ParameterError, match="the %s is not asked now" % other):
        env.step({asked: int(numpy.flatnonzero(infos[asked]["action_mask"])[0]), other: 0})
    masked = [s for s in range(len(env.layout.tasks)) if not infos[asked]["action_mask"][s]][0]
    with pytest.raises(hrc.ParameterError, match="the %s's action %d" % (asked, masked)):
        env.step({asked: masked})
    assert env.agents == [asked]


def test_bad_settings_are_refused():
    layout = hrc.stimulus(hrc.stimuli()[0])
    for settings, message in [({"robot": "nobody"}, "robot 'nobody'"), ({"human": 3}, "human 3"),
                              ({"human_model": "steering"}, "cannot be the caller's human"),
                              ({"human_model": "scripted"}, "picks its own order"),
                              ({"beta_choice": 2.0}, "beta_choice sets how hrc's human picks"),
                              ({"human": "boltzmann", "bezier_b": -1.0}, "motion parameter b"),
                              ({"human": "boltzmann", "human_model": "optimal"}, "human_model"),
                              ({"robot": "fixed", "decisions": "steps"}, "decisions"),
                              ({"robot": "fixed", "belief": True}, "belief")]:
        with pytest.raises(hrc.ParameterError, match=message):
            hrc.env.Team(layout, **settings)
    with pytest.raises(hrc.ParameterError, match="agent 'x'"):
        hrc.env.Team(layout).observation_space("x")
    env = hrc.env.Team(layout)
    assert env.action_space("human")["n"] == len(layout.tasks) and env.action_space("robot")["n"] == env.stand + 1
    assert env.observation_space("human")["action_mask"]["shape"] == (len(layout.tasks),)
    env.reset(seed=1)
    with pytest.raises(hrc.Error, match="does not pickle"):
        __import__("pickle").dumps(env)
