// hrc.env's trial: one trial whose robot the caller moves (docs/python.md "The environment"), or
// whose human the caller moves beside hrc's robot, or both (hrc.env.Team, "Two agents").

#include "bindings.hpp"

#include "hrc/problem_builder.hpp"
#include "hrc/simulation.hpp"
#include "hrc/trial_observer.hpp"

#include <deque>
#include <memory>
#include <mutex>
#include <optional>

namespace hrc::python {

namespace {

// The human's positions at the last `keep` step boundaries.
struct StepHistory final : TrialObserver {
    std::size_t keep = 10;
    std::deque<std::pair<double, Vec2>> human;
    void on_step(const TrialStep& s) override {
        human.emplace_back(s.t, s.human);
        if (human.size() > keep) human.pop_front();
    }
};

// A trial and what its copies share (a copy is the whole trial as it stands, for a planner to
// branch: copy.deepcopy of the env). On the heap, never moved: the trial reports to `history`.
struct EnvTrial {
    std::shared_ptr<const Layout> layout;  // every copy's trial points to it
    std::shared_ptr<TrialSetup> setup;     // the settings (the result record's) and the allocator, shared
    // One call at a time into the trials that share the allocator (itself stateful): the long ones
    // release the GIL, so two Python threads could otherwise step one trial, or two copies, at once.
    std::shared_ptr<std::mutex> lock;
    StepHistory history;
    std::optional<Trial> trial;  // its own: the setup's, copied once

