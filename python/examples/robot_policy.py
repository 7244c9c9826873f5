"""A robot policy written in Python, run in an experiment against hrc's
simulated people beside hrc's own robots (docs/python.md).

The policy, "heading": hrc's reactive robot (re-plan whenever the human
reaches a task) that also guesses the human's goal from its direction of
motion, without Bayesian inference: at every observation the remaining task
most nearly straight ahead of the human, re-planned for (forced as the
human's first task) whenever that guess changes.
Usage: python3 robot_policy.py [PARTICIPANTS]
"""

import math
import sys

import hrc


class Heading:
    name = "heading"

    def __init__(self):
        self.guess = -1

    def on_human_arrived(self, context, task):
        self.guess = -1
        context.replan()

    def on_observation(self, context, previous, current):
        dx, dy = current[0] - previous[0], current[1] - previous[1]
        if context.human_activity != "moving" or math.hypot(dx, dy) < 1e-9:
            return
        best, best_cos = -1, -2.0
        for t in range(context.task_count):
            if context.done(t):
                continue
            tx, ty = context.task_position(t)
            ux, uy = tx - current[0], ty - current[1]
            d = math.hypot(ux, uy)
            if d < 1e-9:
                continue
            cos = (ux * dx + uy * dy) / (d * math.hypot(dx, dy))
            if cos > best_cos:
                best, best_cos = t, cos
        if best >= 0 and best != self.guess:
            self.guess = best
            context.replan(best)


def main():
    participants = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    # The paper design, with every participant's predictive robot replaced by
    # the heading robot in a second run (the same people, the same seeds).
    runs = {
        "hrc's robots": hrc.experiment(participants=participants, dataframe=False),
        "the heading robot as the predictive one": hrc.experiment(
            participants=participants, dataframe=False,
            policy=lambda robot: Heading() if robot in ("oracle", "bayesian") else None),
    }
    for title, rows in runs.items():
        print(title)
        by_robot = {}
        for r in rows:
            by_robot.setdefault(r["robot"], []).append(r["completion_time"])
        for robot, times in sorted(by_robot.items()):
            print("  %-10s %4d trials, mean completion time %.2f s" % (robot, len(times), sum(times) / len(times)))


if __name__ == "__main__":
    main()
