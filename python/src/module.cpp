// hrc's Python module (docs/python.md): the library's value types and entry
// points through pybind11, results as the CLI writes them (the same io
// functions, so the same bits), hrc::Error's family as Python exceptions, and
// the GIL released around long C++ work. The Python package (python/hrc/)
// wraps this module, _hrc, with the conveniences (DataFrames, the env).

#include "hrc/hrc.hpp"
#include "hrc/fit.hpp"  // opt-in, not in hrc.hpp
#include "hrc/io/fit_json.hpp"
#include "hrc/io/choices.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/io/plan_json.hpp"
#include "hrc/io/trace.hpp"
#include "hrc/io/trial_csv.hpp"
#include "hrc/text.hpp"
#if HRC_HAS_GLPK
#include "hrc/milp_allocator.hpp"
#endif

#include "python_policy.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <deque>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace hrc;

namespace {

py::tuple point(const Vec2& p) { return py::make_tuple(p.x(), p.y()); }
Vec2 vec2(const py::sequence& s) {
    if (py::len(s) != 2) throw ParameterError("a point is two numbers (x, y)");
    return Vec2(s[0].cast<double>(), s[1].cast<double>());
}
py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

std::unique_ptr<Allocator> named_allocator(const std::string& name, double time_limit) {
    AllocatorOptions options;
    options.time_limit = time_limit;
    validate(options);
    if (name == "search") return make_search_allocator(options);
#if HRC_HAS_GLPK
    if (name == "milp") return make_milp_allocator(options);
#endif
    if (name == "milp") throw InputError("allocator milp: this hrc was built without GLPK; use search");
    throw ParameterError("allocator \"" + name + "\" is not one of search, milp");
}

// The human model from keyword arguments, as hrc simulate's options set it;
// `layout` null: many layouts (an experiment), where a scripted order means nothing.
HumanModel human_model(const std::string& kind, const py::dict& options, const Layout* layout) {
    HumanModel h;
    h.kind = parse_human_kind(kind);
    for (const auto& [key, value] : options) {
        const std::string k = key.cast<std::string>();
        if (k == "order") {
            if (!layout) throw ParameterError("order: an experiment runs many layouts; a scripted human is for one");
            if (h.kind != HumanKind::scripted)
                throw ParameterError("order: only the scripted human follows an order (human is \"" + kind + "\")");
            std::string ids;
            for (const auto& id : value.cast<std::vector<std::string>>()) ids += (ids.empty() ? "" : ",") + id;
            h.script = parse_task_order(*layout, ids, "order");
            continue;
        }
        if (k == "beta_choice") h.beta_choice = value.cast<double>();
        else if (k == "avoid_penalty") h.avoid_penalty = value.cast<double>();
        else if (k == "alpha") h.alpha = value.cast<double>();
        else if (k == "bezier_a") h.motion.a = value.cast<double>();
        else if (k == "bezier_b") h.motion.b = value.cast<double>();
        else if (k == "reach_radius") h.reach_radius = value.cast<double>();
        else if (k == "step_beta") h.steering.beta = value.cast<double>();
        else if (k == "change_rate") h.steering.change_rate = value.cast<double>();
        else throw ParameterError("human option \"" + k + "\" is not one of beta_choice, avoid_penalty, alpha, "
                                  "bezier_a, bezier_b, reach_radius, step_beta, change_rate, order");
    }
    return h;
}

InferenceParams inference_params(const py::dict& options) {
    InferenceParams p;
    for (const auto& [key, value] : options) {
        const std::string k = key.cast<std::string>();
        if (k == "beta") p.beta = value.cast<double>();
        else if (k == "gamma") p.gamma = value.cast<double>();
        else if (k == "utility") p.utility = value.cast<double>();
        else if (k == "cost") p.cost = value.cast<double>();
        else if (k == "headings") p.headings = value.cast<int>();
        else throw ParameterError("inference option \"" + k + "\" is not one of beta, gamma, utility, cost, headings");
    }
    validate(p);
    return p;
}

// The options of a trial that simulate and experiment both take.
TrialOptions trial_options(double dt, double time_limit, double replan_latency) {
    TrialOptions options;
    options.dt = dt;
    options.time_limit = time_limit;
    options.replan_latency = replan_latency;
    return options;
}

Trajectory trajectory_of(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
    if (a.ndim() != 2 || (a.shape(1) != 3 && a.shape(1) != 2))
        throw ParameterError("trajectory: an array of rows (t, x, y), or (x, y), shape (n, 3) or (n, 2)");
    const auto r = a.unchecked<2>();
    Trajectory t;
    const bool timed = a.shape(1) == 3;
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
        t.push_back({timed ? r(i, 0) : static_cast<double>(i), Vec2(r(i, timed ? 1 : 0), r(i, timed ? 2 : 1))});
    return t;
}

// --- hrc.env's trial: the robot is the caller's (TrialOptions::external_robot)

// The human's positions at the last `keep` step boundaries.
struct StepHistory final : TrialObserver {
    std::size_t keep = 10;
    std::deque<std::pair<double, Vec2>> human;
    void on_step(const TrialStep& s) override {
        human.emplace_back(s.t, s.human);
        if (human.size() > keep) human.pop_front();
    }
};

struct EnvTrial {
    Layout layout;
    TrialSettings settings;  // what the result record names (its robot: the agent)
    StepHistory history;
    std::unique_ptr<Allocator> allocator = make_search_allocator();
    std::optional<Trial> trial;
};

}  // namespace

