"""Two robot policies in hrc's environment (docs/python.md "The environment"):
a random one, and one that follows the team-optimal plan from the current
state at every decision, beside hrc's own robots on the same episodes (each
episode's layout and seed, info["layout"] and info["seed"], replayed with
hrc.simulate) and the exact bound (info["optimal_completion"] at the start).

Usage: python3 environment.py [EPISODES]
"""

import sys

import numpy

import hrc
import hrc.env


def random_policy(rng):
    return lambda observation, info: int(rng.choice(numpy.flatnonzero(info["action_mask"])))


def optimal_policy(env):
    # The robot's first task of the team-optimal plan from now; none: the human does the rest.
    return lambda observation, info: info["optimal_robot"][0] if info["optimal_robot"] else env.stand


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
    times = {"random": [], "optimal plan": [], "fixed": [], "bayesian": [], "bound": []}
    for episode in range(episodes):
        random_return, first = play(env, random_policy(rng), seed=episode)
        optimal_return, again = play(env, optimal_policy(env), seed=episode)
        assert (again["layout"], again["seed"]) == (first["layout"], first["seed"])  # the same episode
        times["random"].append(-random_return)
        times["optimal plan"].append(-optimal_return)
        times["bound"].append(first["optimal_completion"])
        for robot in ("fixed", "bayesian"):
            r = hrc.simulate(env.layout, robot, seed=first["seed"])
            times[robot].append(r["completion_time"])
    print("%d episodes on the paper's stimuli against the sees-robot human" % episodes)
    print("%-14s %s" % ("robot", "mean completion time [s]"))
    for name, values in times.items():
        print("%-14s %.3f" % (name, numpy.mean(values)))


if __name__ == "__main__":
    main()
