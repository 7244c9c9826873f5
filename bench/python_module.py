"""The Python module's overhead (docs/performance.md "Python"), measured side
by side in one run: hrc.experiment against the CLI's hrc experiment (the same
settings), and a Python robot policy against hrc's own robot on the same
trials (the time per trial, and per hook call).
Usage: PYTHONPATH=build/python /usr/bin/python3 bench/python_module.py HRC_BINARY [PARTICIPANTS] [REPEATS]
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
