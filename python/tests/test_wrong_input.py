"""Every binding fed wrong input (issue 34, "Done when"): wrong types, out-of-range values, None, NaN, inf,
huge and negative ints, bools where numbers go, strings where lists go, numpy arrays of the wrong shape or
dtype, a ReplanContext kept after its hook (through simulate and through experiment), re-entrant calls from
a hook, policies that are not, and threads. Each case runs once in a process of its own, forked from this
one, so that a crash fails that case alone (as "killed by signal N"); it names the exception class it must
raise and a phrase of its message, or that it must succeed."""

import copy
import faulthandler
import json
import os
import select
import signal
import threading

import numpy
import pytest

import hrc

L = hrc.stimulus("candidate-011")  # 5 tasks: s1, s2 single; j1, j2, j3 joint
NAN, INF = float("nan"), float("inf")
TRAJECTORY = numpy.array([[0.0, L.human[0], L.human[1]], [0.05, L.human[0] + 0.01, L.human[1]]])


# --- policies ------------------------------------------------------------------

class Reactive:
    name = "reactive"

    def on_human_arrived(self, context, task):
        context.replan()


class Misspelt(Reactive):
    def on_task_completed(self, context, tasks):  # on_tasks_completed
        pass


class NotCallable:
    on_start = 5


class NoCopy(Reactive):
    def __deepcopy__(self, memo):
        raise RuntimeError("cannot copy me")


class CopiesToJunk(Reactive):
    def __deepcopy__(self, memo):
        return 42


class Raises(Reactive):
    def on_start(self, context):
        raise ValueError("policy broke")


KEPT = []


class Keeps:
    def on_start(self, context):
        KEPT.append(context)


class KeepsThenUses:
    """Keeps the context of on_start and uses it in the next hook."""

    def on_start(self, context):
        self.first = context

    def on_human_arrived(self, context, task):
        self.first.done(0)


class Asks:
    """Calls one ReplanContext method with one argument in on_start."""

    def __init__(self, method, *args):
        self.method, self.args = method, args

    def on_start(self, context):
        getattr(context, self.method)(*self.args)


class Nested:
    """A hook that runs hrc's own calls: an experiment (two threads) and a trial."""

    def on_start(self, context):
        assert len(hrc.experiment(participants=1, jobs=2, dataframe=False)) == 45
        assert hrc.simulate(L, "reactive", seed=2)["status"] == "ok"


class HandsToAThread:
    """Passes its context to another Python thread that uses it after the hook has returned."""

    def on_start(self, context):
        self.thread = threading.Thread(target=self.later, args=(context,))
        self.thread.start()

    def later(self, context):
        import time
        time.sleep(0.05)
        try:
            context.done(0)
        except hrc.LogicError:
            KEPT.append("refused")


def kept_through_simulate(use):
    hrc.simulate(L, Keeps(), seed=1)
    return use(KEPT[0])


def kept_through_experiment(use):
    hrc.experiment(participants=1, jobs=2, dataframe=False, policy=Keeps())
    return use(KEPT[-1])


def context_in_a_thread():
    policy = HandsToAThread()
    hrc.simulate(L, policy, seed=1)  # the trial copies the policy: its copy holds the thread
    for t in threading.enumerate():
        if t is not threading.current_thread():
            t.join(5)
    assert KEPT == ["refused"], KEPT


def replanner_on_two_threads():
    # Replanner.update releases the GIL: two threads on one Replanner take turns.
    r = hrc.Replanner(L, "reactive")
    r.update(0.0, L.human, L.robot)
    errors = []

    def run(k):
        try:
            for i in range(50):
                r.update(0.0, L.human, L.robot)
        except Exception as e:  # noqa: BLE001 (reported below)
            errors.append(e)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors


def replanner():
    return hrc.Replanner(L, "reactive")


def update(**kwargs):
    args = dict(time=0.0, human=L.human, robot=L.robot)
    args.update(kwargs)
    return replanner().update(**args)


# --- the cases: (id, call, exception class or None for success, phrase of the message) -------------------

A, P, I, G = hrc.ArgumentTypeError, hrc.ParameterError, hrc.InputError, hrc.LogicError

