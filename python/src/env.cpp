// hrc.env's trial: one trial whose robot the caller moves (docs/python.md "The environment").

#include "bindings.hpp"

#include "hrc/problem_builder.hpp"
#include "hrc/simulation.hpp"
#include "hrc/trial_observer.hpp"

#include <deque>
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

struct EnvTrial {
    Layout layout;  // the setup borrows it (EnvTrial lives on the heap, so it stays put)
    StepHistory history;
    std::optional<TrialSetup> setup;  // its settings are what the result record names (its robot: the agent)
    Trial& trial() { return setup->trial(); }
    const Trial& trial() const { return setup->trial(); }
};

}  // namespace

void bind_env(py::module_& m) {
    py::class_<EnvTrial>(m, "_EnvTrial")
        .def(py::init([](const Layout& layout, const std::string& human, const py::dict& human_options,
                         std::uint64_t seed, double dt, double time_limit, int history, bool belief,
                         const py::dict& inference, const std::string& decisions) {
            auto e = std::make_unique<EnvTrial>();
            e->layout = layout;
            e->history.keep = static_cast<std::size_t>(std::max(1, history));
            TrialSettings settings;
            settings.seed = seed;
            settings.human.kind = parse_kind(parse_human_kind, human);
            py::dict options = human_options;
            for (const auto& [key, value] : inference) options[key] = value;
            const auto given = set_parameters(settings, options, &e->layout, false);
            settings.trial.dt = dt;
            settings.trial.time_limit = time_limit;
            settings.trial.external_robot = true;
            settings.trial.robot_decisions = parse_robot_decisions(decisions);
            settings.trial.observer = &e->history;
            try {
                check_parameters_apply(settings, given, Spelling::python, {"the agent", belief});
                const auto watching = make_watching_robot(e->layout, belief, settings.inference);
                TrialParts parts;
                parts.robot = watching.get();
                e->setup.emplace(e->layout, settings, parts);
            } catch (const ParameterError& err) {
                rethrow_spelled(err);
            }
            return e;
        }))
        .def("advance",
             [](EnvTrial& e) {
                 py::gil_scoped_release release;
                 while (e.trial().advance())
                     if (e.trial().robot_pending()) return true;
                 return false;
             })
        .def("decide_robot", [](EnvTrial& e, TaskIndex task) { e.trial().decide_robot(task); })
        .def_property_readonly("robot_pending", [](const EnvTrial& e) { return e.trial().robot_pending(); })
        .def_property_readonly("asked",
                               [](const EnvTrial& e) { return std::string(to_string(e.trial().robot_asked())); })
        .def_property_readonly("finished", [](const EnvTrial& e) { return e.trial().finished(); })
        .def_property_readonly("time", [](const EnvTrial& e) { return e.trial().time(); })
        .def_property_readonly("human", [](const EnvTrial& e) { return point(e.trial().human_position()); })
        .def_property_readonly("robot", [](const EnvTrial& e) { return point(e.trial().robot_position()); })
        .def_property_readonly("remaining", [](const EnvTrial& e) { return e.trial().remaining(); })
        .def_property_readonly("human_waits_on", [](const EnvTrial& e) { return e.trial().human_waits_on(); })
        .def_property_readonly("robot_waits_on", [](const EnvTrial& e) { return e.trial().robot_waits_on(); })
        .def_property_readonly("robot_target", [](const EnvTrial& e) { return e.trial().robot_target(); })
        .def_property_readonly("belief",
                               [](const EnvTrial& e) {
                                   const auto b = e.trial().belief();
                                   return std::vector<double>(b.begin(), b.end());
                               })
        .def(
            "optimum",
            [](EnvTrial& e) {
                const LayoutState state = planning_state(e.trial());  // docs/model.md §5.1, §5.5
                Plan plan;
                {
                    py::gil_scoped_release release;
                    plan = e.setup->allocator().solve(make_problem(e.layout, state));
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
            TrialRecord record = trial_record(e.layout, e.setup->settings(), e.trial().result());
            record.robot = "agent";
            return record_dict(record);
        });
}

}  // namespace hrc::python