PYBIND11_MODULE(_hrc, m) {
    m.doc() = "hrc's C++ core (docs/python.md); import hrc, not this module";
    m.attr("__version__") = HRC_VERSION;
    m.attr("data_dir") = HRC_DATA_DIR;                // the source tree's data/ (a build tree's module)
    m.attr("_installed_data") = HRC_INSTALLED_DATA;   // share/hrc, relative to an installed module
    m.attr("_experiment_header") = csv_header(false);

    // --- errors: hrc::Error's family, the base registered first so the derived are tried first
    auto error = py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
    py::register_exception<InputError>(m, "InputError", error.ptr());
    py::register_exception<ParameterError>(m, "ParameterError", error.ptr());
    py::register_exception<ProblemError>(m, "ProblemError", error.ptr());
    py::register_exception<SolverError>(m, "SolverError", error.ptr());
    py::register_exception<LogicError>(m, "LogicError", error.ptr());

    // --- layouts
    py::class_<Task>(m, "Task", "a task of a layout: its id, whether it is joint, its position")
        .def_readonly("id", &Task::id)
        .def_property_readonly("joint", [](const Task& t) { return is_joint(t); })
        .def_property_readonly("pos", [](const Task& t) { return point(t.pos); })
        .def("__repr__", [](const Task& t) {
            return "Task(" + t.id + ", " + (is_joint(t) ? "joint" : "single") + ", (" + number(t.pos.x()) + ", " +
                   number(t.pos.y()) + "))";
        });
    py::class_<Layout>(m, "Layout", "a planar layout (docs/model.md §1): load_layout, parse_layout, stimulus")
        .def_readonly("name", &Layout::name)
        .def_readonly("speed", &Layout::speed)
        .def_property_readonly("human", [](const Layout& l) { return point(l.human); })
        .def_property_readonly("robot", [](const Layout& l) { return point(l.robot); })
        .def_readonly("tasks", &Layout::tasks)
        .def("task_index", [](const Layout& l, const std::string& id) { return task_index(l, id); },
             "the layout index of the task with this id (InputError when there is none)")
        .def("to_json", [](const Layout& l) { return layout_to_json(l); }, "the layout in its file format")
        .def("__repr__", [](const Layout& l) {
            return "Layout(" + l.name + ", " + std::to_string(l.tasks.size()) + " tasks)";
        });
    m.def("load_layout", [](const std::string& path) { return load_layout(path); }, py::arg("path"),
          "a layout file (JSON, docs/model.md §1.2), validated; InputError names the file and what is wrong");
    m.def("parse_layout", [](const std::string& text, const std::string& source) { return parse_layout(text, source); },
          py::arg("text"), py::arg("source") = "layout", "a layout from its JSON text, validated");

    // --- allocation (hrc allocate)
    m.def(
        "allocate",
        [](const Layout& layout, const std::string& allocator, double time_limit, const std::vector<std::string>& done,
           std::optional<std::string> human_first, std::optional<std::string> robot_first,
           std::optional<py::sequence> human_pos, std::optional<py::sequence> robot_pos) {
            LayoutState state;
            for (const auto& id : done) state.done.push_back(require_task(layout, id, "done"));
            if (human_first) state.first[0] = require_task(layout, *human_first, "human_first");
            if (robot_first) state.first[1] = require_task(layout, *robot_first, "robot_first");
            if (human_pos) state.position[0] = vec2(*human_pos);
            if (robot_pos) state.position[1] = vec2(*robot_pos);
            auto solver = named_allocator(allocator, time_limit);
            const AllocationProblem problem = make_problem(layout, state);
            Plan plan;
            {
                py::gil_scoped_release release;
                plan = solver->solve(problem);
            }
            return json_loads(plan_json(layout, plan, solver->name()));
        },
        py::arg("layout"), py::arg("allocator") = "search", py::arg("time_limit") = AllocatorOptions{}.time_limit,
        py::arg("done") = std::vector<std::string>{}, py::arg("human_first") = py::none(),
        py::arg("robot_first") = py::none(), py::arg("human_pos") = py::none(), py::arg("robot_pos") = py::none(),
        "the team's optimal allocation from a state, as hrc allocate prints it (a dict)");

    // --- goal inference
    py::class_<GoalInference>(m, "GoalInference", "Boltzmann goal inference over goals (docs/model.md §4)")
        .def(py::init([](const Layout& layout, const py::dict& params) {
                 return GoalInference(task_positions(layout), inference_params(params));
             }),
             py::arg("layout"), py::arg("params") = py::dict(), "every task of the layout a goal, uniform")
        .def("observe", [](GoalInference& g, py::sequence from, py::sequence to) { g.observe(vec2(from), vec2(to)); },
             py::arg("from_"), py::arg("to"), "one observed step (docs/model.md §4.2, §4.3)")
        .def("remove", &GoalInference::remove, py::arg("goal"), "a completed task leaves the belief (§4.4)")
        .def("restart", &GoalInference::restart, "uniform over the goals still active (§4.4)")
        .def_property_readonly("posterior",
                               [](const GoalInference& g) {
                                   const auto p = g.posterior();
                                   return py::array_t<double>(static_cast<py::ssize_t>(p.size()), p.data());
                               })
        .def_property_readonly("map_goal", &GoalInference::map_goal);
    m.def(
        "infer",
        [](const Layout& layout, const py::array_t<double, py::array::c_style | py::array::forcecast>& trajectory,
           const py::dict& params) {
            std::vector<Vec2> positions;
            for (const TrajectoryPoint& p : trajectory_of(trajectory)) positions.push_back(p.pos);
            const std::vector<Vec2> goals = task_positions(layout);
            const InferenceParams p = inference_params(params);
            BeliefTrace trace;
            {
                py::gil_scoped_release release;
                trace = infer_trajectory(goals, positions, p);
            }
            py::array_t<double> out({static_cast<py::ssize_t>(trace.steps()), static_cast<py::ssize_t>(goals.size())});
            std::copy(trace.posterior.begin(), trace.posterior.end(), out.mutable_data());
            return out;
        },
        py::arg("layout"), py::arg("trajectory"), py::arg("params") = py::dict(),
        "the posterior after every point of a trajectory, as hrc infer (rows: points, columns: the layout's tasks)");

    // --- the online re-planner
    py::class_<ReplanOutput>(m, "ReplanOutput", "what the robot should do next (Replanner.update)")
        .def_property_readonly("status", [](const ReplanOutput& o) { return std::string(to_string(o.status)); })
        .def_property_readonly("reason", [](const ReplanOutput& o) { return std::string(to_string(o.reason)); })
        .def_readonly("replans", &ReplanOutput::replans)
        .def_readonly("robot_target", &ReplanOutput::robot_target)
        .def_readonly("robot_sequence", &ReplanOutput::robot_sequence)
        .def_readonly("human_sequence", &ReplanOutput::human_sequence)
        .def_readonly("makespan", &ReplanOutput::makespan)
        .def_readonly("belief", &ReplanOutput::belief)
        .def_readonly("map_goal", &ReplanOutput::map_goal)
        .def_readonly("replan_ready_at", &ReplanOutput::replan_ready_at);
    py::class_<Replanner>(m, "Replanner", "the online re-planner a robot's own code runs (docs/model.md §6.9)")
        .def(py::init([](const Layout& layout, const std::string& robot, const py::dict& inference,
                         double replan_latency) {
                 ReplannerOptions options;
                 options.inference = inference_params(inference);
                 options.replan_latency = replan_latency;
                 return Replanner(layout, parse_robot_kind(robot), options);
             }),
             py::arg("layout"), py::arg("robot"), py::arg("inference") = py::dict(), py::arg("replan_latency") = 0.0)
        .def(
            "update",
            [](Replanner& r, double time, py::sequence human, py::sequence robot, const std::vector<TaskIndex>& done,
               const std::string& human_activity, bool robot_waiting, std::optional<TaskIndex> human_goal,
               bool observation) {
                ReplanInput in;
                in.time = time;
                in.human = vec2(human);
                in.robot = vec2(robot);
                in.done = done;
                if (human_activity == "moving") in.human_activity = HumanActivity::moving;
                else if (human_activity == "waiting") in.human_activity = HumanActivity::waiting;
                else if (human_activity == "idle") in.human_activity = HumanActivity::idle;
                else throw ParameterError("human_activity \"" + human_activity + "\" is not one of moving, waiting, idle");
                in.robot_waiting = robot_waiting;
                in.human_goal = human_goal;
                in.observation = observation;
                ReplanOutput out;
                {
                    py::gil_scoped_release release;
                    r.update(in, out);
                }
                return out;
            },
            py::arg("time"), py::arg("human"), py::arg("robot"), py::arg("done") = std::vector<TaskIndex>{},
            py::arg("human_activity") = "moving", py::arg("robot_waiting") = false, py::arg("human_goal") = py::none(),
            py::arg("observation") = true, "what the robot knows now -> what it should do (ReplanOutput)");

    // --- one trial whose robot the caller moves (hrc.env, docs/python.md "The environment")
    py::class_<EnvTrial>(m, "_EnvTrial")
        .def(py::init([](const Layout& layout, const std::string& human, const py::dict& human_options,
                         std::uint64_t seed, double dt, double time_limit, int history, bool belief,
                         const py::dict& inference, const std::string& decisions) {
            auto e = std::make_unique<EnvTrial>();
            e->layout = layout;
            e->history.keep = static_cast<std::size_t>(std::max(1, history));
            const HumanModel h = human_model(human, human_options, &e->layout);
            TrialOptions options;
            options.dt = dt;
            options.time_limit = time_limit;
            options.external_robot = true;
            if (decisions == "idle") options.robot_decisions = RobotDecisions::when_idle;
            else if (decisions == "arrivals") options.robot_decisions = RobotDecisions::at_human_arrivals;
            else if (decisions == "steps") options.robot_decisions = RobotDecisions::every_step;
            else throw ParameterError("decisions \"" + decisions + "\" is not one of idle, arrivals, steps");
            options.observer = &e->history;
            e->settings.seed = seed;
            e->settings.human = h;
            e->settings.inference = inference_params(inference);
            e->settings.trial = options;
            const auto watching = make_watching_robot(e->layout, belief, e->settings.inference);
            e->trial.emplace(e->layout, *watching, h, seed, e->allocator.get(), options);  // validates them
            return e;
        }))
        .def("advance",
             [](EnvTrial& e) {
                 py::gil_scoped_release release;
                 while (e.trial->advance())
                     if (e.trial->robot_pending()) return true;
                 return false;
             })
        .def("decide_robot", [](EnvTrial& e, TaskIndex task) { e.trial->decide_robot(task); })
        .def_property_readonly("robot_pending", [](const EnvTrial& e) { return e.trial->robot_pending(); })
        .def_property_readonly("asked",
                               [](const EnvTrial& e) { return std::string(to_string(e.trial->robot_asked())); })
        .def_property_readonly("finished", [](const EnvTrial& e) { return e.trial->finished(); })
        .def_property_readonly("time", [](const EnvTrial& e) { return e.trial->time(); })
        .def_property_readonly("human", [](const EnvTrial& e) { return point(e.trial->human_position()); })
        .def_property_readonly("robot", [](const EnvTrial& e) { return point(e.trial->robot_position()); })
        .def_property_readonly("remaining", [](const EnvTrial& e) { return e.trial->remaining(); })
        .def_property_readonly("human_waits_on", [](const EnvTrial& e) { return e.trial->human_waits_on(); })
        .def_property_readonly("robot_waits_on", [](const EnvTrial& e) { return e.trial->robot_waits_on(); })
        .def_property_readonly("robot_target", [](const EnvTrial& e) { return e.trial->robot_target(); })
        .def_property_readonly("belief",
                               [](const EnvTrial& e) {
                                   const auto b = e.trial->belief();
                                   return std::vector<double>(b.begin(), b.end());
                               })
        .def(
            "optimum",
            [](EnvTrial& e) {
                // The team-optimal plan from now (docs/model.md §5.1, §5.5): the tasks done, both positions,
                // the waiting human's task forced first (hrc's humans never leave it); the robot's waiting is
                // not forced (the agent may leave).
                LayoutState state;
                const auto left = e.trial->remaining();
                for (TaskIndex t = 0; t < static_cast<TaskIndex>(e.layout.tasks.size()); ++t)
                    if (std::find(left.begin(), left.end(), t) == left.end()) state.done.push_back(t);
                if (e.trial->human_waits_on() >= 0) state.first[0] = e.trial->human_waits_on();
                state.position[0] = e.trial->human_position();
                state.position[1] = e.trial->robot_position();
                Plan plan;
                {
                    py::gil_scoped_release release;
                    plan = e.allocator->solve(make_problem(e.layout, state));
                }
                if (plan.status == SolveStatus::infeasible) throw LogicError("env: no plan from the current state");
                return py::make_tuple(plan.makespan, plan.of(Agent::robot));
            },
            "(makespan, the robot's task indices) of the team-optimal plan from now")
        .def_property_readonly("history",
                               [](const EnvTrial& e) {
                                   py::list out;
                                   for (const auto& [t, p] : e.history.human)
                                       out.append(py::make_tuple(t, p.x(), p.y()));
                                   return out;
                               })
        .def_property_readonly("result", [](const EnvTrial& e) {
            // hrc simulate's record (as hrc.simulate returns it), the robot the agent's.
            py::object out = json_loads(trial_result_json(e.layout, e.settings, e.trial->result(), e.layout.name));
            out["robot"] = "agent";
            return out;
        });

    // --- fitting the choice model (hrc fit)
    m.def(
        "_fit",
        [](const std::string& choices, bool is_text, const std::string& source, const std::string& layouts_dir,
           const std::string& model, bool by_participant, bool random_effects, int quadrature_nodes) {
            std::vector<ChoiceRecord> records;
            if (is_text) {
                std::istringstream in(choices);
                records = read_choices(in, source);
                if (records.empty()) throw InputError(source + ": no decisions after the header");
            } else {
                records = read_choices_file(choices);
            }
            const std::vector<Layout> layouts = load_choice_layouts(layouts_dir);
            const std::vector<ChoiceModel> models = parse_choice_models(model);
            if (random_effects && by_participant)
                throw ParameterError("fit: random effects fit the population, not each participant (by)");
            if (quadrature_nodes < 1 || quadrature_nodes > 200)
                throw ParameterError("fit: quadrature_nodes " + std::to_string(quadrature_nodes) +
                                     " is not in [1, 200]");
            py::gil_scoped_release release;
            if (random_effects) {
                RandomEffectsOptions options;
                options.quadrature_nodes = quadrature_nodes;
                return population_fit_json(fit_population(records, layouts, source, models, options), source);
            }
            if (!by_participant) return fit_json(fit_choices(records, layouts, source, models), source);
            std::string lines;
            for (const auto& [participant, f] : fit_choices_by_participant(records, layouts, source, models))
                lines += participant_fit_json(f, participant) + "\n";
            return lines;
        },
        py::arg("choices"), py::arg("is_text"), py::arg("source"), py::arg("layouts"), py::arg("model"),
        py::arg("by_participant"), py::arg("random_effects"), py::arg("quadrature_nodes"));

    // --- trials and experiments
    bind_python_policy(m);
    m.def(
        "_simulate",
        [](const Layout& layout, const std::string& layout_id, const py::object& robot, const std::string& human,
           const py::dict& human_options, std::uint64_t seed, const py::dict& inference, double dt,
           double time_limit, double replan_latency, const std::string& allocator, double allocator_time_limit,
           std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>> trajectory) {
            TrialSettings settings;
            settings.seed = seed;
            settings.human = human_model(human, human_options, &layout);
            if (trajectory) settings.human.trajectory = trajectory_of(*trajectory);
            settings.inference = inference_params(inference);
            settings.trial = trial_options(dt, time_limit, replan_latency);
            settings.allocator = parse_allocator_kind(allocator);
            settings.allocator_options.time_limit = allocator_time_limit;
            std::unique_ptr<ReplanPolicy> policy;
            if (py::isinstance<py::str>(robot)) {
                settings.robot = parse_robot_kind(robot.cast<std::string>());
                policy = make_robot(settings.robot, layout, settings.inference);
            } else {
                policy = std::make_unique<PythonPolicy>(robot);
            }
            validate(settings, layout);
            auto solver = named_allocator(allocator, allocator_time_limit);
            TrialResult r;
            {
                py::gil_scoped_release release;  // a Python policy takes it back in its hooks
                r = run_trial(layout, *policy, settings.human, seed, *solver, settings.trial);
            }
            py::object out = json_loads(trial_result_json(layout, settings, r, layout_id));
            if (!py::isinstance<py::str>(robot)) out["robot"] = std::string(policy->name());
            return out;
        },
        py::arg("layout"), py::arg("layout_id"), py::arg("robot"), py::arg("human"), py::arg("human_options"),
        py::arg("seed"), py::arg("inference"), py::arg("dt"), py::arg("time_limit"), py::arg("replan_latency"),
        py::arg("allocator"), py::arg("allocator_time_limit"), py::arg("trajectory") = py::none());
    m.def(
        "_experiment",
        [](const std::string& layouts_dir, int participants, std::uint64_t seed, const std::string& design,
           const std::string& human, const py::dict& human_options, double beta_choice_spread, double bezier_b_spread,
           double avoiders, bool common_random_numbers, const py::dict& inference, double dt, double time_limit,
           double replan_latency, const std::string& allocator, double allocator_time_limit, int jobs,
           const py::object& policy_factory) {
            ExperimentSettings s;
            s.participants = participants;
            s.seed = seed;
            s.design = parse_design(design);
            HumanModel h = human_model(human, human_options, nullptr);
            if (!human_options.contains("beta_choice")) h.beta_choice = population_human().beta_choice;
            s.human = h;
            s.spread.beta_choice = beta_choice_spread;
            s.spread.bezier_b = bezier_b_spread;
            s.spread.avoiders = avoiders;
            s.common_random_numbers = common_random_numbers;
            s.inference = inference_params(inference);
            s.trial = trial_options(dt, time_limit, replan_latency);
            s.allocator = parse_allocator_kind(allocator);
            s.allocator_options.time_limit = allocator_time_limit;
            const auto layouts = load_layout_dir(layouts_dir);
            const auto trials = make_trials(s, layouts);
            (void)named_allocator(allocator, allocator_time_limit);  // checks the name before any work
            const AllocatorFactory make_allocator = [&] { return named_allocator(allocator, allocator_time_limit); };
            // A Python factory: called with the slot's robot name; None keeps hrc's own robot there.
            PolicyFactory make_policy;
            if (!policy_factory.is_none()) {
                make_policy = [&policy_factory, &s](const TrialSpec& spec,
                                                    const Layout& layout) -> std::unique_ptr<ReplanPolicy> {
                    PythonCall acquire;
                    py::object made = policy_factory(std::string(to_string(spec.robot)));
                    if (made.is_none()) return make_robot(spec.robot, layout, s.inference);
                    return std::make_unique<PythonPolicy>(made);
                };
            }
            std::vector<std::string> rows(trials.size());
            RunCallbacks callbacks;
            callbacks.on_row = [&](std::size_t i, const TrialRow& row) { rows[i] = csv_row(row, false); };
            {
                // The workers' Python thread states, freed once they have ended (after an error too).
                struct FreeKept {
                    ~FreeKept() { PythonCall::free_kept_thread_states(); }
                } free_kept;
                py::gil_scoped_release release;
                run_trials(s, layouts, trials, jobs > 0 ? jobs : available_cpus(), make_allocator, callbacks,
                           make_policy ? make_policy : PolicyFactory{});
            }
            return py::make_tuple(csv_header(false), rows);
        },
        py::arg("layouts"), py::arg("participants"), py::arg("seed"), py::arg("design"), py::arg("human"),
        py::arg("human_options"), py::arg("beta_choice_spread"), py::arg("bezier_b_spread"), py::arg("avoiders"),
        py::arg("common_random_numbers"), py::arg("inference"), py::arg("dt"), py::arg("time_limit"),
        py::arg("replan_latency"), py::arg("allocator"), py::arg("allocator_time_limit"), py::arg("jobs"),
        py::arg("policy_factory"));
}
