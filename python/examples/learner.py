"""A reference learner for hrc's environment (docs/python.md "A reference learner"): numpy only.

The robot's policy is a softmax over the valid actions' scores, each score a linear function of
that action's features (``action_features``: the task's distances from both agents, its type,
whether the human waits there or seems to head there, a rough look-ahead of the time to the end,
...), computed from the observation for learners (``observation="slots"``) and its action mask
alone (``info`` only gives the training's baseline, below). It is trained by REINFORCE with a
baseline, against hrc's default human on the paper's stimuli, with ``decisions="arrivals"``: the
agent is asked when the human arrives at a task as well, as hrc's reactive robot re-plans, so the
learner and its baselines (hrc.env.HrcRobot's reactive and fixed robots) play in one environment,
on the same evaluation episodes (fixed seeds), beside the exact bound
(``info["optimal_completion"]`` at each episode's start).

Why REINFORCE and not a linear Q over the same features: the return of an action here is the
time to the end, which depends on the whole remaining plan far more than on the action's own
features, so a linear Q fits it badly, and its greedy policy follows the misfit; the policy
gradient only needs the scores' ranking among the valid actions to be right. Its variance is
tamed by a baseline from the state: the bound from the decision's state (``info``'s
``optimal_completion``, which no action changes, so the gradient stays unbiased), the advantage
being how much less than the mean the episode's completion exceeds that bound.

The learning curve is the greedy policy's (the best score) on 200 evaluation episodes,
``reset(seed=10000 + i)``, the training's episodes being the stream from ``--seed``; at 0 training
episodes all scores are equal and the greedy policy takes the first valid action.

Usage: python3 learner.py [--episodes N] [--seed S] [--evaluation E] [--every K] [--figure PNG]
"""

import argparse
import math
import sys
import time

import numpy

import hrc
import hrc.env

FEATURES = ("robot_distance", "human_distance", "joint", "joint_wait", "human_waits", "robot_target",
            "human_heads_single", "human_heads_joint", "nearest_human_single", "robot_nearer",
            "spread", "greedy_completion", "stand", "stand_human_moves")


def make_env(seed=None):
    """The learner's environment and its baselines': the default human, asked at arrivals too."""
    return hrc.env.Collaboration(human="sees-robot", decisions="arrivals", seed=seed)


def action_features(env, observation):
    """(the valid actions, their features as rows of FEATURES) from the observation alone."""
    vector, mask = observation["observation"], observation["action_mask"]
    g, names = len(env.global_features), env.slot_features
    slots = vector[g:].reshape(env.max_tasks, len(names))
    column = {name: slots[:, k] for k, name in enumerate(names)}
    human, robot = vector[0:2], vector[2:4]
    history = vector[5:g].reshape(-1, 2)  # make_env's default history of 10 steps, oldest first
    # The human's heading over the last few steps (dt each): where it goes next, which a single task
    # the robot also heads for would waste one of the two trips to.
    velocity = human - history[-3]
    speed = math.hypot(*velocity)
    tasks = numpy.stack([column["x"], column["y"]], axis=1)
    to_task = tasks - human
    human_distance = numpy.hypot(to_task[:, 0], to_task[:, 1])
    robot_distance = numpy.hypot(*(tasks - robot).T)
    heading = numpy.zeros(env.max_tasks)
    if speed > 1e-9:
        heading = (to_task @ velocity) / numpy.maximum(human_distance * speed, 1e-9)
    remaining = column["remaining"] > 0
    joint = column["joint"]
    single = 1.0 - joint
    free = remaining & (column["human_waits"] == 0)
    nearest_human = numpy.zeros(env.max_tasks)
    if free.any():
        nearest_human[numpy.flatnonzero(free)[numpy.argmin(human_distance[free])]] = 1.0
    # How far the task is from the other remaining ones: a far task left to the end costs a long trip.
    between = numpy.hypot(*(tasks[:, None, :] - tasks[None, :, :]).transpose(2, 0, 1))
    others = remaining.sum() - 1
    spread = numpy.where(others > 0, (between * remaining).sum(axis=1) / max(others, 1), 0.0)
    moving = 1.0 if speed > 1e-9 else 0.0
    # The human starts with the joint task it waits on (the look-ahead gives it the nearest else:
    # guessing its target from its heading did worse, its Bezier paths curve, docs/model.md §2.3).
    waits = numpy.flatnonzero(column["human_waits"])
    human_task = int(waits[0]) if len(waits) else None
    left = [int(t) for t in numpy.flatnonzero(remaining)]
    valid = numpy.flatnonzero(mask)
    rows = numpy.zeros((len(valid), len(FEATURES)))
    for r, a in enumerate(valid):
        if a == env.stand:
            rows[r, 11] = greedy_completion(robot, human, tasks, joint, left, None, human_task)
            rows[r, 12], rows[r, 13] = 1.0, moving
            continue
        rows[r, 11] = greedy_completion(robot, human, tasks, joint, left, int(a), human_task)
        rows[r, :11] = (robot_distance[a], human_distance[a], joint[a],
                        joint[a] * abs(human_distance[a] - robot_distance[a]), column["human_waits"][a],
                        column["robot_target"][a], single[a] * moving * heading[a],
                        joint[a] * moving * heading[a], single[a] * nearest_human[a],
                        float(robot_distance[a] < human_distance[a]), spread[a])
    return valid, rows