CASES = [
    # layouts
    ("load_layout int", lambda: hrc.load_layout(42), A, "path: 42 is not a path"),
    ("load_layout None", lambda: hrc.load_layout(None), A, "path: None is not a path"),
    ("load_layout bytes", lambda: hrc.load_layout(b"x.json"), A, "path: b'x.json' is not a path"),
    ("load_layout missing", lambda: hrc.load_layout("/no/such.json"), I, "/no/such.json: cannot open"),
    ("load_layout surrogate", lambda: hrc.load_layout("\udc80.json"), P, "not text that UTF-8 can hold"),
    ("parse_layout int", lambda: hrc.parse_layout(5), A, "text: 5 is not a string"),
    ("parse_layout bad JSON", lambda: hrc.parse_layout("{"), I, "layout"),
    ("parse_layout source int", lambda: hrc.parse_layout("{}", source=3), A, "source: 3 is not a string"),
    ("layout_from_dict list", lambda: hrc.layout_from_dict([1]), A, "d: [1] is not a dict"),
    ("layout_from_dict set", lambda: hrc.layout_from_dict({"tasks": {1}}), I, "not a layout file's object"),
    ("layout_from_dict NaN", lambda: hrc.layout_from_dict({"human": [NAN, 0]}), I, "not a layout file's object"),
    ("Layout by hand", lambda: hrc.Layout(), A, "not by hand"),
    ("Task by hand", lambda: hrc.Task(), A, "not made by hand"),
    ("task_index int", lambda: L.task_index(3), A, "task_index(id): 3 is not a string"),
    ("task_index keyword", lambda: L.task_index(id="s2"), None, 1),
    ("task_index unknown", lambda: L.task_index("zz"), I, "zz"),
    ("stimulus int", lambda: hrc.stimulus(5), A, "name: 5 is not a stimulus's name"),
    ("stimulus unknown", lambda: hrc.stimulus("nope"), I, 'stimulus "nope" is not one of'),
    # allocate
    ("allocate int layout", lambda: hrc.allocate(42), A, "layout: 42 is not a Layout"),
    ("allocate None layout", lambda: hrc.allocate(None), A, "layout: None is not a Layout"),
    ("allocate allocator int", lambda: hrc.allocate(L, allocator=3), A, "allocator: 3 is not a string"),
    ("allocate allocator unknown", lambda: hrc.allocate(L, allocator="x"), P, "allocator"),
    ("allocate time_limit str", lambda: hrc.allocate(L, time_limit="1"), A, "time_limit: '1' is not a number"),
    ("allocate time_limit bool", lambda: hrc.allocate(L, time_limit=True), A, "time_limit: True is not a number"),
    ("allocate time_limit NaN", lambda: hrc.allocate(L, time_limit=NAN), P, "time_limit"),
    ("allocate time_limit negative", lambda: hrc.allocate(L, time_limit=-1), P, "time_limit"),
    ("allocate done str", lambda: hrc.allocate(L, done="s1"), A, "done: 's1' is not a list of task ids"),
    ("allocate done int", lambda: hrc.allocate(L, done=5), A, "done: 5 is not a list of task ids"),
    ("allocate done of ints", lambda: hrc.allocate(L, done=[1]), A, "done: 1 in it is not a task id"),
    ("allocate done unknown", lambda: hrc.allocate(L, done=["zz"]), I, 'unknown task id "zz"'),
    ("allocate human_first int", lambda: hrc.allocate(L, human_first=0), A, "human_first: 0 is not a string"),
    ("allocate human_pos str", lambda: hrc.allocate(L, human_pos="ab"), A, "human_pos: 'ab' is not a point"),
    ("allocate human_pos short", lambda: hrc.allocate(L, human_pos=(1,)), A, "human_pos: (1,) is not a point"),
    ("allocate human_pos NaN", lambda: hrc.allocate(L, human_pos=(NAN, 0)), P, "not a point of finite numbers"),
    ("allocate human_pos inf", lambda: hrc.allocate(L, human_pos=(INF, 0)), P, "not a point of finite numbers"),
    ("allocate human_pos bools", lambda: hrc.allocate(L, human_pos=(True, 0)), A, "is not a point (x, y)"),
    ("allocate human_pos huge", lambda: hrc.allocate(L, human_pos=(10 ** 400, 0)), P, "beyond a double's range"),
    ("allocate robot_pos 3 long", lambda: hrc.allocate(L, robot_pos=numpy.zeros(3)), A, "is not a point"),
    ("allocate robot_pos 2x2", lambda: hrc.allocate(L, robot_pos=numpy.zeros((2, 2))), A, "is not a point"),
    ("allocate robot_pos numpy", lambda: hrc.allocate(L, robot_pos=numpy.array([1.0, 2.0]))["robot"],
     None, None),
    # goal inference
    ("GoalInference int layout", lambda: hrc.GoalInference(42), A, "layout: 42 is not a Layout"),
    ("GoalInference params list", lambda: hrc.GoalInference(L, [1]), A, "params: [1] is not a dict"),
    ("GoalInference beta str", lambda: hrc.GoalInference(L, {"beta": "x"}), A, "beta: 'x' is not a number"),
    ("GoalInference unknown", lambda: hrc.GoalInference(L, {"nope": 1}), P, 'inference option "nope"'),
    ("GoalInference beta negative", lambda: hrc.GoalInference(L, {"beta": -1}), P, "beta"),
    ("observe str", lambda: hrc.GoalInference(L).observe("ab", (0, 0)), A, "from_: 'ab' is not a point"),
    ("observe NaN", lambda: hrc.GoalInference(L).observe((0, 0), (NAN, 0)), P, "to: (nan, 0) is not a point"),
    ("remove 99", lambda: hrc.GoalInference(L).remove(99), P,
     "remove(goal): 99 is not a task's layout index, 0 to 4 (the layout has 5 tasks)"),
    ("remove -1", lambda: hrc.GoalInference(L).remove(-1), P, "remove(goal): -1 is not"),
    ("remove huge", lambda: hrc.GoalInference(L).remove(10 ** 30), P, "remove(goal): 1000000000000000000000000000000"),
    ("remove True", lambda: hrc.GoalInference(L).remove(True), A, "remove(goal): True is not an integer"),
    ("remove float", lambda: hrc.GoalInference(L).remove(1.0), A, "remove(goal): 1.0 is not an integer"),
    ("remove numpy int", lambda: hrc.GoalInference(L).remove(numpy.int64(9)), P, "remove(goal): 9 is not"),
    # infer
    ("infer str", lambda: hrc.infer(L, "abc"), A, "trajectory: 'abc' is not an array of rows"),
    ("infer None", lambda: hrc.infer(L, None), A, "trajectory: None is not an array of rows"),
    ("infer 3x4", lambda: hrc.infer(L, numpy.zeros((3, 4))), P, "not an array of shape (3, 4)"),
    ("infer 1-d", lambda: hrc.infer(L, numpy.zeros(3)), P, "not an array of shape (3,)"),
    ("infer strings", lambda: hrc.infer(L, numpy.array([["a", "b", "c"]])), A, "its dtype"),
    ("infer complex", lambda: hrc.infer(L, numpy.zeros((2, 3), dtype=complex)), A, "its dtype: dtype('complex128')"),
    ("infer bool", lambda: hrc.infer(L, numpy.zeros((2, 3), dtype=bool)), A, "its dtype: dtype('bool')"),
    ("infer ragged", lambda: hrc.infer(L, [[0, 0, 0], [1, 2]]), A, "is not an array of rows"),
    ("infer NaN", lambda: hrc.infer(L, [[0, NAN, 0]]), P, "trajectory: row 0 has nan, not a finite number"),
    ("infer inf", lambda: hrc.infer(L, [[0, 0, 0], [1, 1, INF]]), P, "trajectory: row 1 has inf"),
    ("infer params", lambda: hrc.infer(L, TRAJECTORY, params=5), A, "params: 5 is not a dict"),
    ("infer lists", lambda: hrc.infer(L, TRAJECTORY.tolist()).shape, None, (2, 5)),
    # the re-planner
    ("Replanner int layout", lambda: hrc.Replanner(42, "reactive"), A, "layout: 42 is not a Layout"),
    ("Replanner robot int", lambda: hrc.Replanner(L, 5), A, "robot: 5 is not a string"),
    ("Replanner robot unknown", lambda: hrc.Replanner(L, "x"), P, "robot"),
    ("Replanner inference list", lambda: hrc.Replanner(L, "reactive", inference=[]), A, "inference: [] is not"),
    ("Replanner latency str", lambda: hrc.Replanner(L, "reactive", replan_latency="1"), A, "replan_latency: '1'"),
    ("Replanner latency negative", lambda: hrc.Replanner(L, "reactive", replan_latency=-1), P, "replan"),
    ("update time str", lambda: update(time="0"), A, "time: '0' is not a number"),
    ("update time NaN", lambda: update(time=NAN), P, "time nan"),
    ("update human str", lambda: update(human="ab"), A, "human: 'ab' is not a point"),
    ("update done int", lambda: update(done=5), A, "done: 5 is not a list of task indices"),
    ("update done ids", lambda: update(done=["s1"]), A, "done: 's1' is not an integer"),
    ("update done 99", lambda: update(done=[99]), P, "done: 99 is not a task's layout index, 0 to 4"),
    ("update done True", lambda: update(done=[True]), A, "done: True is not an integer"),
    ("update activity int", lambda: update(human_activity=3), A, "human_activity: 3 is not a string"),
    ("update activity unknown", lambda: update(human_activity="x"), P, 'human_activity "x" is not one of'),
    ("update robot_waiting int", lambda: update(robot_waiting=1), A, "robot_waiting: 1 is not True or False"),
    ("update human_goal 99", lambda: update(human_goal=99), P, "human_goal: 99 is not a task's layout index"),
    ("update human_goal id", lambda: update(human_goal="s1"), A, "human_goal: 's1' is not an integer"),
    ("update observation str", lambda: update(observation="yes"), A, "observation: 'yes' is not True or False"),
    ("update numpy bool", lambda: update(robot_waiting=numpy.bool_(False)).status, None, "replanned"),
    ("ReplanOutput by hand", lambda: hrc.ReplanOutput(), A, "not made by hand"),
    ("Replanner on two threads", replanner_on_two_threads, None, None),
    # simulate
    ("simulate int layout", lambda: hrc.simulate(42, "fixed"), A, "layout: 42 is not a Layout"),
    ("simulate None layout", lambda: hrc.simulate(None, "fixed"), A, "layout: None is not a Layout"),
    ("simulate missing file", lambda: hrc.simulate("/no/such.json", "fixed"), I, "/no/such.json: cannot open"),
    ("simulate robot int", lambda: hrc.simulate(L, 42), A, "robot: 42 is not a robot policy"),
    ("simulate robot None", lambda: hrc.simulate(L, None), A, "robot: None is not a robot policy"),
    ("simulate robot unknown", lambda: hrc.simulate(L, "nobody"), P, "nobody"),
    ("simulate robot class", lambda: hrc.simulate(L, Reactive), A, "is a class: a policy is an object of it"),
    ("simulate misspelt hook", lambda: hrc.simulate(L, Misspelt()), P,
     "has on_task_completed, which is not a hook (the hooks: on_start, on_tasks_completed"),
    ("simulate hook not callable", lambda: hrc.simulate(L, NotCallable()), A, "'s on_start is not callable"),
    ("simulate seed -1", lambda: hrc.simulate(L, "fixed", seed=-1), P, "seed: -1 is not a seed"),
    ("simulate seed 2^64", lambda: hrc.simulate(L, "fixed", seed=2 ** 64), P, "seed: 18446744073709551616 is not"),
    ("simulate seed float", lambda: hrc.simulate(L, "fixed", seed=1.5), A, "seed: 1.5 is not a seed"),
    ("simulate seed True", lambda: hrc.simulate(L, "fixed", seed=True), A, "seed: True is not a seed"),
    ("simulate seed str", lambda: hrc.simulate(L, "fixed", seed="1"), A, "seed: '1' is not a seed"),
    ("simulate seed None", lambda: hrc.simulate(L, "fixed", seed=None), A, "seed: None is not a seed"),
    ("simulate seed 2^64-1", lambda: hrc.simulate(L, "fixed", seed=2 ** 64 - 1)["seed"], None, 2 ** 64 - 1),
    ("simulate human int", lambda: hrc.simulate(L, "fixed", human=3), A, "human: 3 is not a string"),
    ("simulate human unknown", lambda: hrc.simulate(L, "fixed", human="x"), P, 'human model "x"'),
    ("simulate dt 0", lambda: hrc.simulate(L, "fixed", dt=0), P, "dt 0 must be"),
    ("simulate dt NaN", lambda: hrc.simulate(L, "fixed", dt=NAN), P, "dt nan must be"),
    ("simulate dt str", lambda: hrc.simulate(L, "fixed", dt="x"), A, "dt: 'x' is not a number"),
    ("simulate dt bool", lambda: hrc.simulate(L, "fixed", dt=True), A, "dt: True is not a number"),
    ("simulate time_limit -1", lambda: hrc.simulate(L, "fixed", time_limit=-1), P, "time_limit -1 must be"),
    ("simulate time_limit NaN", lambda: hrc.simulate(L, "fixed", time_limit=NAN), P, "time_limit nan must be"),
    ("simulate latency NaN", lambda: hrc.simulate(L, "reactive", replan_latency=NAN), P, "replan_latency nan"),
    ("simulate allocator int", lambda: hrc.simulate(L, "fixed", allocator=5), A, "allocator: 5 is not a string"),
    ("simulate allocator unknown", lambda: hrc.simulate(L, "fixed", allocator="x"), P, "allocator"),
    ("simulate allocator limit 0", lambda: hrc.simulate(L, "fixed", allocator_time_limit=0), P, "allocator"),
    ("simulate beta_choice str", lambda: hrc.simulate(L, "fixed", beta_choice="x"), A,
     "beta_choice: 'x' is not a number"),
    ("simulate beta_choice list", lambda: hrc.simulate(L, "fixed", beta_choice=[1]), A,
     "beta_choice: [1] is not a number"),
    ("simulate beta_choice NaN", lambda: hrc.simulate(L, "fixed", beta_choice=NAN), P, "beta_choice nan must be"),
    ("simulate beta_choice inf", lambda: hrc.simulate(L, "fixed", beta_choice=INF), P, "beta_choice inf must be"),
    ("simulate beta_choice numpy", lambda: hrc.simulate(L, "fixed", beta_choice=numpy.float32(2))["status"],
     None, "ok"),
    ("simulate headings 2.5", lambda: hrc.simulate(L, "bayesian", headings=2.5), P, "headings: 2.5 is not a whole"),
    ("simulate headings huge", lambda: hrc.simulate(L, "bayesian", headings=10 ** 20), P, "headings: 1e+20"),
    ("simulate order str", lambda: hrc.simulate(L, "fixed", human="scripted", order="s1"), P,
     "order: a list of task ids, not 's1'"),
    ("simulate order ints", lambda: hrc.simulate(L, "fixed", human="scripted", order=[1]), P,
     "order: task id 1 is not a string"),
    ("simulate unknown keyword", lambda: hrc.simulate(L, "fixed", alhpa=1), P, 'unknown keyword "alhpa"'),
    ("simulate trajectory str", lambda: hrc.simulate(L, "fixed", human="trajectory", trajectory="x"), A,
     "trajectory: 'x' is not an array of rows"),
    ("simulate trajectory 3x4", lambda: hrc.simulate(L, "fixed", human="trajectory", trajectory=numpy.zeros((3, 4))),
     P, "not an array of shape (3, 4)"),
    ("simulate layout_id int", lambda: hrc.simulate(L, "fixed", layout_id=5), A, "layout_id: 5 is not a string"),
    ("simulate hook raises", lambda: hrc.simulate(L, Raises()), ValueError, "policy broke"),
    ("simulate deepcopy fails", lambda: hrc.simulate(L, NoCopy()), P, "copy.deepcopy(policy) failed"),
    ("simulate deepcopy junk", lambda: hrc.simulate(L, CopiesToJunk()), A,
     "copy.deepcopy(policy), 42, is not a robot policy"),
    ("simulate nested calls", lambda: hrc.simulate(L, Nested())["status"], None, "ok"),
    # a policy's context: indices, and lifetimes
    ("context done 10**6", lambda: hrc.simulate(L, Asks("done", 10 ** 6)), P,
     "done(task): 1000000 is not a task's layout index, 0 to 4 (the layout has 5 tasks)"),
    ("context done 5", lambda: hrc.simulate(L, Asks("done", 5)), P, "done(task): 5 is not"),
    ("context done -1", lambda: hrc.simulate(L, Asks("done", -1)), P, "done(task): -1 is not"),
    ("context done 2^70", lambda: hrc.simulate(L, Asks("done", 2 ** 70)), P, "done(task): 1180591620717411303424"),
    ("context done True", lambda: hrc.simulate(L, Asks("done", True)), A, "done(task): True is not an integer"),
    ("context done str", lambda: hrc.simulate(L, Asks("done", "s1")), A, "done(task): 's1' is not an integer"),
    ("context done None", lambda: hrc.simulate(L, Asks("done", None)), A, "done(task): None is not an integer"),
    ("context done float", lambda: hrc.simulate(L, Asks("done", 1.0)), A, "done(task): 1.0 is not an integer"),
    ("context done numpy", lambda: hrc.simulate(L, Asks("done", numpy.int64(7))), P, "done(task): 7 is not"),
    ("context task_position 99", lambda: hrc.simulate(L, Asks("task_position", 99)), P,
     "task_position(task): 99 is not"),
    ("context task_joint -1", lambda: hrc.simulate(L, Asks("task_joint", -1)), P, "task_joint(task): -1 is not"),
    ("context replan 5", lambda: hrc.simulate(L, Asks("replan", 5)), P,
     "replan(human_first): 5 is not -1 (none) or a task's layout index, 0 to 4"),
    ("context replan -2", lambda: hrc.simulate(L, Asks("replan", -2)), P, "replan(human_first): -2 is not -1"),
    ("context replan str", lambda: hrc.simulate(L, Asks("replan", "j1")), A, "replan(human_first): 'j1' is not"),
    ("context by hand", lambda: hrc.ReplanContext(), A, "not by hand"),
    ("kept context done (simulate)", lambda: kept_through_simulate(lambda c: c.done(0)), G,
     "ReplanContext: used after its hook returned"),
    ("kept context time (simulate)", lambda: kept_through_simulate(lambda c: c.time), G, "used after its hook"),
    ("kept context replan (simulate)", lambda: kept_through_simulate(lambda c: c.replan()), G, "used after its hook"),
    ("kept context task_count (simulate)", lambda: kept_through_simulate(lambda c: c.task_count), G,
     "used after its hook"),
    ("kept context done (experiment)", lambda: kept_through_experiment(lambda c: c.done(0)), G,
     "used after its hook"),
    ("kept context replan (experiment)", lambda: kept_through_experiment(lambda c: c.replan(1)), G,
     "used after its hook"),
    ("kept context robot_sequence (experiment)", lambda: kept_through_experiment(lambda c: c.robot_sequence), G,
     "used after its hook"),
    ("context kept for the next hook", lambda: hrc.simulate(L, KeepsThenUses()), G, "used after its hook"),
    ("context used by another thread", context_in_a_thread, None, None),
    # experiment
    ("experiment layouts int", lambda: hrc.experiment(42), A, "layouts: 42 is not a path"),
    ("experiment layouts missing", lambda: hrc.experiment("/no/such"), I, "/no/such: not a directory of layouts"),
    ("experiment participants 0", lambda: hrc.experiment(participants=0), P, "participants: 0 is not"),
    ("experiment participants -1", lambda: hrc.experiment(participants=-1), P, "participants: -1 is not"),
    ("experiment participants huge", lambda: hrc.experiment(participants=10 ** 12), P,
     "participants: 1000000000000 is not a number of participants, 1 to 2^30"),
    ("experiment participants float", lambda: hrc.experiment(participants=2.0), A,
     "participants: 2.0 is not an integer"),
    ("experiment participants True", lambda: hrc.experiment(participants=True), A,
     "participants: True is not an integer"),
    ("experiment participants str", lambda: hrc.experiment(participants="3"), A, "participants: '3' is not"),
    ("experiment seed -1", lambda: hrc.experiment(participants=1, seed=-1), P, "seed: -1 is not a seed"),
    ("experiment seed 2^53", lambda: hrc.experiment(participants=1, seed=2 ** 53), P,
     "seed: 9007199254740992 is not a seed (a whole number from 0 to 2^53 - 1"),
    ("experiment design int", lambda: hrc.experiment(participants=1, design=5), A, "design: 5 is not a string"),
    ("experiment design unknown", lambda: hrc.experiment(participants=1, design="x"), P, "design"),
    ("experiment human unknown", lambda: hrc.experiment(participants=1, human="x"), P, 'human model "x"'),
    ("experiment spread str", lambda: hrc.experiment(participants=1, beta_choice_spread="x"), A,
     "beta_choice_spread: 'x' is not a number"),
    ("experiment spread negative", lambda: hrc.experiment(participants=1, beta_choice_spread=-1), P,
     "spread -1 must be"),
    ("experiment spread NaN", lambda: hrc.experiment(participants=1, bezier_b_spread=NAN), P, "spread nan must be"),
    ("experiment avoiders 2", lambda: hrc.experiment(participants=1, avoiders=2), P, "avoiders 2 must be"),
    ("experiment crn int", lambda: hrc.experiment(participants=1, common_random_numbers=1), A,
     "common_random_numbers: 1 is not True or False"),
    ("experiment jobs str", lambda: hrc.experiment(participants=1, jobs="2"), A, "jobs: '2' is not an integer"),
    ("experiment jobs huge", lambda: hrc.experiment(participants=1, jobs=10 ** 20), P,
     "jobs: 100000000000000000000 is not a number of threads, 0 to 1024"),
    ("experiment jobs negative", lambda: hrc.experiment(participants=1, jobs=-1), P, "jobs: -1 is not"),
    ("experiment policy int", lambda: hrc.experiment(participants=1, policy=42), A,
     "policy: 42 is not a robot policy"),
    ("experiment policy class", lambda: hrc.experiment(participants=1, policy=Reactive), A,
     "(policy=Reactive(), say)"),
    ("experiment misspelt hook", lambda: hrc.experiment(participants=1, policy=Misspelt()), P,
     "has on_task_completed, which is not a hook"),
    ("experiment factory returns int", lambda: hrc.experiment(participants=1, policy=lambda robot: 42), A,
     '") returned, 42, is not a robot policy'),
    ("experiment factory returns misspelt",
     lambda: hrc.experiment(participants=1, policy=lambda robot: Misspelt()), P, "which is not a hook"),
    ("experiment factory raises", lambda: hrc.experiment(participants=1, policy=lambda robot: 1 / 0),
     ZeroDivisionError, "division by zero"),
    ("experiment deepcopy fails", lambda: hrc.experiment(participants=1, jobs=2, policy=NoCopy()), P,
     "copy.deepcopy(policy) failed"),
    ("experiment hook raises", lambda: hrc.experiment(participants=2, jobs=2, policy=Raises()), ValueError,
     "policy broke"),
    ("experiment nested calls", lambda: len(hrc.experiment(participants=1, jobs=2, dataframe=False,
                                                          policy=Nested())), None, 45),
    ("experiment dataframe str", lambda: hrc.experiment(participants=1, dataframe="yes"), A,
     "dataframe: 'yes' is not None, True or False"),
    ("experiment choices int", lambda: hrc.experiment(participants=1, choices=3), A, "choices: 3 is not a path"),
    ("experiment unknown keyword", lambda: hrc.experiment(participants=1, colour=1), P, 'unknown keyword "colour"'),
    # fit
    ("fit choices int", lambda: hrc.fit(42), A, "choices: 42 is not a path"),
    ("fit choices missing", lambda: hrc.fit("/no/such.csv"), I, "/no/such.csv: cannot open the choices file"),
    ("fit layouts int", lambda: hrc.fit("/no/such.csv", layouts=5), A, "layouts: 5 is not a path"),
    ("fit model int", lambda: hrc.fit("/no/such.csv", model=3), A, "model: 3 is not a string"),
    ("fit model unknown", lambda: hrc.fit("/no/such.csv", model="x"), P, 'model "x" is not one of'),
    ("fit by int", lambda: hrc.fit("/no/such.csv", by=3), A, "by: 3 is not None or"),
    ("fit by unknown", lambda: hrc.fit("/no/such.csv", by="x"), P, "fit: by 'x' is not one of"),
    ("fit random_effects str", lambda: hrc.fit("/no/such.csv", random_effects="yes"), A,
     "random_effects: 'yes' is not True or False"),
    ("fit quadrature 0", lambda: hrc.fit("/no/such.csv", quadrature_nodes=0), P, "quadrature_nodes: 0 is not in [1, 200]"),
    ("fit quadrature huge", lambda: hrc.fit("/no/such.csv", quadrature_nodes=10 ** 20), P, "quadrature_nodes: 1000"),
    ("fit quadrature float", lambda: hrc.fit("/no/such.csv", quadrature_nodes=2.5), A,
     "quadrature_nodes: 2.5 is not an integer"),
]


