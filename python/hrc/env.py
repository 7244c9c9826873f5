"""An environment in the Gymnasium shape (docs/python.md "The environment").

The agent is the robot, choosing its next task; the human is one of hrc's
simulated people; the reward is minus the time that passes; ``info`` carries
the exact optimum from the current state, a bound no policy can beat. Every
valid action can lead to the episode's end (the actions that could only wait
for ever are masked), the observation has a fixed size with the tasks in
slots of one canonical order, and the environment pickles and deep-copies
mid-episode, so that a planner can branch.

Gymnasium is not a dependency (Debian 12 does not package it): the spaces are
described in plain Python, and ``hrc.env.as_gymnasium(env)`` wraps the
environment as a ``gymnasium.Env`` where Gymnasium is installed.
"""

import copy
import math
import numbers
import operator
import os
import random

import numpy

import hrc
from . import _hrc

__all__ = ["Collaboration", "HrcRobot", "Team", "as_gymnasium", "register"]

OBSERVATIONS = ("slots", "raw")
SLOT_FEATURES = ("present", "x", "y", "joint", "remaining", "robot_target", "human_waits", "robot_waits")
RESET_OPTIONS = ("layout",)
AGENTS = ("human", "robot")
ROBOTS = ("fixed", "reactive", "oracle", "bayesian")
# The human models' keywords for their picks (docs/model.md §3), which a caller's human makes itself.
CHOICE_OPTIONS = ("beta_choice", "avoid_penalty", "alpha", "order", "step_beta", "change_rate", "reach_radius")


def _integer(value, what):
    """``value`` as an int (a numpy integer too); a bool, a float or anything else is refused."""
    if not isinstance(value, (bool, numpy.bool_)):
        try:
            return operator.index(value)
        except TypeError:
            pass
    raise hrc.ParameterError("%s: %r is not an integer" % (what, value))


def _number(value, what):
    if isinstance(value, (bool, numpy.bool_)) or not isinstance(value, numbers.Real):
        raise hrc.ParameterError("%s: %r is not a number" % (what, value))
    return float(value)


def _flag(value, what):
    if not isinstance(value, (bool, numpy.bool_)):
        raise hrc.ParameterError("%s: %r is not True or False" % (what, value))
    return bool(value)


def _seed(value, what):
    return None if value is None else _integer(value, what)


def slot_order(layout):
    """The layout indices of ``layout``'s tasks in the canonical slot order: by distance from the
    robot's start, then from the human's start, then by id (docs/python.md "Observations")."""
    rx, ry = layout.robot
    hx, hy = layout.human
    keys = [(math.hypot(t.pos[0] - rx, t.pos[1] - ry), math.hypot(t.pos[0] - hx, t.pos[1] - hy), t.id, i)
            for i, t in enumerate(layout.tasks)]
    return [i for *_, i in sorted(keys)]


