"""hrc from Python: human-robot collaboration with Boltzmann goal inference and
the exact optimal task allocation (docs/python.md).

The C++ core does the work (the compiled module ``hrc._hrc``); results are
what the command line writes, bit for bit: ``simulate`` returns the JSON
object of ``hrc simulate``, ``experiment`` the rows of ``hrc experiment``
(a pandas DataFrame with exactly its columns when pandas is installed).
Errors are ``hrc.Error`` and its subclasses, with the C++ library's messages and
each naming the argument that is wrong (docs/python.md "Errors").
"""

import csv
import io
import json
import os

from . import _hrc
from ._hrc import (  # noqa: F401  (the public names)
    ArgumentTypeError,
    Error,
    GoalInference,
    InputError,
    Layout,
    LogicError,
    ParameterError,
    ProblemError,
    ReplanContext,
    Replanner,
    ReplanOutput,
    SolverError,
    Task,
    allocate,
    infer,
    load_layout,
    parse_layout,
)

__version__ = _hrc.__version__

__all__ = [
    "Error", "InputError", "ParameterError", "ArgumentTypeError", "ProblemError", "SolverError", "LogicError",
    "Layout", "Task", "load_layout", "parse_layout", "layout_from_dict", "stimuli", "stimulus", "stimuli_dir",
    "allocate", "GoalInference", "infer", "Replanner", "ReplanOutput", "ReplanContext",
    "simulate", "experiment", "EXPERIMENT_COLUMNS", "fit",
]


def stimuli_dir():
    """The folder of the shipped paper stimuli (the installed share/hrc/layouts/paper, or the source tree's)."""
    here = os.path.dirname(os.path.realpath(_hrc.__file__))
    for base in (os.environ.get("HRC_DATA_DIR"), os.path.join(here, _hrc._installed_data), _hrc.data_dir):
        if base and os.path.isdir(os.path.join(base, "layouts", "paper")):
            return os.path.realpath(os.path.join(base, "layouts", "paper"))
    raise InputError("the shipped stimuli are not found (set HRC_DATA_DIR to hrc's data/ or share/hrc folder)")


def stimuli():
    """The names of the shipped paper stimuli (docs/model.md §9), sorted."""
    d = stimuli_dir()
    return sorted(f[:-5] for f in os.listdir(d) if f.endswith(".json") and f not in ("selection.json", "generation.json"))


def stimulus(name):
    """A shipped paper stimulus by name, e.g. ``stimulus("candidate-011")``."""
    if not isinstance(name, str):
        raise ArgumentTypeError("name: %s is not a stimulus's name (a string)" % _describe(name))
    if name not in stimuli():
        raise InputError('stimulus "%s" is not one of %s' % (name, ", ".join(stimuli())))
    return load_layout(os.path.join(stimuli_dir(), name + ".json"))