def greedy_completion(robot, human, tasks, joint, left, first, human_task):
    """A rough time to the end [box sides / speed] if the robot heads for task ``first`` (None: it
    stands until the human's next arrival): whenever an agent is free it takes the nearest task the
    other has not taken, but the joint task the other heads for or waits on, which needs both; the
    human starts with the joint task it waits on, or the nearest, and never takes the robot's single
    task (docs/model.md §3.9). A hand-made look-ahead from the observation, not the planner:
    straight paths, the nearest task where the human draws one (§3.2), no search."""
    position, free, plan, there = [robot, human], [0.0, 0.0], [first, human_task], [False, False]
    left, standing, end = set(left), first is None, 0.0
    while left:
        for i in (0, 1):
            other = plan[1 - i]
            if plan[i] is None and not (i == 0 and standing):
                if other is not None and joint[other]:
                    plan[i] = other  # a joint task needs both
                else:
                    # Not the other's single task (the human avoids the robot's, §3.9); a joint one, yes.
                    candidates = [t for t in left if t != other or (i == 1 and joint[t])]
                    if candidates:
                        plan[i] = min(candidates, key=lambda t: math.dist(position[i], tasks[t]))
        if plan[0] is not None and plan[0] == plan[1]:  # a joint task: done when the later arrives
            task = plan[0]
            end = max(free[k] + math.dist(position[k], tasks[task]) for k in (0, 1))
            position, free, plan, there = [tasks[task]] * 2, [end, end], [None, None], [False, False]
            left.discard(task)
            continue
        moving = [k for k in (0, 1) if plan[k] is not None and not there[k]]
        if not moving:
            if standing:
                standing = False
            elif plan[1] is not None:  # both wait on different joint tasks: the robot goes to the human's
                plan[0], there[0] = plan[1], False
            else:
                return end + 10.0  # no one can go on (not met in the stimuli): a look-ahead's dead end, as ten trips
            continue
        k = min(moving, key=lambda k: free[k] + math.dist(position[k], tasks[plan[k]]))
        task = plan[k]
        free[k] += math.dist(position[k], tasks[task])
        position[k] = tasks[task]
        if k == 1 and standing:
            standing, free[0] = False, free[1]  # the stand ends at the human's arrival
        if joint[task]:
            there[k] = True  # it waits there for the other
            continue
        end, plan[k] = max(end, free[k]), None
        left.discard(task)
    return end


def probabilities(weights, rows):
    scores = rows @ weights
    p = numpy.exp(scores - scores.max())
    return p / p.sum()


def play(env, weights, seed=None, rng=None):
    """One episode: drawn from the policy's softmax with ``rng``, greedy (the best score) without.
    -> (completion time [s], [(rows, the chosen row, the bound at the decision)])."""
    observation, info = env.reset(seed=seed)
    decisions = []
    while True:
        valid, rows = action_features(env, observation)
        if rng is None:
            choice = int(numpy.argmax(rows @ weights))
        else:
            choice = int(rng.choice(len(valid), p=probabilities(weights, rows)))
        decisions.append((rows, choice, info["optimal_completion"]))
        observation, reward, terminated, truncated, info = env.step(int(valid[choice]))
        if terminated or truncated:
            return info["result"]["completion_time"], decisions


def evaluate(env, weights, seeds):
    """The greedy policy's mean completion time [s] over the episodes ``reset(seed=s)`` plays."""
    return float(numpy.mean([play(env, weights, seed=s)[0] for s in seeds]))


def evaluate_robot(env, kind, seeds):
    """hrc's robot ``kind`` (hrc.env.HrcRobot) on the same episodes -> (its mean, the bound's mean)."""
    robot, times, bounds = hrc.env.HrcRobot(env, kind), [], []
    for s in seeds:
        observation, info = env.reset(seed=s)
        bounds.append(info["optimal_completion"])
        while True:
            observation, reward, terminated, truncated, info = env.step(robot(observation, info))
            if terminated or truncated:
                times.append(info["result"]["completion_time"])
                break
    return float(numpy.mean(times)), float(numpy.mean(bounds))


