"""hrc.env's env.step per call, with the observation for learners (observation="slots", the default)
beside the raw one (observation="raw", the dict the environment had first) and, optionally, an
earlier build's module (its default observation): docs/performance.md "Python".

Each configuration plays the same episodes (the paper's stimuli, the sees-robot human, seeds from 1)
with the same policy, the team-optimal plan's first robot task (info["optimal_robot"]), and times
env.step alone. The configurations run alternately, each round in a fresh interpreter, so that the
machine's drift falls on all alike; the table gives each one's median over the rounds.

Usage: PYTHONPATH=build/python python3 bench/python_env.py [EPISODES] [ROUNDS] [EARLIER_PYTHONPATH]
"""

import json
import os
import statistics
import subprocess
import sys
import time

SETTINGS = [("idle", {}), ("steps, belief", {"decisions": "steps", "belief": True})]


def worker(observation, episodes, setting):
    import hrc.env

    options = dict(SETTINGS[setting][1])
    if observation != "earlier":
        options["observation"] = observation
    env = hrc.env.Collaboration(seed=1, **options)
    seconds, steps = 0.0, 0
    for episode in range(episodes):
        obs, info = env.reset(seed=episode + 1)
        while True:
            action = info["optimal_robot"][0] if info["optimal_robot"] else env.stand
            start = time.perf_counter()
            obs, reward, terminated, truncated, info = env.step(action)
            seconds += time.perf_counter() - start
            steps += 1
            if terminated or truncated:
                break
    print(json.dumps({"us_per_step": 1e6 * seconds / steps, "steps": steps}))


def main():
    episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    earlier = sys.argv[3] if len(sys.argv) > 3 else None
    here = os.environ.get("PYTHONPATH", "")
    configurations = [("slots", here), ("raw", here)] + ([("earlier", earlier)] if earlier else [])
    for setting, (name, _) in enumerate(SETTINGS):
        runs = {c: [] for c, _ in configurations}
        steps = {}
        for _ in range(rounds):
            for configuration, path in configurations:
                out = subprocess.run([sys.executable, __file__, "--worker", configuration, str(episodes), str(setting)],
                                     env=dict(os.environ, PYTHONPATH=path), check=True, capture_output=True,
                                     text=True).stdout
                result = json.loads(out)
                runs[configuration].append(result["us_per_step"])
                steps[configuration] = result["steps"]
        print("%s: %d episodes, median of %d rounds" % (name, episodes, rounds))
        bases = [c for c in ("raw", "earlier") if c in runs]
        for configuration, _ in configurations:
            median = statistics.median(runs[configuration])
            print("  %-8s %7.1f us a step (%.1f to %.1f), %d steps; %s"
                  % (configuration, median, min(runs[configuration]), max(runs[configuration]),
                     steps[configuration], ", ".join("%.2f times %s's" % (median / statistics.median(runs[b]), b)
                                                     for b in bases)))


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        worker(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    else:
        main()