def run_forked(call, timeout=60):
    """call() in a child process: ("ok", repr of its result) or ("raised", module, class, message), or
    ("crashed", signal) / ("hung",)."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: one case, then out without running the parent's clean-ups
        os.close(read)
        try:
            result = call()
            out = ["ok", repr(result)]
        except BaseException as e:  # noqa: BLE001 (the case's outcome)
            out = ["raised", type(e).__module__, type(e).__qualname__, str(e)]
        os.write(write, json.dumps(out).encode())
        os._exit(0)
    os.close(write)
    ready, _, _ = select.select([read], [], [], timeout)
    if not ready:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        os.close(read)
        return ["hung"]
    chunks = []
    while True:
        chunk = os.read(read, 65536)
        if not chunk:
            break
        chunks.append(chunk)
    os.close(read)
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        return ["crashed", "killed by signal %d" % os.WTERMSIG(status)]
    return json.loads(b"".join(chunks).decode())


@pytest.mark.parametrize("call,error,phrase", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_wrong_input_is_refused_by_name_and_never_crashes(call, error, phrase):
    outcome = run_forked(call)
    if error is None:
        assert outcome[0] == "ok", outcome
        if phrase is not None:
            assert outcome[1] == repr(phrase)
        return
    assert outcome[0] == "raised", outcome
    _, module, name, message = outcome
    assert (module, name) == (error.__module__, error.__qualname__), outcome
    assert phrase in message, message
    if issubclass(error, hrc.Error):
        assert "(self:" not in message and "Unable to cast" not in message and "_hrc" not in message


def test_the_families_bases():
    # except ValueError / TypeError still catch what Python's own functions would raise them for.
    assert issubclass(hrc.ParameterError, ValueError) and issubclass(hrc.ParameterError, hrc.Error)
    assert issubclass(hrc.ArgumentTypeError, TypeError) and issubclass(hrc.ArgumentTypeError, hrc.ParameterError)
    for cls in (hrc.InputError, hrc.ProblemError, hrc.SolverError, hrc.LogicError):
        assert issubclass(cls, hrc.Error) and issubclass(cls, RuntimeError)
    assert all(getattr(hrc, n).__module__ == "hrc" for n in ("Error", "ParameterError", "ArgumentTypeError"))


def test_a_case_that_crashes_fails_alone():
    # The runner tells a crash from an error: a child killed by a signal is reported as such.
    def crash():
        faulthandler.disable()  # pytest's, inherited: its report of this crash would only be noise
        os.kill(os.getpid(), signal.SIGSEGV)

    assert run_forked(crash) == ["crashed", "killed by signal 11"]
    assert run_forked(lambda: copy.copy(1)) == ["ok", "1"]
