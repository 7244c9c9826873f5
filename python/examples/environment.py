"""Robot policies in hrc's environment (docs/python.md "The environment"), on
the same episodes: a random one among the valid actions; one that reads the
observation for learners (the nearest task, the human's waiting one first);
one that follows the team-optimal plan from the current state (info); one
that branches (a copy of the environment per valid action, each played on
with the plan); beside hrc's own robots in the same episodes (info["layout"]
and info["seed"] replayed with hrc.simulate) and the exact bound
(info["optimal_completion"] at the start).

Usage: python3 environment.py [EPISODES]
"""

import copy
import sys

import numpy

import hrc
import hrc.env


def random_policy(rng):
    return lambda observation, info: int(rng.choice(numpy.flatnonzero(info["action_mask"])))


def nearest_policy(env):
    # From the observation alone: the task slots' features (env.slot_features) after the global ones.
    feature = env.slot_features.index
    start = len(env.global_features)

    def choose(observation, info):
        vector, mask = observation["observation"], observation["action_mask"]
        slots = vector[start:].reshape(env.max_tasks, len(env.slot_features))
        waited = numpy.flatnonzero(slots[:, feature("human_waits")])
        if len(waited) and mask[waited[0]]:
            return int(waited[0])  # the human waits there for the robot
        robot = vector[env.global_features.index("robot_x"):][:2]
        distance = numpy.hypot(slots[:, feature("x")] - robot[0], slots[:, feature("y")] - robot[1])
        valid = numpy.flatnonzero(mask[:env.max_tasks])
        return int(valid[numpy.argmin(distance[valid])]) if len(valid) else env.stand

    return choose


def plan_policy(env):
    # The robot's first task of the team-optimal plan from now; none: the human does the rest.
    return lambda observation, info: info["optimal_robot"][0] if info["optimal_robot"] else env.stand


def branching_policy(env):
    # Each valid action tried on a copy of the environment, played on with the plan: the copy is the
    # episode as it stands, its simulated human included, so this sees that human's future (a bound
    # on what branching can do, not a robot).
    follow = plan_policy(env)

    def rollout(branch, action):
        total = 0.0
        while True:
            observation, reward, terminated, truncated, info = branch.step(action)
            total += reward
            if terminated or truncated:
                return total
            action = follow(observation, info)

    def choose(observation, info):
        valid = numpy.flatnonzero(info["action_mask"])
        returns = [rollout(copy.deepcopy(env), a) for a in valid]
        return int(valid[int(numpy.argmax(returns))])

    return choose


def play(env, policy, seed):
    """One episode -> (return, its first info)."""
    observation, info = env.reset(seed=seed)
    first, total = info, 0.0
    while True:
        observation, reward, terminated, truncated, info = env.step(policy(observation, info))
        total += reward
        if terminated or truncated:
            return total, first


def main():
    episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 50
    env = hrc.env.Collaboration(human="sees-robot", seed=1)
    rng = numpy.random.default_rng(1)
    policies = {"random": random_policy(rng), "nearest": nearest_policy(env), "optimal plan": plan_policy(env),
                "branching": branching_policy(env)}
    times = {name: [] for name in list(policies) + ["fixed", "bayesian", "bound"]}
    for episode in range(episodes):
        met = set()
        for name, policy in policies.items():
            episode_return, first = play(env, policy, seed=episode)
            times[name].append(-episode_return)
            met.add((first["layout"], first["seed"]))
        assert len(met) == 1  # every policy met the same episode
        times["bound"].append(first["optimal_completion"])
        for robot in ("fixed", "bayesian"):
            times[robot].append(hrc.simulate(env.layout, robot, seed=first["seed"])["completion_time"])
    print("%d episodes on the paper's stimuli against the sees-robot human" % episodes)
    print("%-14s %s" % ("robot", "mean completion time [s]"))
    for name, values in times.items():
        print("%-14s %.3f" % (name, numpy.mean(values)))


if __name__ == "__main__":
    main()