class Collaboration:
    """One trial an episode, on a layout drawn from ``layouts``, against hrc's human model ``human``.

    ``layouts``: a Layout, a list of them, or a folder of layout files (default: the paper's stimuli).
    ``human``: ``sees-robot`` (default), ``boltzmann``, ``optimal``, ``epsilon``, ``scripted`` (with
    ``order=[ids]``) or ``steering``, with its options as keywords, as in ``hrc.simulate``
    (docs/model.md §3). ``seed``: the episodes' stream (layouts and trial seeds). ``belief``: add the
    bayesian robot's belief to the observation. ``history``: how many of the human's last observed
    positions the observation holds. ``dt``, ``time_limit``: the trial's (docs/model.md §2.6).
    ``inference``: the belief's options (``beta``, ``gamma``, ...; docs/model.md §4). ``decisions``:
    when the agent is asked (below). ``observation``: ``"slots"`` (default), a fixed-size vector for
    learners, or ``"raw"``, a dict of arrays in layout units. ``max_tasks``: the number of task slots
    (default the most tasks of ``layouts``; a layout with more is refused).

    The agent decides whenever the robot has no task (at the start; when its task was completed, by
    either agent; when it stood and the human has nothing to do either) and when both agents wait on
    different joint tasks; with ``decisions="arrivals"`` also whenever the human arrives at a task,
    and with ``"steps"`` at every observation step too (every ``dt``) while the human moves.
    Otherwise the robot goes
    straight to its task and, at a joint one, waits for the human. At an instant the robot decides
    first, then the human picks (as with hrc's own robots).

    Action (``Discrete(n + 1)``, ``n = max_tasks``): a task, by its slot (``observation="slots"``)
    or its layout index (``"raw"``), the robot's next task (its current one keeps it going, or
    waiting), or ``stand`` (= ``n``): stand where it is, leaving any task, until the human next
    arrives at a task. Valid (``info["action_mask"]``) are the tasks not done (in a deadlock only the
    human's joint task and the single ones), and ``stand`` unless the human waits on a joint task or
    has nothing to do: the others could only wait for ever, since hrc's humans never leave a joint
    task they wait on (docs/model.md §6.6). Every sequence of valid actions ends the episode; any
    other action raises ParameterError. ``env.slots`` maps slots to layout indices.

    Observation, ``"slots"``: ``{"observation": float64 vector, "action_mask": int8 (n + 1,)}``,
    the vector ``global_features`` then ``n`` slots of ``slot_features`` (docs/python.md), positions
    as (p - the layout's lower-left corner) / its extent, times as t * speed / extent. ``"raw"``: a
    dict of numpy arrays (rows past a layout's tasks zero): ``human``, ``robot`` (x, y); ``tasks``
    (n, 2); ``joint``, ``remaining`` (n,); ``history`` (history, 2) the human's positions at the last
    step boundaries, oldest first; ``waiting`` (2,) whether the human and the robot wait at a joint
    task; ``time`` (1,) [s]; with ``belief=True``, ``belief`` (n,).

    Reward: minus the simulated seconds from one decision to the next (to the last completion at the
    end), so an episode's return is minus its completion time. ``terminated``: every task done.
    ``truncated``: the trial reached ``time_limit`` (a policy slower than the limit: one that stands
    whenever it may, say, with a short limit).

    ``info``: ``action_mask``, ``time`` [s], ``layout`` (its name), ``seed`` (the trial's: with hrc's
    own robot in the agent's place, ``hrc.simulate(layout, robot, seed=seed)`` meets the same human),
    ``human``, ``robot`` (the positions, exact, in layout units), and while tasks remain ``asked``
    (why: ``deadlock``, ``human_arrived``, ``idle`` or ``step``), ``robot_target`` (the robot's task
    now as an action, -1 for none), ``optimal_makespan``, the team-optimal plan's makespan from the
    current state (docs/model.md §5), with ``optimal_robot`` its robot's task sequence (as actions)
    and ``optimal_completion`` = time + makespan: no policy finishes earlier. At the end,
    ``result``: the trial's record as ``hrc.simulate`` returns it (its ``robot`` "agent").

    ``pickle`` and ``copy.deepcopy`` take the episode as it stands: stepped with the same actions, a
    copy gives the same observations, rewards and infos as the original.
    """

    def __init__(self, layouts=None, human="sees-robot", seed=None, belief=False, history=10, dt=0.05,
                 time_limit=1000.0, inference=None, decisions="idle", observation="slots", max_tasks=None,
                 **human_options):
        if layouts is None:
            layouts = [hrc.stimulus(n) for n in hrc.stimuli()]
        elif isinstance(layouts, hrc.Layout):
            layouts = [layouts]
        elif isinstance(layouts, (str, bytes)) or hasattr(layouts, "__fspath__"):
            folder = os.fsdecode(layouts)
            if not os.path.isdir(folder):
                raise hrc.InputError("%s: not a folder of layouts" % folder)
            layouts = [hrc.load_layout(os.path.join(folder, f)) for f in sorted(os.listdir(folder))
                       if f.endswith(".json") and f not in ("selection.json", "generation.json")]
        try:
            self.layouts = list(layouts)
        except TypeError:
            raise hrc.ParameterError("Collaboration: layouts %r is not a Layout, a list of them or a folder"
                                     % (layouts,)) from None
        for i, layout in enumerate(self.layouts):
            if not isinstance(layout, hrc.Layout):
                raise hrc.ParameterError("Collaboration: layouts[%d] %r is not an hrc.Layout" % (i, layout))
        if not self.layouts:
            raise hrc.ParameterError("Collaboration: no layouts")
        if not isinstance(human, str):
            raise hrc.ParameterError("Collaboration: human %r is not a human model's name" % (human,))
        if human == "trajectory":
            raise hrc.ParameterError("Collaboration: a trajectory human does not respond to the robot; "
                                     "replay it with hrc.simulate(..., human=\"trajectory\")")
        if not isinstance(decisions, str):
            raise hrc.ParameterError("Collaboration: decisions %r is not one of idle, arrivals, steps" % (decisions,))
        if observation not in OBSERVATIONS:
            raise hrc.ParameterError("Collaboration: observation %r is not one of %s"
                                     % (observation, ", ".join('"%s"' % o for o in OBSERVATIONS)))
        if inference is not None and not isinstance(inference, dict):
            raise hrc.ParameterError("Collaboration: inference %r is not a dict of the inference's options"
                                     % (inference,))
        self.history = _integer(history, "Collaboration: history")
        if self.history < 1:
            raise hrc.ParameterError("Collaboration: history %r must be at least 1" % (history,))
        most = max(self.layouts, key=lambda l: len(l.tasks))
        n = len(most.tasks) if max_tasks is None else _integer(max_tasks, "Collaboration: max_tasks")
        if n < len(most.tasks):
            raise hrc.ParameterError("Collaboration: max_tasks %d is below the %d tasks of layout %s"
                                     % (n, len(most.tasks), most.name))
        self.human = human
        self.human_options = dict(human_options)
        self.belief = _flag(belief, "Collaboration: belief")
        self.dt = _number(dt, "Collaboration: dt")
        self.time_limit = _number(time_limit, "Collaboration: time_limit")
        self.inference = dict(inference or {})
        self.decisions = decisions
        self.observation = observation
        self.max_tasks = n
        self.stand = n  # the action after the tasks': stand where it is
        self.action_space = {"type": "discrete", "n": n + 1}
        self.global_features = ("human_x", "human_y", "robot_x", "robot_y", "time") + tuple(
            "history_%d_%s" % (k, axis) for k in range(self.history) for axis in "xy")
        self.slot_features = SLOT_FEATURES + (("belief",) if self.belief else ())
        self.observation_space = self._spaces()
        self._rng = random.Random(_seed(seed, "Collaboration: seed"))
        self._trial = None
        self._layout = None
        self._slots = []
        # Check the settings now, not at the first reset.
        self._make_trial(self.layouts[0], 1)

    # --- the Gymnasium contract -------------------------------------------------------
    def reset(self, seed=None, options=None):
        """A new episode -> (observation, info). ``seed`` restarts the stream; ``options={"layout": L}``
        plays L, a Layout, the index of one of ``layouts`` or the name of one, instead of a drawn one."""
        seed = _seed(seed, "reset: seed")
        layout = self._layout_option(options)  # checked before the stream moves
        if seed is not None:
            self._rng = random.Random(seed)
        drawn = self._rng.randrange(len(self.layouts))  # drawn always, so the stream does not depend on options
        self._start(self.layouts[drawn] if layout is None else layout, self._rng.getrandbits(63))
        self._trial.advance()
        self._read()
        return self._observe(), self._info()

    def step(self, action):
        """The robot heads for task ``action`` -> (observation, reward, terminated, truncated, info)."""
        if self._trial is None:
            raise hrc.LogicError("step() before reset()")
        if self._finished:
            raise hrc.LogicError("step() after the episode ended: call reset()")
        task = self._task_of(action)
        before = self._state[0]
        self._trial.decide_robot(task)
        self._decisions.append(task)
        self._trial.advance()
        self._read()
        result = self._trial.result if self._finished else None  # one record, made once
        after = result["completion_time"] if result else self._state[0]
        terminated = result is not None and result["status"] == "ok"
        truncated = result is not None and not terminated
        return self._observe(), -(after - before), terminated, truncated, self._info(result)

    def action_mask(self):
        """1 for each valid action (the actions that lead on to the end), as int8."""
        if self._trial is None:
            return numpy.zeros(self.action_space["n"], dtype=numpy.int8)
        return self._mask.copy()

    @property
    def layout(self):
        """The episode's layout."""
        return self._layout

    @property
    def slots(self):
        """The layout index of each slot's task, in slot order (the identity with ``observation="raw"``)."""
        return list(self._slots)

    # --- pickling and copying: the episode as it stands ---------------------------------
    def __getstate__(self):
        # The trial is played again from its seed and the decisions so far (the engine is
        # deterministic): its whole state, the human's and the belief's included, without a format.
        state = self.__dict__.copy()
        state["_trial"] = None
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        if self._layout is not None:
            self._trial = self._make_trial(self._layout, self._seed)
            self._trial.advance()
            for task in self._decisions:
                self._trial.decide_robot(task)
                self._trial.advance()

    def __deepcopy__(self, memo):
        new = type(self).__new__(type(self))
        memo[id(self)] = new
        for layout in self.layouts + [self._layout]:
            memo[id(layout)] = layout  # shared: a Layout cannot be changed
        for key, value in self.__dict__.items():
            new.__dict__[key] = value.copy() if key == "_trial" and value is not None else copy.deepcopy(value, memo)
        return new

    # --- inside ---------------------------------------------------------------------------
    def _make_trial(self, layout, seed):
        return _hrc._EnvTrial(layout, self.human, self.human_options, seed, self.dt, self.time_limit, self.history,
                              self.belief, self.inference, self.decisions)

    def _layout_option(self, options):
        if options is None:
            return None
        if not isinstance(options, dict):
            raise hrc.ParameterError("reset: options %r is not a dict" % (options,))
        for key in options:
            if key not in RESET_OPTIONS:
                raise hrc.ParameterError("reset: unknown option %r (the options: %s)" % (key, ", ".join(RESET_OPTIONS)))
        layout = options.get("layout")
        if layout is None or isinstance(layout, hrc.Layout):
            pass
        elif isinstance(layout, str):
            named = [l for l in self.layouts if l.name == layout]
            if len(named) != 1:
                raise hrc.ParameterError('reset: options["layout"] "%s" is %s of the environment\'s layouts (%s)' % (
                    layout, "not the name of one" if not named else "the name of more than one",
                    ", ".join(l.name for l in self.layouts)))
            layout = named[0]
        else:
            i = _integer(layout, 'reset: options["layout"]')
            if not 0 <= i < len(self.layouts):
                raise hrc.ParameterError('reset: options["layout"] %d is not the index of one of the environment\'s '
                                         '%d layouts (0 to %d)' % (i, len(self.layouts), len(self.layouts) - 1))
            layout = self.layouts[i]
        if layout is not None and len(layout.tasks) > self.max_tasks:
            raise hrc.ParameterError('reset: options["layout"] %s has %d tasks, more than the environment\'s '
                                     'max_tasks %d' % (layout.name, len(layout.tasks), self.max_tasks))
        return layout

    def _spaces(self):
        n = self.max_tasks
        mask = {"shape": (n + 1,), "dtype": "int8", "low": 0, "high": 1}
        if self.observation == "raw":
            spaces = {
                "human": {"shape": (2,), "dtype": "float64"},
                "robot": {"shape": (2,), "dtype": "float64"},
                "tasks": {"shape": (n, 2), "dtype": "float64"},
                "joint": {"shape": (n,), "dtype": "int8", "low": 0, "high": 1},
                "remaining": {"shape": (n,), "dtype": "int8", "low": 0, "high": 1},
                "history": {"shape": (self.history, 2), "dtype": "float64"},
                "waiting": {"shape": (2,), "dtype": "int8", "low": 0, "high": 1},
                "time": {"shape": (1,), "dtype": "float64", "low": 0.0},
            }
            if self.belief:
                spaces["belief"] = {"shape": (n,), "dtype": "float64", "low": 0.0, "high": 1.0}
            return spaces
        # Positions are unbounded (the human's curved paths may leave the layout's box), the
        # time is >= 0, the rest 0 to 1.
        g, f = len(self.global_features), len(self.slot_features)
        low = numpy.zeros(g + n * f, dtype=numpy.float64)
        high = numpy.ones(g + n * f, dtype=numpy.float64)
        positions = [k for k, name in enumerate(self.global_features) if name != "time"]
        positions += [g + s * f + k for s in range(n) for k in (1, 2)]
        low[positions], high[positions] = -numpy.inf, numpy.inf
        high[self.global_features.index("time")] = numpy.inf
        return {"observation": {"shape": (g + n * f,), "dtype": "float64", "low": low, "high": high},
                "action_mask": mask}

    def _start(self, layout, seed):
        """The episode's constants: its layout, seed and trial, the slots and the frame."""
        self._layout, self._seed, self._decisions = layout, seed, []
        tasks = layout.tasks
        k, n = len(tasks), self.max_tasks
        self._slots = slot_order(layout) if self.observation == "slots" else list(range(k))
        self._slot_of = [0] * k  # layout index -> action (a list: indexed at every step)
        for slot, task in enumerate(self._slots):
            self._slot_of[task] = slot
        pos = numpy.array([t.pos for t in tasks])
        joint = numpy.array([t.joint for t in tasks], dtype=numpy.int8)
        if self.observation == "raw":
            self._tasks = numpy.zeros((n, 2))
            self._tasks[:k] = pos
            self._joint = numpy.zeros(n, dtype=numpy.int8)
            self._joint[:k] = joint
        else:
            # The frame (docs/python.md): the box around the tasks and both starts, its lower-left
            # corner the origin and its larger side (1 when all coincide) the unit of length.
            points = numpy.vstack([pos, [layout.human, layout.robot]])
            self._origin = points.min(axis=0)
            extent = float((points.max(axis=0) - self._origin).max())
            self._extent = extent if extent > 0 else 1.0
            self._time_unit = self._extent / layout.speed  # [s]
            self._origin = tuple(float(v) for v in self._origin)
            g, f = len(self.global_features), len(self.slot_features)
            base = g + numpy.array(self._slot_of) * f  # each layout task's slot in the vector
            template = numpy.zeros(g + n * f, dtype=numpy.float64)
            template[base] = 1.0  # present
            template[base + 1] = (pos[:, 0] - self._origin[0]) / self._extent
            template[base + 2] = (pos[:, 1] - self._origin[1]) / self._extent
            template[base + 3] = joint
            # Where each layout task's dynamic features go (numpy's fancy indexing, set at every step).
            self._template, self._base = template, base.tolist()
            self._remaining_at, self._belief_at = base + 4, base + 8
        self._trial = self._make_trial(layout, seed)

    def _read(self):
        """The trial's state after a decision's run: the mask from its choices."""
        state = self._state = self._trial.state()
        self._finished = state[10]
        mask = self._mask = numpy.zeros(self.max_tasks + 1, dtype=numpy.int8)
        for task in state[9]:
            mask[self.stand if task < 0 else self._slot_of[task]] = 1

    def _task_of(self, action):
        """The layout index (-1: stand) a valid action stands for; ParameterError naming why not."""
        a = _integer(action, "step: action")
        n, k, layout = self.max_tasks, len(self._layout.tasks), self._layout
        if not 0 <= a <= n:
            raise hrc.ParameterError("step: action %d is not one of 0 to %d (%d, stand)" % (a, n, n))
        if self._mask[a]:
            return -1 if a == n else self._slots[a]
        _, _, _, _, _, done, human_waits, robot_waits, *_ = self._state
        if a == n:
            why = ("the human waits on joint task %s and never leaves it" % layout.tasks[human_waits].id
                   if human_waits >= 0 else "the human has nothing to do either")
            raise hrc.ParameterError("step: action %d, stand, is not valid now: %s, so standing would wait for ever "
                                     "(see info[\"action_mask\"])" % (a, why))
        if a >= k:
            raise hrc.ParameterError("step: action %d is no task of %s, which has %d (see info[\"action_mask\"])"
                                     % (a, layout.name, k))
        task = layout.tasks[self._slots[a]].id
        if done[self._slots[a]]:
            raise hrc.ParameterError("step: action %d, task %s, is done (see info[\"action_mask\"])" % (a, task))
        raise hrc.ParameterError("step: action %d, task %s, is not valid now: in the deadlock, the human waits on joint "
                                 "task %s, which it never leaves, so the robot would only wait again at %s (see "
                                 "info[\"action_mask\"])" % (a, task, layout.tasks[human_waits].id, task))

    def _observe(self):
        if self.observation == "raw":
            return self._observe_raw()
        # Python floats and lists into a copy of the episode's template: numpy's functions cost
        # microseconds a call here, more than the arithmetic (docs/performance.md "Python").
        trial, state = self._trial, self._state
        time, hx, hy, rx, ry, done, human_waits, robot_waits, target = state[:9]
        o = self._template.copy()
        ox, oy = self._origin
        unit = self._extent
        o[0:5] = ((hx - ox) / unit, (hy - oy) / unit, (rx - ox) / unit, (ry - oy) / unit, time / self._time_unit)
        history = [v for _, x, y in trial.history for v in ((x - ox) / unit, (y - oy) / unit)]
        if len(history) < 2 * self.history:  # the first repeated until there are enough
            first = history[:2] or [(hx - ox) / unit, (hy - oy) / unit]
            history = first * (self.history - len(history) // 2) + history
        o[5:5 + 2 * self.history] = history
        o[self._remaining_at] = [1 - d for d in done]
        base = self._base
        for task, feature in ((target, 5), (human_waits, 6), (robot_waits, 7)):
            if task >= 0:
                o[base[task] + feature] = 1.0
        if self.belief:
            o[self._belief_at] = trial.belief
        return {"observation": o, "action_mask": self._mask.copy()}

    def _observe_raw(self):
        n = self.max_tasks
        trial, state = self._trial, self._state
        time, hx, hy, rx, ry, done, human_waits, robot_waits = state[:8]
        remaining = numpy.zeros(n, dtype=numpy.int8)
        remaining[:len(done)] = numpy.frombuffer(done, dtype=numpy.int8) == 0
        history = [(x, y) for _, x, y in trial.history] or [(hx, hy)]
        history = [history[0]] * (self.history - len(history)) + history
        obs = {"human": numpy.array([hx, hy]), "robot": numpy.array([rx, ry]), "tasks": self._tasks.copy(),
               "joint": self._joint.copy(), "remaining": remaining, "history": numpy.array(history),
               "waiting": numpy.array([human_waits >= 0, robot_waits >= 0], dtype=numpy.int8),
               "time": numpy.array([time])}
        if self.belief:
            belief = numpy.zeros(n)
            belief[:len(done)] = trial.belief
            obs["belief"] = belief
        return obs

    def _info(self, result=None):  # result: the finished trial's record, made once by step
        time, hx, hy, rx, ry, _, _, _, target, _, finished, asked = self._state
        info = {"action_mask": self._mask.copy(), "time": time, "layout": self._layout.name, "seed": self._seed,
                "human": (hx, hy), "robot": (rx, ry)}
        if finished:
            info["result"] = result
            return info
        info["asked"] = asked
        info["robot_target"] = self._slot_of[target] if target >= 0 else -1
        makespan, robot = self._trial.optimum()  # the waiting human's task forced first, the robot's not
        info["optimal_makespan"] = makespan
        info["optimal_completion"] = time + makespan
        info["optimal_robot"] = [self._slot_of[t] for t in robot]
        return info


class HrcRobot:
    """A policy for ``env`` that moves the robot as hrc's own robot ``kind`` does (docs/model.md §6):
    a baseline beside a learner in the environment's own episodes, with either observation. Call it
    as ``policy(observation, info) -> action``; it notices a new episode by itself.

    ``fixed`` (any ``decisions``) plays its plan's robot part, skipping what is done, and plans anew
    when that is empty and a task was completed; ``reactive`` (``decisions="arrivals"`` or
    ``"steps"``) also plans anew whenever the human arrives at a task; ``bayesian``
    (``decisions="steps"``, ``belief=True``) also, at every step while the human moves, plans with
    the belief's MAP goal first for the human when it is more probable than the plan's (§6.5). Every
    plan is made from the current state, waiting agents' joint tasks first (§5.5), and a deadlock
    gets a plan with the human's task first for both (§6.6). In the same episode it meets the trial
    ``hrc.simulate(env.layout, kind, seed=info["seed"])`` runs (python.pytest checks it).
    """

    def __init__(self, env, kind):
        needs = {"fixed": ("idle", "arrivals", "steps"), "reactive": ("arrivals", "steps"), "bayesian": ("steps",)}
        if kind not in needs:
            raise hrc.ParameterError("HrcRobot: robot \"%s\" is not one of fixed, reactive, bayesian" % (kind,))
        if env.decisions not in needs[kind]:
            raise hrc.ParameterError("HrcRobot: the %s robot needs decisions=%s (the environment's is \"%s\")"
                                     % (kind, " or ".join('"%s"' % d for d in needs[kind]), env.decisions))
        if kind == "bayesian" and not env.belief:
            raise hrc.ParameterError("HrcRobot: the bayesian robot needs the environment's belief=True")
        self.env, self.kind = env, kind
        self._episode = None

    def __call__(self, observation, info):
        new_episode = (info["seed"], info["layout"]) != self._episode or info["time"] < self._time
        self._episode, self._time = (info["seed"], info["layout"]), info["time"]
        if new_episode:
            self._ids = [t.id for t in self.env.layout.tasks]  # layout.tasks is a new list at every access
            self._slots = self.env.slots
        remaining, belief, waits = self._read(observation, info)  # in layout order
        left = int(remaining.sum())
        if new_episode:
            self._plan = {"robot": [], "human": []}
            self._replan(info, remaining)
        elif info["asked"] == "deadlock":
            self._replan(info, remaining, waits[0], waits[0])
        elif info["asked"] == "human_arrived" and self.kind != "fixed":
            self._replan(info, remaining, waits[0], waits[1])
        elif info["asked"] == "step" and self.kind == "bayesian" and waits[0] is None:
            belief = numpy.where(remaining == 1, belief, -1.0)
            goal = int(numpy.argmax(belief))  # the first of equals in layout order, as the robot's MAP goal
            human = [t for t in self._plan["human"] if remaining[t]]
            if belief[goal] > (belief[human[0]] if human else 0.0):
                self._replan(info, remaining, self._ids[goal], waits[1])
        for agent in ("robot", "human"):
            self._plan[agent] = [t for t in self._plan[agent] if remaining[t]]
        if self.kind == "fixed" and not self._plan["robot"] and not new_episode and left < self._left:
            self._replan(info, remaining, waits[0], None)
        self._left = left
        if not self._plan["robot"]:
            return self.env.stand
        return self._slots.index(self._plan["robot"][0])

    def _read(self, observation, info):
        """(remaining 0/1, the belief or None, the ids of the joint tasks the human and the robot wait
        on or None), each task in layout order, from either observation."""
        k = len(self._ids)
        if self.env.observation == "raw":
            belief = observation["belief"][:k] if self.env.belief else None
            waits = [self._nearest(observation["tasks"][:k], observation[who]) if observation["waiting"][j] else None
                     for j, who in enumerate(("human", "robot"))]
            return observation["remaining"][:k], belief, waits
        env = self.env
        slots = observation["observation"][len(env.global_features):].reshape(env.max_tasks, len(env.slot_features))
        slots = slots[numpy.argsort(self._slots)]  # layout order
        feature = env.slot_features.index
        belief = slots[:, feature("belief")] if env.belief else None
        waits = [self._flagged(slots[:, feature(name)]) for name in ("human_waits", "robot_waits")]
        return slots[:, feature("remaining")].astype(numpy.int8), belief, waits

    def _nearest(self, tasks, position):
        """The joint task a waiting agent stands at (raw observations hold positions, not it)."""
        return self._ids[int(numpy.argmin(numpy.linalg.norm(tasks - position, axis=1)))]

    def _flagged(self, column):
        held = numpy.flatnonzero(column)
        return self._ids[int(held[0])] if len(held) else None

    def _replan(self, info, remaining, human_first=None, robot_first=None):
        done = [t for i, t in enumerate(self._ids) if not remaining[i]]
        plan = hrc.allocate(self.env.layout, done=done, human_first=human_first, robot_first=robot_first,
                            human_pos=info["human"], robot_pos=info["robot"])
        if plan["status"] == "infeasible":
            return  # the plan is kept, as hrc's re-planner keeps it
        index = {t: i for i, t in enumerate(self._ids)}
        self._plan = {agent: [index[t] for t in plan[agent]] for agent in ("robot", "human")}


class _TeamEpisode(Collaboration):
    """Collaboration's episodes (layouts, slots, frame, observation, info) over a trial whose sides
    are Team's: the caller's human (``human_agent``) and the caller's robot or hrc's (``robot``)."""

    def __init__(self, human_agent, robot, **settings):
        self._human_agent, self._robot = human_agent, robot
        super().__init__(**settings)

    def _make_trial(self, layout, seed):
        return _hrc._EnvTrial(layout, self.human, self.human_options, seed, self.dt, self.time_limit, self.history,
                              self.belief, self.inference, self.decisions, self._human_agent, self._robot)


class Team:
    """Both agents of one trial an episode, each the caller's or one of hrc's models, in PettingZoo's
    parallel shape (plain Python; docs/python.md "Two agents").

    ``human``: ``"agent"`` (the default), the caller picks the human's every task, moving as the human
    model ``human_model`` moves (default ``sees-robot``; its motion options ``bezier_a``, ``bezier_b`` as
    keywords, docs/model.md §2.4; the options of a model's picks, ``CHOICE_OPTIONS``, and ``scripted``
    are refused, since the caller picks, and ``steering`` and ``trajectory``, which pick no tasks one at
    a time), or one of hrc's human models
    with its options, as ``Collaboration``'s ``human``. ``robot``: ``"agent"`` (the default), the
    caller's, asked as ``Collaboration``'s agent (``decisions``, ``belief``), or one of hrc's robots
    (``fixed``, ``reactive``, ``oracle``, ``bayesian``) run by the engine itself. The other settings are
    ``Collaboration``'s.

    ``possible_agents`` is ``["human", "robot"]``; ``agents``, the caller's agents asked now, whose
    actions the next ``step`` takes in one dict: the robot agent when ``Collaboration``'s would be, the
    human agent whenever it must pick (at the start, and when its task is done or gone). When both are
    asked at an instant both act in that one call, the robot's action applied first, then the human's,
    as the engine orders them (docs/model.md §2.7; at the start the human's first, as the engine
    does: the robot's first target cannot be seen at that instant, §3.9). With hrc's models on both
    sides nobody is asked: ``reset`` plays ``hrc.simulate``'s trial to its end and ``agents`` is empty.

    Spaces: both agents observe ``Collaboration``'s observation; the robot acts as its agent
    (``Discrete(n + 1)``, ``stand`` = ``n``), the human by a task's slot (``Discrete(n)``): its mask is the
    tasks not done; it never stands, since a standing human beside a robot waiting on a joint task
    would wait for ever (docs/python.md). Every dict returned is keyed by both agents (an agent not
    asked has an all-zero mask). Rewards: minus the seconds that pass, to both (a team reward), so each
    return is minus the completion time. ``infos``: ``Collaboration``'s, each with its agent's mask; at
    the end ``result``, ``hrc.simulate``'s record (``human``/``robot`` ``"agent"`` for the caller's).
    """

    def __init__(self, layouts=None, human="agent", robot="agent", seed=None, human_model=None, belief=False,
                 history=10, dt=0.05, time_limit=1000.0, inference=None, decisions="idle", observation="slots",
                 max_tasks=None, **human_options):
        if not isinstance(human, str):
            raise hrc.ParameterError("Team: human %r is not \"agent\" or a human model's name" % (human,))
        if not isinstance(robot, str) or robot not in ("agent",) + ROBOTS:
            raise hrc.ParameterError("Team: robot %r is not \"agent\" or one of %s" % (robot, ", ".join(ROBOTS)))
        human_agent = human == "agent"
        if not human_agent and human_model is not None:
            raise hrc.ParameterError("Team: human_model %r applies to the caller's human (human=\"agent\") only"
                                     % (human_model,))
        if robot != "agent":
            if belief is not False:
                raise hrc.ParameterError("Team: belief applies to the caller's robot (robot=\"agent\") only")
            if decisions != "idle":
                raise hrc.ParameterError("Team: decisions %r applies to the caller's robot (robot=\"agent\") only"
                                         % (decisions,))
        model = (human_model if human_model is not None else "sees-robot") if human_agent else human
        if human_agent:
            # The caller makes the picks: the model's choice settings would be ignored.
            if model == "scripted":
                raise hrc.ParameterError("Team: human_model \"scripted\": the caller's human picks its own order; "
                                         "every path-moving model (sees-robot, the default) moves as it does")
            chosen = [k for k in human_options if k in CHOICE_OPTIONS]
            if chosen:
                raise hrc.ParameterError("Team: %s sets how hrc's human picks; the caller's human (human=\"agent\") "
                                         "picks for itself (its motion's options: bezier_a, bezier_b)" % chosen[0])
        self.possible_agents = list(AGENTS)
        self.agents = []
        self.human, self.robot = human, robot
        self.human_model = model if human_agent else None
        self._episode = _TeamEpisode(human_agent, robot, layouts=layouts, human=model, seed=seed, belief=belief,
                                     history=history, dt=dt, time_limit=time_limit, inference=inference,
                                     decisions=decisions, observation=observation, max_tasks=max_tasks,
                                     **human_options)
        self._controlled = [a for a, mine in zip(AGENTS, (human_agent, robot == "agent")) if mine]
        n = self._episode.max_tasks
        self._spaces = {"robot": self._episode.observation_space, "human": dict(self._episode.observation_space)}
        if "action_mask" in self._spaces["human"]:
            self._spaces["human"]["action_mask"] = {"shape": (n,), "dtype": "int8", "low": 0, "high": 1}
        self._actions = {"robot": {"type": "discrete", "n": n + 1}, "human": {"type": "discrete", "n": n}}
        self._masks = None

    # --- PettingZoo's parallel contract ---------------------------------------------------
    def observation_space(self, agent):
        """The observation's space for ``agent`` (``"human"`` or ``"robot"``): Collaboration's, the
        human's mask without ``stand``."""
        return self._spaces[self._agent(agent)]

    def action_space(self, agent):
        """``{"type": "discrete", "n": ...}``: the robot's ``max_tasks + 1`` (``stand`` last), the
        human's ``max_tasks``."""
        return self._actions[self._agent(agent)]

    def reset(self, seed=None, options=None):
        """A new episode -> (observations, infos), keyed by agent; ``seed`` and ``options`` as
        ``Collaboration.reset``'s."""
        e = self._episode
        seed = _seed(seed, "reset: seed")
        layout = e._layout_option(options)  # checked before the stream moves
        if seed is not None:
            e._rng = random.Random(seed)
        drawn = e._rng.randrange(len(e.layouts))  # Collaboration's stream: the same episodes from a seed
        e._start(e.layouts[drawn] if layout is None else layout, e._rng.getrandbits(63))
        e._trial.advance()
        e._read()
        self._start_of_episode = True
        self._ask()
        result = self._result() if self._episode._finished else None
        return self._observations(), self._infos(result)

    def step(self, actions):
        """Each asked agent's action, ``{"human": slot, "robot": slot or stand}`` -> (observations,
        rewards, terminations, truncations, infos), each keyed by agent."""
        e = self._episode
        if e._trial is None:
            raise hrc.LogicError("step() before reset()")
        if e._finished:
            raise hrc.LogicError("step() after the episode ended: call reset()")
        tasks = self._checked(actions)  # all checked before any is applied: a refusal changes nothing
        trial = e._trial
        before = e._state[0]
        if trial.human_pending:  # the human alone, or first at the start (the engine has it pick first then)
            trial.decide_human(tasks["human"])
            if "robot" in tasks:
                trial.advance()
                trial.decide_robot(tasks["robot"])
        else:
            trial.decide_robot(tasks["robot"])
            if "human" in tasks:
                trial.decide_human(tasks["human"])
        self._start_of_episode = False
        trial.advance()
        e._read()
        self._ask()
        result = self._result() if e._finished else None
        after = result["completion_time"] if result else e._state[0]
        terminated = result is not None and result["status"] == "ok"
        truncated = result is not None and not terminated
        return (self._observations(), {a: -(after - before) for a in AGENTS}, {a: terminated for a in AGENTS},
                {a: truncated for a in AGENTS}, self._infos(result))

    # --- what HrcRobot and a caller read, as Collaboration's -------------------------------
    @property
    def layout(self):
        """The episode's layout."""
        return self._episode.layout

    @property
    def slots(self):
        """The layout index of each slot's task (both agents' actions are slots)."""
        return self._episode.slots

    @property
    def layouts(self):
        """The layouts episodes are drawn from."""
        return self._episode.layouts

    @property
    def decisions(self):
        """When the caller's robot is asked (Collaboration's ``decisions``)."""
        return self._episode.decisions

    @property
    def belief(self):
        """Whether the observation holds the belief (the caller's robot's)."""
        return self._episode.belief

    @property
    def observation(self):
        """``"slots"`` or ``"raw"``, as Collaboration's."""
        return self._episode.observation

    @property
    def max_tasks(self):
        """The number of task slots."""
        return self._episode.max_tasks

    @property
    def stand(self):
        """The robot's action to stand."""
        return self._episode.stand

    @property
    def global_features(self):
        """The observation vector's global features, in order."""
        return self._episode.global_features

    @property
    def slot_features(self):
        """Each slot's features, in order."""
        return self._episode.slot_features

    # The episode's trial is stepped by two callers' decisions, which Collaboration's replay does not
    # hold: refused rather than copied wrong.
    def __reduce_ex__(self, protocol):
        raise hrc.Error("Team does not pickle (Collaboration does)")

    def __deepcopy__(self, memo):
        raise hrc.Error("Team does not deep-copy (Collaboration does)")

    # --- inside ------------------------------------------------------------------------------
    def _agent(self, agent):
        if agent not in AGENTS:
            raise hrc.ParameterError("Team: agent %r is not one of %s" % (agent, ", ".join(AGENTS)))
        return agent

    def _ask(self):
        """Who is asked now (agents) and each agent's mask."""
        e = self._episode
        trial, n = e._trial, e.max_tasks
        human = numpy.zeros(n, dtype=numpy.int8)
        robot = e._mask  # the robot's choices when it is asked
        self._robot_asked = None  # why, when the trial is not asking it yet (the start)
        asked = []
        if not e._finished:
            # The trial's state in one call (_EnvTrial.state): the tasks done, the robot's choices, why it is asked.
            state = trial.state()
            remaining = [i for i, done in enumerate(state[5]) if not done]
            robot_pending = state[11] != ""
            human_asked = "human" in self._controlled and (
                trial.human_pending or (robot_pending and trial.human_after_robot))
            if human_asked:
                asked.append("human")
                for task in remaining:
                    human[e._slot_of[task]] = 1
            if robot_pending:
                asked.append("robot")
            elif trial.human_pending and self._start_of_episode and "robot" in self._controlled:
                # The robot is asked once the human has picked, at the same instant (the start): its
                # choices then, from a copy told any pick (the robot's do not depend on which).
                probe = trial.copy()
                probe.decide_human(remaining[0])
                probe.advance()
                probe_state = probe.state()
                robot = numpy.zeros(n + 1, dtype=numpy.int8)
                for task in probe_state[9]:
                    robot[e.stand if task < 0 else e._slot_of[task]] = 1
                e._mask = robot
                self._robot_asked = probe_state[11]
                asked.append("robot")
        self.agents = asked
        self._masks = {"human": human, "robot": robot if "robot" in asked else numpy.zeros(n + 1, dtype=numpy.int8)}

    def _checked(self, actions):
        """The layout index (-1: stand) each asked agent's action stands for; ParameterError naming the agent."""
        if not isinstance(actions, dict):
            raise hrc.ParameterError("step: actions %r is not a dict of the asked agents' actions (%s)"
                                     % (actions, ", ".join(self.agents)))
        for agent in actions:
            if agent not in AGENTS:
                raise hrc.ParameterError("step: %r is not an agent (the agents: %s)" % (agent, ", ".join(AGENTS)))
            if agent not in self.agents:
                raise hrc.ParameterError("step: the %s is not asked now (asked: %s)"
                                         % (agent, ", ".join(self.agents) or "none"))
        for agent in self.agents:
            if agent not in actions:
                raise hrc.ParameterError("step: no action for the %s, which is asked now (asked: %s)"
                                         % (agent, ", ".join(self.agents)))
        e = self._episode
        tasks = {}
        if "robot" in actions:
            try:
                tasks["robot"] = e._task_of(actions["robot"])
            except hrc.ParameterError as error:
                raise hrc.ParameterError(str(error).replace("step: action", "step: the robot's action", 1)) from None
        if "human" in actions:
            a = _integer(actions["human"], "step: the human's action")
            n, k, layout = e.max_tasks, len(e._layout.tasks), e._layout
            if not 0 <= a < n:
                raise hrc.ParameterError("step: the human's action %d is not one of 0 to %d (the human never stands)"
                                         % (a, n - 1))
            if a >= k:
                raise hrc.ParameterError("step: the human's action %d is no task of %s, which has %d"
                                         % (a, layout.name, k))
            if not self._masks["human"][a]:
                raise hrc.ParameterError("step: the human's action %d, task %s, is done (see info[\"action_mask\"])"
                                         % (a, layout.tasks[e._slots[a]].id))
            tasks["human"] = e._slots[a]
        return tasks

    def _result(self):
        result = self._episode._trial.result
        if "human" in self._controlled:
            result["human"] = "agent"
        return result

    def _observations(self):
        o = self._episode._observe()
        if self._episode.observation == "raw":
            return {"human": o, "robot": copy.deepcopy(o)}
        return {"human": {"observation": o["observation"].copy(), "action_mask": self._masks["human"].copy()},
                "robot": {"observation": o["observation"], "action_mask": self._masks["robot"].copy()}}

    def _infos(self, result):
        base = self._episode._info(result)
        infos = {}
        for agent in AGENTS:
            info = dict(base)
            info["action_mask"] = self._masks[agent].copy()
            if agent == "human":
                info.pop("asked", None)  # the robot's reason
            elif self._robot_asked is not None:
                info["asked"] = self._robot_asked
            infos[agent] = info
        return infos


def as_gymnasium(env):
    """``env`` as a ``gymnasium.Env`` (Gymnasium installed): spaces.Discrete and spaces.Dict of Boxes."""
    import gymnasium
    from gymnasium import spaces

    def box(v):
        dtype = numpy.dtype(v["dtype"])
        return spaces.Box(v.get("low", -numpy.inf), v.get("high", numpy.inf), shape=v["shape"], dtype=dtype)

    class Wrapped(gymnasium.Env):
        metadata = {"render_modes": []}

        def __init__(self):
            self.action_space = spaces.Discrete(env.action_space["n"])
            self.observation_space = spaces.Dict({k: box(v) for k, v in env.observation_space.items()})
            self.unwrapped_env = env

        def reset(self, seed=None, options=None):
            super().reset(seed=seed)
            return env.reset(seed=seed, options=options)

        def step(self, action):
            return env.step(action)

        def action_masks(self):  # the name sb3-contrib's MaskablePPO asks for
            return env.action_mask().astype(bool)

    return Wrapped()


def register():
    """Registers hrc's environments with Gymnasium (installed); returns their ids, e.g. ``["hrc/Collaboration-v0"]``.

    ``gymnasium.make("hrc/Collaboration-v0", human="boltzmann", seed=1)`` is then ``as_gymnasium`` of
    ``Collaboration(human="boltzmann", seed=1)``: make's keywords are the constructor's. An id already
    registered is left as it is, so calling this again changes nothing. Without Gymnasium this raises
    hrc.Error saying so (it is not a dependency: ``pip install gymnasium``).
    """
    # Gymnasium's id -> the environment it makes; the entry points are callables (Gymnasium takes them
    # as well as "module:name" strings), each the environment's constructor wrapped by as_gymnasium.
    environments = {"hrc/Collaboration-v0": Collaboration}
    try:
        import gymnasium
    except ModuleNotFoundError as error:
        if error.name != "gymnasium":
            raise  # Gymnasium is there but lacks something of its own: its error says what
        raise hrc.Error("hrc.env.register: Gymnasium is not installed (pip install gymnasium); "
                        "hrc.env.Collaboration works without it") from None

    def entry_point(environment):
        return lambda **options: as_gymnasium(environment(**options))

    for name, environment in environments.items():
        if name not in gymnasium.registry:
            gymnasium.register(id=name, entry_point=entry_point(environment))
    return list(environments)
