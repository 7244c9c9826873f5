"""An environment in the Gymnasium shape (docs/python.md "The environment").

The agent is the robot, choosing its next task; the human is one of hrc's
simulated people; the reward is minus the time that passes; ``info`` carries
the exact optimum from the current state, a bound no policy can beat.

Gymnasium is not a dependency (Debian 12 does not package it): the spaces are
described in plain Python, and ``hrc.env.as_gymnasium(env)`` wraps the
environment as a ``gymnasium.Env`` where Gymnasium is installed.
"""

import os
import random

import numpy

import hrc
from . import _hrc

__all__ = ["Collaboration", "HrcRobot", "as_gymnasium", "register"]


class Collaboration:
    """One trial an episode, on a layout drawn from ``layouts``, against hrc's human model ``human``.

    ``layouts``: a Layout, a list of them, or a folder of layout files (default: the paper's stimuli).
    ``human``: ``sees-robot`` (default), ``boltzmann``, ``optimal``, ``epsilon``, ``scripted`` (with
    ``order=[ids]``) or ``steering``, with its options as keywords, as in ``hrc.simulate``
    (docs/model.md §3). ``seed``: the episodes' stream (layouts and trial seeds). ``belief``: add the
    bayesian robot's belief to the observation. ``history``: how many of the human's last observed
    positions the observation holds. ``dt``, ``time_limit``: the trial's (docs/model.md §2.6).
    ``inference``: the belief's options (``beta``, ``gamma``, ...; docs/model.md §4).

    The agent decides whenever the robot has no task (at the start; when its task was completed, by
    either agent) and when both agents wait on different joint tasks (it may stay, once, or leave);
    with ``decisions="arrivals"`` also whenever the human arrives at a task, and with ``"steps"`` at
    every observation step too (every ``dt``). Otherwise the robot goes straight to its task and, at a
    joint one, waits for the human. At an instant the robot decides first, then the human picks (as
    with hrc's own robots).

    Action: a task's index in the layout, the robot's next task (its current one keeps it going, or
    waiting), or ``stand`` (= ``n``, the last
    action): stand where it is, leaving any task, until the human next arrives at a task, when the
    agent is asked again. The tasks not done and ``stand`` are valid (``action_mask()``,
    ``info["action_mask"]``); any other raises ValueError.

    Observation (a dict of numpy arrays; ``n`` is the most tasks of any layout, a smaller layout's
    rows past its own are zero): ``human``, ``robot`` (x, y); ``tasks`` (n, 2) the task positions;
    ``joint`` (n,) 1 for a joint task; ``remaining`` (n,) 1 for a task not done; ``history``
    (history, 2) the human's positions at the last step boundaries, oldest first (the first repeated
    until there are enough); ``waiting`` (2,) whether the human and the robot wait at a joint task;
    ``time`` (1,) the trial's time [s]; with ``belief=True``, ``belief`` (n,) the bayesian robot's
    posterior over the tasks, as hrc's bayesian robot would hold it in this trial.

    Reward: minus the simulated seconds from one decision to the next (to the last completion at the
    end), so an episode's return is minus its completion time. ``terminated``: every task done.
    ``truncated``: the trial reached ``time_limit`` (as when the agent stays in a deadlock).

    ``info``: ``action_mask``, ``time``, ``layout`` (its name), ``seed`` (the trial's: with hrc's own
    robot in the agent's place, ``hrc.simulate(layout, robot, seed=seed)`` meets the same human), and
    while tasks remain ``asked`` (why: ``deadlock``, ``human_arrived``, ``idle`` or ``step``),
    ``robot_target`` (the robot's task now, choosing which keeps it going; -1 for none),
    ``optimal_makespan``, the team-optimal plan's makespan from the current state (positions and tasks
    done; docs/model.md §5), with ``optimal_robot`` its robot's task sequence (indices) and
    ``optimal_completion`` = time + makespan: no policy finishes earlier. At the end, ``result``: the trial's
    record as ``hrc.simulate`` returns it (its ``robot`` "agent").
    """

    def __init__(self, layouts=None, human="sees-robot", seed=None, belief=False, history=10, dt=0.05,
                 time_limit=1000.0, inference=None, decisions="idle", **human_options):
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
        self.layouts = list(layouts)
        if not self.layouts:
            raise hrc.ParameterError("Collaboration: no layouts")
        if human == "trajectory":
            raise hrc.ParameterError("Collaboration: a trajectory human does not respond to the robot; "
                                     "replay it with hrc.simulate(..., human=\"trajectory\")")
        if int(history) < 1:
            raise hrc.ParameterError("Collaboration: history %r must be at least 1" % (history,))
        self.human = human
        self.human_options = dict(human_options)
        self.belief = bool(belief)
        self.history = int(history)
        self.dt = float(dt)
        self.time_limit = float(time_limit)
        self.inference = dict(inference or {})
        self.decisions = decisions
        n = max(len(l.tasks) for l in self.layouts)
        self.stand = n  # the action after the tasks': stand where it is
        self.action_space = {"type": "discrete", "n": n + 1}
        self.observation_space = {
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
            self.observation_space["belief"] = {"shape": (n,), "dtype": "float64", "low": 0.0, "high": 1.0}
        self._rng = random.Random(seed)
        self._trial = None
        self._layout = None
        # Check the settings now, not at the first reset.
        _hrc._EnvTrial(self.layouts[0], self.human, self.human_options, 1, self.dt, self.time_limit,
                       self.history, self.belief, self.inference, self.decisions)

    # --- the Gymnasium contract -------------------------------------------------------
    def reset(self, seed=None, options=None):
        """A new episode -> (observation, info). ``seed`` restarts the stream; ``options={"layout": L}``
        plays the Layout L (or the index of one of ``layouts``) instead of a drawn one."""
        if seed is not None:
            self._rng = random.Random(seed)
        layout = (options or {}).get("layout")
        drawn = self._rng.randrange(len(self.layouts))  # drawn always, so the stream does not depend on options
        if layout is None:
            layout = self.layouts[drawn]
        elif isinstance(layout, int):
            layout = self.layouts[layout]
        self._layout = layout
        n = self.stand
        self._tasks = numpy.zeros((n, 2))
        self._joint = numpy.zeros(n, dtype=numpy.int8)
        self._ids = [t.id for t in layout.tasks]
        for i, t in enumerate(layout.tasks):
            self._tasks[i] = t.pos
            self._joint[i] = t.joint
        self._seed = self._rng.getrandbits(63)
        self._trial = _hrc._EnvTrial(layout, self.human, self.human_options, self._seed, self.dt,
                                     self.time_limit, self.history, self.belief, self.inference, self.decisions)
        self._trial.advance()
        return self._observation(), self._info()

    def step(self, action):
        """The robot heads for task ``action`` -> (observation, reward, terminated, truncated, info)."""
        if self._trial is None:
            raise hrc.LogicError("step() before reset()")
        if self._trial.finished:
            raise hrc.LogicError("step() after the episode ended: call reset()")
        task = int(action)
        if task != action or (task != self.stand and task not in self._trial.remaining):
            raise ValueError("action %r is neither a remaining task of %s nor %d, stand (see action_mask())"
                             % (action, self._layout.name, self.stand))
        before = self._trial.time
        self._trial.decide_robot(-1 if task == self.stand else task)
        self._trial.advance()
        result = self._trial.result if self._trial.finished else None  # one record, made once
        after = result["completion_time"] if result else self._trial.time
        terminated = result is not None and result["status"] == "ok"
        truncated = result is not None and not terminated
        return self._observation(), -(after - before), terminated, truncated, self._info(result)

    def action_mask(self):
        """1 for each valid action (a task not done, and stand), as int8."""
        mask = numpy.zeros(self.action_space["n"], dtype=numpy.int8)
        if self._trial is not None and not self._trial.finished:
            mask[self._trial.remaining] = 1
            mask[self.stand] = 1
        return mask

    @property
    def layout(self):
        """The episode's layout."""
        return self._layout

    # --- inside ---------------------------------------------------------------------------
    def _observation(self):
        n = self.stand
        trial = self._trial
        remaining = numpy.zeros(n, dtype=numpy.int8)
        remaining[trial.remaining] = 1
        history = [(x, y) for _, x, y in trial.history] or [trial.human]
        history = [history[0]] * (self.history - len(history)) + history
        obs = {"human": numpy.array(trial.human), "robot": numpy.array(trial.robot), "tasks": self._tasks.copy(),
               "joint": self._joint.copy(), "remaining": remaining, "history": numpy.array(history),
               "waiting": numpy.array([trial.human_waits_on >= 0, trial.robot_waits_on >= 0], dtype=numpy.int8),
               "time": numpy.array([trial.time])}
        if self.belief:
            belief = numpy.zeros(n)
            belief[:len(self._ids)] = trial.belief
            obs["belief"] = belief
        return obs

    def _info(self, result=None):  # result: the finished trial's record, made once by step
        trial, layout = self._trial, self._layout
        info = {"action_mask": self.action_mask(), "time": trial.time, "layout": layout.name, "seed": self._seed}
        if trial.finished:
            info["result"] = result
            return info
        info["asked"] = trial.asked
        info["robot_target"] = trial.robot_target
        makespan, robot = trial.optimum()  # the waiting human's task forced first, the robot's not
        info["optimal_makespan"] = makespan
        info["optimal_completion"] = trial.time + makespan
        info["optimal_robot"] = robot
        return info


class HrcRobot:
    """A policy for ``env`` that moves the robot as hrc's own robot ``kind`` does (docs/model.md §6):
    a baseline beside a learner in the environment's own episodes. Call it as ``policy(observation,
    info) -> action``; it notices a new episode by itself.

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
            raise hrc.ParameterError("HrcRobot: robot \"%s\" is not one of fixed, reactive, bayesian" % kind)
        if env.decisions not in needs[kind]:
            raise hrc.ParameterError("HrcRobot: the %s robot needs decisions=%s (the environment's is \"%s\")"
                                     % (kind, " or ".join('"%s"' % d for d in needs[kind]), env.decisions))
        if kind == "bayesian" and not env.belief:
            raise hrc.ParameterError("HrcRobot: the bayesian robot needs the environment's belief=True")
        self.env, self.kind = env, kind
        self._episode = None

    def __call__(self, observation, info):
        mask = info["action_mask"]
        new_episode = (info["seed"], info["layout"]) != self._episode or info["time"] < self._time
        self._episode, self._time = (info["seed"], info["layout"]), info["time"]
        if new_episode:
            self._ids = [t.id for t in self.env.layout.tasks]  # layout.tasks is a new list at every access
        waits = [self._waiting_task(observation, who) if observation["waiting"][k] else None
                 for k, who in enumerate(("human", "robot"))]
        left = int(observation["remaining"].sum())
        if new_episode:
            self._plan = {"robot": [], "human": []}
            self._replan(observation, info)
        elif info["asked"] == "deadlock":
            self._replan(observation, info, waits[0], waits[0])
        elif info["asked"] == "human_arrived" and self.kind != "fixed":
            self._replan(observation, info, waits[0], waits[1])
        elif info["asked"] == "step" and self.kind == "bayesian" and waits[0] is None:
            belief = numpy.where(observation["remaining"] == 1, observation["belief"], -1.0)
            goal = int(numpy.argmax(belief))
            human = [t for t in self._plan["human"] if mask[t]]
            if belief[goal] > (belief[human[0]] if human else 0.0):
                self._replan(observation, info, self._ids[goal], waits[1])
        for agent in ("robot", "human"):
            self._plan[agent] = [t for t in self._plan[agent] if mask[t]]
        if self.kind == "fixed" and not self._plan["robot"] and not new_episode and left < self._left:
            self._replan(observation, info, waits[0], None)
        self._left = left
        return self._plan["robot"][0] if self._plan["robot"] else self.env.stand

    def _waiting_task(self, observation, who):
        """The joint task a waiting agent stands at."""
        near = numpy.linalg.norm(observation["tasks"][:len(self._ids)] - observation[who], axis=1)  # not the padding
        return self._ids[int(numpy.argmin(near))]

    def _replan(self, observation, info, human_first=None, robot_first=None):
        done = [t for i, t in enumerate(self._ids) if not info["action_mask"][i]]
        plan = hrc.allocate(self.env.layout, done=done, human_first=human_first, robot_first=robot_first,
                            human_pos=observation["human"], robot_pos=observation["robot"])
        if plan["status"] == "infeasible":
            return  # the plan is kept, as hrc's re-planner keeps it
        index = {t: i for i, t in enumerate(self._ids)}
        self._plan = {agent: [index[t] for t in plan[agent]] for agent in ("robot", "human")}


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
