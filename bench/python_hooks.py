"""What a Python robot policy's calls cost (docs/performance.md "Python"): a hook call that does nothing, one
that reads three of its context's members, and a Python policy's trial in an experiment beside hrc's own
robot's. Run it alternately on two builds to compare them (the checks of issue 34 against those before).
Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python_hooks.py [TRIALS] [PARTICIPANTS]
Prints: us per no-op hook, us more per hook reading done/task_position/time, us a trial with the bare
policy (simulate), and us more per trial of a Python policy in an experiment's reactive slots.
"""

import sys
import time

import hrc

trials = int(sys.argv[1]) if len(sys.argv) > 1 else 300
participants = int(sys.argv[2]) if len(sys.argv) > 2 else 100
layout = hrc.stimulus("candidate-011")


class Reactive:
    name = "reactive"

    def on_human_arrived(self, context, task):
        context.replan()


class Noop(Reactive):
    def on_observation(self, context, previous, current):
        pass


class Reads(Reactive):
    def on_observation(self, context, previous, current):
        context.done(0)
        context.task_position(1)
        context.time


def simulated(policy):
    """Seconds for `trials` trials with the policy, and its observation hooks in them."""
    t = time.perf_counter()
    steps = 0
    for seed in range(1, trials + 1):
        steps += hrc.simulate(layout, policy, seed=seed)["completion_time"] / 0.05
    return time.perf_counter() - t, steps


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


bare, _ = simulated(Reactive())
noop, steps = simulated(Noop())
reads, _ = simulated(Reads())
cpp = timed(lambda: hrc.experiment(participants=participants, jobs=1, dataframe=False))
python = timed(lambda: hrc.experiment(participants=participants, jobs=1, dataframe=False,
                                      policy=lambda robot: Reactive() if robot == "reactive" else None))
print("%.3f us a no-op hook; %+.3f us reading 3 members; %.1f us a trial; %+.1f us a Python trial in an experiment"
      % ((noop - bare) / steps * 1e6, (reads - noop) / steps * 1e6, bare / trials * 1e6,
         (python - cpp) / (participants * 15) * 1e6))