def layout_from_dict(d, source="layout"):
    """A layout from a dict in the file format (docs/model.md §1.2), validated."""
    if not isinstance(d, dict):
        raise ArgumentTypeError("d: %s is not a dict (a layout file's object)" % _describe(d))
    try:
        text = json.dumps(d, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise InputError("%s: not a layout file's object (%s)" % (source, e)) from None
    return parse_layout(text, source)


def _describe(value):
    """A value as the module's messages show it: its repr, at most 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def simulate(layout, robot, human="sees-robot", seed=1, trajectory=None, dt=0.05, time_limit=1000.0,
             replan_latency=0.0, allocator="search", allocator_time_limit=10.0, layout_id=None, **options):
    """One trial, as ``hrc simulate``: returns its JSON object (a dict, the same numbers).

    ``layout``: a Layout or a layout file's path. ``robot``: "fixed", "reactive", "oracle", "bayesian", or a
    Python robot policy (an object with some of the hooks on_start, on_tasks_completed, on_human_arrived,
    on_goal_announced, on_observation; docs/python.md). ``human``: a model of docs/model.md §3, with its options
    as keywords (beta_choice, avoid_penalty, alpha, bezier_a, bezier_b, reach_radius, step_beta, change_rate; the
    scripted human's ``order``, a list of task ids); "trajectory" with ``trajectory`` an array of rows (t, x, y).
    The inference's options (beta, gamma, utility, cost, headings) are keywords too.
    """
    if isinstance(layout, (str, os.PathLike)):
        path = _hrc._path(layout, "layout")
        if layout_id is None:
            layout_id = os.path.splitext(os.path.basename(path))[0]
        layout = load_layout(path)
    if layout_id is None and isinstance(layout, Layout):
        layout_id = layout.name
    # The keywords go to the library's one trial setup, which refuses exactly what hrc simulate refuses.
    return _hrc._simulate(layout, layout_id, robot, human, options, seed, dt, time_limit, replan_latency, allocator,
                          allocator_time_limit, trajectory)


def _cell(column, text):
    if column in ("condition", "robot", "layout", "status"):
        return text
    if text == "":
        return None
    if column in ("participant", "seed") or column.endswith("_single") or column.endswith("_uncontested") \
            or column in ("single_tasks", "contested", "replans"):
        return int(text)
    return float(text)  # "inf" too


def _policy_factory(policy):
    """experiment's ``policy`` as a function of the slot's robot name: a policy (an object with hooks) in every
    slot, each trial its own copy; a function without hooks is that function; None, hrc's robots."""
    if policy is None:
        return None
    if callable(policy) and not isinstance(policy, type) and not any(n.startswith("on_") for n in dir(policy)):
        return policy
    _hrc._check_policy(policy, "policy")

    def copy_of_policy(_robot):
        import copy
        try:
            return copy.deepcopy(policy)
        except Exception as e:
            raise ParameterError("policy: copy.deepcopy(policy) failed (each trial runs a copy of the policy)") from e
    return copy_of_policy


#: hrc experiment's columns, in its order (docs/model.md §7.3).
EXPERIMENT_COLUMNS = tuple(next(csv.reader([_hrc._experiment_header])))


def experiment(layouts=None, participants=196, seed=1, design="paper", human="sees-robot", beta_choice_spread=None,
               bezier_b_spread=None, avoiders=None, common_random_numbers=False, dt=0.05, time_limit=1000.0,
               replan_latency=0.0, allocator="search", allocator_time_limit=10.0, jobs=0, policy=None,
               dataframe=None, choices=None, **options):
    """A batch of trials, as ``hrc experiment`` with the same settings and seed: its rows, in trial order.

    Returns a pandas DataFrame with exactly hrc experiment's columns when pandas is installed (``dataframe``:
    True requires it, False returns a list of dicts). ``layouts``: a folder of layouts (default: the shipped
    paper stimuli). ``policy``: a Python robot in every slot, a callable ``policy(robot_name)`` returning one
    per trial (None there: hrc's own robot), or None. The options of ``simulate`` are keywords; the human's
    beta_choice defaults to the population median (docs/model.md §8.4), as hrc experiment's does, and so do the
    spreads (None: hrc experiment's defaults, 0.3, 0 and 1; one given is refused for a human that lacks it).
    ``choices``: a path where the human's decisions are written, the table ``hrc experiment --choices`` writes
    (what ``fit`` reads). Ctrl-C stops it (KeyboardInterrupt) once the trials running then have ended.
    """
    if not (dataframe is None or dataframe is True or dataframe is False):
        raise ArgumentTypeError("dataframe: %s is not None, True or False" % _describe(dataframe))
    layouts = stimuli_dir() if layouts is None else layouts
    header, rows = _hrc._experiment(layouts, participants, seed, design, human, options, beta_choice_spread,
                                    bezier_b_spread, avoiders, common_random_numbers, dt, time_limit, replan_latency,
                                    allocator, allocator_time_limit, jobs, choices, _policy_factory(policy))
    columns = next(csv.reader([header]))
    if dataframe is not False:
        try:
            import pandas
        except ImportError:
            if dataframe:
                raise
        else:
            # The CSV hrc experiment writes, read by pandas' C parser with exact
            # floats (its default parser may be an ulp off).
            text = io.StringIO(header + "\n" + "\n".join(rows) + "\n")
            return pandas.read_csv(text, float_precision="round_trip",
                                   dtype={c: str for c in ("condition", "robot", "layout", "status")})
    return [dict((c, _cell(c, v)) for c, v in zip(columns, next(csv.reader([row])))) for row in rows]


def fit(choices, layouts=None, model="both", by=None, random_effects=False, quadrature_nodes=16):
    """The human's choice model fitted to a choices table, as ``hrc fit`` (docs/fitting.md): its JSON object (a
    dict), or with ``by="participant"`` one per participant (a list, in participant order).

    ``choices``: a choices CSV's path, or a pandas DataFrame with its columns (as ``pandas.read_csv`` reads the
    file). ``layouts``: the folder of the layouts it names by file stem (default: the paper stimuli).
    ``model``: blind, sees-robot or both; with ``random_effects`` (the population model) also mixture and all.
    """
    if by is not None and not isinstance(by, str):
        raise ArgumentTypeError("by: %s is not None or \"participant\"" % _describe(by))
    if by not in (None, "participant"):
        raise ParameterError("fit: by %r is not one of None, \"participant\"" % (by,))
    layouts = stimuli_dir() if layouts is None else layouts
    if hasattr(choices, "to_csv"):  # a DataFrame: its CSV, numbers at full precision
        text, is_text, source = choices.to_csv(index=False, lineterminator="\n"), True, "DataFrame"
    else:
        text = source = _hrc._path(choices, "choices")
        is_text = False
    # Ctrl-C stops it (KeyboardInterrupt) within a fraction of a second.
    out = _hrc._fit(text, is_text, source, layouts, model, by == "participant", random_effects, quadrature_nodes)
    return json.loads(out) if by is None else [json.loads(line) for line in out.splitlines()]