    std::unique_ptr<EnvTrial> copy() const {
        std::lock_guard<std::mutex> hold(*lock);
        auto c = std::make_unique<EnvTrial>();
        c->layout = layout, c->setup = setup, c->lock = lock, c->history = history;
        c->trial.emplace(*trial);
        c->trial->set_observer(&c->history);
        return c;
    }
};

// f() with the GIL released and the trial's lock held (the lock is let go before the GIL is
// taken back, so a thread holding the GIL and waiting for the lock cannot block its holder).
template <class F>
auto released(EnvTrial& e, F&& f) {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> hold(*e.lock);
    return f();
}

}  // namespace

void bind_env(py::module_& m) {
    py::class_<EnvTrial>(m, "_EnvTrial")
        // human_agent: the caller picks the human's every task (TrialParts::external_decisions), moving
        // as the human kind `human` moves (docs/model.md §2.4); robot: "agent" the caller's robot, or
        // the hrc robot kind the engine runs itself.
        .def(py::init([](const Layout& layout, const std::string& human, const py::dict& human_options,
                         std::uint64_t seed, double dt, double time_limit, int history, bool belief,
                         const py::dict& inference, const std::string& decisions, bool human_agent,
                         const std::string& robot) {
            auto e = std::make_unique<EnvTrial>();
            e->layout = std::make_shared<const Layout>(layout);
            e->lock = std::make_shared<std::mutex>();
            e->history.keep = static_cast<std::size_t>(std::max(1, history));
            TrialSettings settings;
            settings.seed = seed;
            settings.human.kind = parse_kind(parse_human_kind, human);
            py::dict options = human_options;
            for (const auto& [key, value] : inference) options[key] = value;
            const auto given = set_parameters(settings, options, e->layout.get(), false);
            settings.trial.dt = dt;
            settings.trial.time_limit = time_limit;
            const bool robot_agent = robot == "agent";
            settings.trial.external_robot = robot_agent;
            settings.trial.robot_decisions = parse_kind(parse_robot_decisions, decisions);
            if (!robot_agent) settings.robot = parse_kind(parse_robot_kind, robot);
            if (human_agent && moves_by_samples(settings.human.kind))
                throw ParameterError("human", "human \"" + human +
                                                  "\" cannot be the caller's human: it is given by its motion, "
                                                  "not by tasks picked one at a time (docs/model.md §3.10-§3.11)");
            try {
                check_parameters_apply(settings, given, Spelling::python,
                                       robot_agent ? RobotChoice{"the agent", belief} : RobotChoice{});
                TrialParts parts;
                parts.external_decisions = human_agent;
                std::unique_ptr<ReplanPolicy> watching;
                if (robot_agent) watching = make_watching_robot(*e->layout, belief, settings.inference);
                parts.robot = watching.get();  // null: settings.robot's, made by the setup
                e->setup = std::make_shared<TrialSetup>(*e->layout, settings, parts);
            } catch (const ParameterError& err) {
                rethrow_spelled(err);
            }
            e->trial.emplace(e->setup->trial());
            e->trial->set_observer(&e->history);
            return e;
        }),
             py::arg("layout"), py::arg("human"), py::arg("human_options"), py::arg("seed"), py::arg("dt"),
             py::arg("time_limit"), py::arg("history"), py::arg("belief"), py::arg("inference"),
             py::arg("decisions"), py::arg("human_agent") = false, py::arg("robot") = "agent")
        .def("advance",  // to the next decision of the caller's (true) or the end (false)
             [](EnvTrial& e) {
                 return released(e, [&] {
                     while (e.trial->advance())
                         if (e.trial->robot_pending() || e.trial->pending()) return true;
                     return false;
                 });
             })
        .def_property_readonly("human_pending",
                               [](const EnvTrial& e) {
                                   std::lock_guard<std::mutex> hold(*e.lock);
                                   return e.trial->pending();
                               })
        .def_property_readonly(
            "human_after_robot",
            [](const EnvTrial& e) {
                // At a pending robot decision: whether the human picks at this same instant once the
                // robot has decided (the engine decides the robot first, docs/model.md §2.7), so that
                // both are asked in one step. A copy is told any choice: none completes a task, so
                // whether the human picks does not depend on which.
                std::lock_guard<std::mutex> hold(*e.lock);
                if (!e.trial->robot_pending()) return false;
                Trial probe(*e.trial);
                probe.set_observer(nullptr);
                probe.decide_robot(probe.robot_choices().front());
                return probe.pending();
            })
        .def("decide_human",  // the side drawn as a model's pick draws it (Trial::decide)
             [](EnvTrial& e, TaskIndex task) {
                 released(e, [&] {
                     if (!e.trial->pending()) throw LogicError("env: no human decision is pending");
                     e.trial->decide(task);
                 });
             })
        .def("decide_robot",  // the optimal and epsilon humans pick after it, through the allocator
             [](EnvTrial& e, TaskIndex task) { released(e, [&] { e.trial->decide_robot(task); }); })
        .def(
            "copy", [](const EnvTrial& e) { return e.copy(); }, "the trial as it stands, to be stepped on its own")
        .def("__deepcopy__", [](const EnvTrial& e, const py::dict&) { return e.copy(); })
        .def("state",
             [](const EnvTrial& e) {
                 // What an observation and its info show, in one call (one lock, one crossing):
                 // time, both positions, the tasks done (bytes, 0/1 per layout task), the tasks the
                 // human and the robot wait on and the robot's target (-1: none), the choices
                 // (robot_choices), whether the trial has ended and why the robot is asked.
                 std::lock_guard<std::mutex> hold(*e.lock);
                 const Trial& t = *e.trial;
                 const Vec2 h = t.human_position(), r = t.robot_position();
                 std::vector<std::int8_t> done(e.layout->tasks.size(), 1);
                 for (TaskIndex i : t.remaining()) done[static_cast<std::size_t>(i)] = 0;
                 return py::make_tuple(t.time(), h.x(), h.y(), r.x(), r.y(),
                                       py::bytes(reinterpret_cast<const char*>(done.data()), done.size()),
                                       t.human_waits_on(), t.robot_waits_on(), t.robot_target(), t.robot_choices(),
                                       t.finished(), std::string(to_string(t.robot_asked())));
             })
        .def_property_readonly("time",
                               [](const EnvTrial& e) {
                                   std::lock_guard<std::mutex> hold(*e.lock);
                                   return e.trial->time();
                               })
        .def_property_readonly("belief",
                               [](const EnvTrial& e) {
                                   std::lock_guard<std::mutex> hold(*e.lock);
                                   const auto b = e.trial->belief();
                                   return std::vector<double>(b.begin(), b.end());
                               })
        .def(
            "optimum",
            [](EnvTrial& e) {
                const Plan plan = released(e, [&] {  // docs/model.md §5.1, §5.5
                    return e.setup->allocator().solve(make_problem(*e.layout, planning_state(*e.trial)));
                });
                if (plan.status == SolveStatus::infeasible) throw LogicError("env: no plan from the current state");
                return py::make_tuple(plan.makespan, plan.of(Agent::robot));
            },
            "(makespan, the robot's task indices) of the team-optimal plan from now")
        .def_property_readonly("history",
                               [](const EnvTrial& e) {
                                   std::lock_guard<std::mutex> hold(*e.lock);
                                   py::list out;
                                   for (const auto& [t, p] : e.history.human)
                                       out.append(py::make_tuple(t, p.x(), p.y()));
                                   return out;
                               })
        .def_property_readonly("result", [](const EnvTrial& e) {
            // hrc simulate's record (as hrc.simulate returns it), the robot the agent's.
            TrialRecord record;
            {
                std::lock_guard<std::mutex> hold(*e.lock);
                record = trial_record(*e.layout, e.setup->settings(), e.trial->result());
            }
            if (e.setup->settings().trial.external_robot) record.robot = "agent";
            return record_dict(record);
        });
}

}  // namespace hrc::python