def train(episodes, seed, evaluation_seeds, every, batch=10, rate=0.05, report=None):
    """REINFORCE with a baseline and Adam over ``episodes`` training episodes (the environment's
    stream from ``seed``, the softmax's draws from it too), the greedy policy evaluated on
    ``evaluation_seeds`` before training and every ``every`` episodes.
    -> (weights, [(training episodes so far, the evaluation's mean completion time [s])])."""
    env, evaluation_env = make_env(seed), make_env()  # evaluation's reset(seed=) would restart env's stream
    rng = numpy.random.default_rng(seed)
    weights = numpy.zeros(len(FEATURES))  # all scores equal: uniform over the valid actions
    moment, square = numpy.zeros_like(weights), numpy.zeros_like(weights)
    regret_mean, regret_square, seen = 0.0, 1.0, 0
    curve = [(0, evaluate(evaluation_env, weights, evaluation_seeds))]
    if report:
        report(*curve[-1])
    gradient, updates = numpy.zeros_like(weights), 0
    for episode in range(1, episodes + 1):
        completion, decisions = play(env, weights, rng=rng)  # the training stream's next episode
        for rows, choice, bound in decisions:
            regret = completion - bound  # how much later than the bound from this decision's state
            seen += 1
            regret_mean += (regret - regret_mean) / seen
            regret_square += ((regret - regret_mean) ** 2 - regret_square) / seen
            advantage = -(regret - regret_mean) / math.sqrt(regret_square + 1e-6)
            p = probabilities(weights, rows)
            gradient += advantage * (rows[choice] - p @ rows)  # the gradient of log pi(choice)
        if episode % batch == 0:
            updates += 1
            g = gradient / batch
            moment = 0.9 * moment + 0.1 * g
            square = 0.999 * square + 0.001 * g * g
            step = moment / (1 - 0.9 ** updates) / (numpy.sqrt(square / (1 - 0.999 ** updates)) + 1e-8)
            # Ascent (the return is minus the completion time), the rate falling linearly to a tenth
            # by the end, so that the last evaluations measure a settled policy, not the last batch's noise.
            weights += rate * (1 - 0.9 * episode / episodes) * step
            gradient[:] = 0.0
        if episode % every == 0:
            curve.append((episode, evaluate(evaluation_env, weights, evaluation_seeds)))
            if report:
                report(*curve[-1])
    return weights, curve


def figure(path, curve, baselines):
    """The learning curve beside the baselines' and the bound's lines, as a PNG (matplotlib)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    x, y = zip(*curve)
    ax.plot(x, y, marker=".", color="C0", label="learner, greedy (last %.2f s)" % y[-1])
    styles = {"fixed": ("C1", "--"), "reactive": ("C2", "--"), "bound": ("k", ":")}
    for name, value in baselines.items():
        color, style = styles[name]
        label = "exact bound" if name == "bound" else "%s robot" % name
        ax.axhline(value, color=color, linestyle=style, label="%s %.2f s" % (label, value))
    ax.set_xlabel("training episodes")
    ax.set_ylabel("mean completion time on the evaluation episodes [s]")
    ax.set_title("REINFORCE over per-action features, the paper's stimuli, the sees-robot human", fontsize=9)
    ax.set_ylim(min(baselines.values()) - 1, max(y + tuple(baselines.values())) + 1)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=40000, help="training episodes")
    parser.add_argument("--seed", type=int, default=1, help="the training stream's and the draws' seed")
    parser.add_argument("--evaluation", type=int, default=200, help="evaluation episodes (seeds 10000 on)")
    parser.add_argument("--every", type=int, default=2000, help="evaluate every this many training episodes")
    parser.add_argument("--figure", help="write the learning curve here (a PNG; needs matplotlib)")
    args = parser.parse_args(argv)
    if args.episodes < 1 or args.evaluation < 1 or args.every < 1:
        parser.error("--episodes, --evaluation and --every must be at least 1")
    seeds = range(10000, 10000 + args.evaluation)  # apart from the training stream's episodes
    env = make_env()
    baselines = {}
    for kind in ("fixed", "reactive"):
        baselines[kind], baselines["bound"] = evaluate_robot(env, kind, seeds)
    print("%d evaluation episodes on the paper's stimuli, the sees-robot human, decisions=arrivals" % len(seeds))
    for name, value in baselines.items():
        print("%-10s %.3f s" % (name, value))
    print("training episodes, the learner's mean completion time [s]")
    start = time.perf_counter()
    weights, curve = train(args.episodes, args.seed, seeds, args.every,
                           report=lambda e, m: print("%6d %.3f" % (e, m), flush=True))
    seconds = time.perf_counter() - start
    print("trained in %.0f s (evaluations included); weights:" % seconds)
    for name, w in zip(FEATURES, weights):
        print("  %-20s %+.3f" % (name, w))
    print("final %.3f s, reactive %.3f s, fixed %.3f s, bound %.3f s"
          % (curve[-1][1], baselines["reactive"], baselines["fixed"], baselines["bound"]))
    if args.figure:
        figure(args.figure, curve, baselines)


if __name__ == "__main__":
    sys.exit(main())
