"""The Python module's overhead (docs/performance.md "Python"), measured side
by side in one run: hrc.experiment against the CLI's hrc experiment (the same
settings), a Python robot policy against hrc's own robot on the same
trials (the time per trial, and per hook call), and hrc.env's step beside
hrc.simulate's trials on the same episodes.
Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python_module.py HRC_BINARY [PARTICIPANTS] [REPEATS]
(hrc.env plays 2 x PARTICIPANTS episodes.)
"""

import statistics
import subprocess
import sys
import time

import hrc

hrc_binary = sys.argv[1]
participants = int(sys.argv[2]) if len(sys.argv) > 2 else 196
repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 3


class PythonReactive:
    name = "reactive"

    def on_human_arrived(self, context, task):
        context.replan()


class PythonObserver(PythonReactive):
    """The reactive robot with a hook at every observation step that does nothing."""

    def on_observation(self, context, previous, current):
        pass


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def cli():
    subprocess.run([hrc_binary, "experiment", "--participants", str(participants)], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def module():
    hrc.experiment(participants=participants)  # a DataFrame (pandas installed)


runs = {"hrc experiment (CLI)": [], "hrc.experiment (module)": []}
for _ in range(repeats):  # alternating, so that both see the same machine
    runs["hrc experiment (CLI)"].append(timed(cli))
    runs["hrc.experiment (module)"].append(timed(module))
trials = participants * 15 * 3
print("%d participants, %d trials, 2 threads, %d runs each, alternating:" % (participants, trials, repeats))
for name, t in runs.items():
    print("  %-26s median %.3f s (min %.3f, max %.3f)" % (name, statistics.median(t), min(t), max(t)))

# A Python policy in the reactive robot's place, one thread, the reactive slots only.
slots = participants * 15
kinds = {"C++ reactive": None, "Python reactive": lambda r: PythonReactive() if r == "reactive" else None,
         "Python reactive + a no-op on_observation": lambda r: PythonObserver() if r == "reactive" else None}
per = {k: [] for k in kinds}
for _ in range(repeats):
    for k, factory in kinds.items():
        per[k].append(timed(lambda: hrc.experiment(participants=participants, jobs=1, dataframe=False,
                                                   policy=factory)))
print("the same %d trials on one thread (%d of them with the reactive robot):" % (trials, slots))
base = statistics.median(per["C++ reactive"])
for k, t in per.items():
    m = statistics.median(t)
    print("  %-42s median %.3f s; %+.1f us per reactive trial" % (k, m, (m - base) / slots * 1e6))
# Observations in those trials: every 0.05 s of every reactive trial.
rows = hrc.experiment(participants=participants, jobs=1, dataframe=False)
observed = sum(r["completion_time"] for r in rows if r["robot"] == "reactive") / 0.05
extra = statistics.median(per["Python reactive + a no-op on_observation"]) - statistics.median(per["Python reactive"])
print("  a no-op on_observation: %.0f observations, %.2f us each" % (observed, extra / observed * 1e6))

# hrc.env: episodes whose agent moves the robot as hrc's fixed robot does (hrc.env.HrcRobot;
# python/tests/test_env.py checks these are hrc.simulate's fixed-robot trials), against those run by
# hrc.simulate (and the bayesian robot's, on the same layouts and seeds); env.step timed on its own.
import hrc.env  # noqa: E402


def play_timed(env, choose, episodes, after_reset=None):
    """Plays `episodes` from the env's seed 5 -> (steps, seconds in all, in env.step, in env.reset);
    after_reset(info) is told each episode's first info."""
    env.reset(seed=5)
    t0 = time.perf_counter()
    steps, step_time, reset_time = 0, 0.0, 0.0
    for e in range(episodes):
        t = time.perf_counter()
        obs, info = env.reset()
        reset_time += time.perf_counter() - t
        if after_reset:
            after_reset(info)
        while True:
            a = choose(obs, info)
            t = time.perf_counter()
            obs, reward, terminated, truncated, info = env.step(a)
            step_time += time.perf_counter() - t
            steps += 1
            if terminated or truncated:
                break
    return steps, time.perf_counter() - t0, step_time, reset_time


episodes = participants * 2
for belief in (False, True):
    env = hrc.env.Collaboration(seed=5, belief=belief)
    played = []
    choose = hrc.env.HrcRobot(env, "fixed")
    runs = {"hrc.simulate, fixed": [], "hrc.simulate, bayesian": [], "env episodes": [], "env.step alone": [],
            "env.reset alone": []}
    for r in range(repeats):
        keep = (lambda info: played.append((env.layout, info["seed"]))) if r == 0 else None
        steps, total, step_time, reset_time = play_timed(env, choose, episodes, keep)
        runs["env episodes"].append(total)
        runs["env.step alone"].append(step_time)
        runs["env.reset alone"].append(reset_time)
        for robot in ("fixed", "bayesian"):
            runs["hrc.simulate, " + robot].append(timed(lambda: [hrc.simulate(l, robot, seed=s) for l, s in played]))
    print("hrc.env%s: %d episodes (%d steps) of the paper's stimuli, the fixed robot's moves:"
          % (" with belief" if belief else "", episodes, steps))
    for k, t in runs.items():
        m = statistics.median(t)
        print("  %-22s median %.3f s: %.1f us per episode, %.1f us per step" % (k, m, m / episodes * 1e6,
                                                                            m / steps * 1e6))

# decisions="steps": asked at every observation step; the fixed robot's moves again (the same
# trials), so this is env.step's cost per step boundary.
env = hrc.env.Collaboration(seed=5, decisions="steps", belief=True)
choose = hrc.env.HrcRobot(env, "fixed")
per_step = []
for r in range(repeats):
    steps, _, step_time, _ = play_timed(env, choose, episodes)
    per_step.append(step_time / steps)
print("hrc.env, decisions=\"steps\", belief: %d steps in %d episodes: env.step median %.1f us"
      % (steps, episodes, statistics.median(per_step) * 1e6))

# hrc.env.Team (docs/python.md "Two agents"): the same episodes with the robot the caller's (HrcRobot,
# fixed) and hrc's human, beside Collaboration's above; then the human the caller's, picking the
# first task in slot order, beside hrc's fixed robot. Team.step timed on its own.
def play_team(env, policies, episodes):
    """Plays `episodes` from the env's seed 5 -> (steps, seconds in Team.step)."""
    env.reset(seed=5)
    steps, step_time = 0, 0.0
    for e in range(episodes):
        obs, infos = env.reset()
        while env.agents:
            actions = {a: policies[a](obs[a], infos[a]) for a in env.agents}
            t = time.perf_counter()
            obs, rewards, terminations, truncations, infos = env.step(actions)
            step_time += time.perf_counter() - t
            steps += 1
    return steps, step_time


def first_task(obs, info):
    return int(info["action_mask"].argmax())


for label, settings, agent in (("the robot the caller's (fixed), the human sees-robot",
                                {"human": "sees-robot"}, "robot"),
                               ("the human the caller's (first slot), the robot fixed", {"robot": "fixed"}, "human")):
    team = hrc.env.Team(seed=5, **settings)
    policy = hrc.env.HrcRobot(team, "fixed") if agent == "robot" else first_task
    collaboration = hrc.env.Collaboration(seed=5)
    per_step, beside = [], []
    for r in range(repeats):
        steps, step_time = play_team(team, {agent: policy}, episodes)
        per_step.append(step_time / steps)
        if agent == "robot":
            c_steps, _, c_step_time, _ = play_timed(collaboration, hrc.env.HrcRobot(collaboration, "fixed"), episodes)
            beside.append(c_step_time / c_steps)
    print("hrc.env.Team, %s: %d steps in %d episodes: Team.step median %.1f us%s"
          % (label, steps, episodes, statistics.median(per_step) * 1e6,
             ", Collaboration.step %.1f us on the same episodes" % (statistics.median(beside) * 1e6) if beside else ""))
