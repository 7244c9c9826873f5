// `hrc infer` and `hrc trajectory`: goal inference along a CSV trajectory and
// the human's path to a task as a CSV trajectory (docs/inference.md). Thin:
// parse, call the library, print.

#include "cli_support.hpp"
#include "commands.hpp"

#include "hrc/error.hpp"
#include "hrc/inference.hpp"
#include "hrc/layout.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/motion.hpp"
#include "hrc/simulation.hpp"
#include "hrc/io/trajectory_csv.hpp"

#include <charconv>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hrc::cli {
namespace {

struct InferOptions {
    std::string layout;
    std::string trajectory;
    InferenceParams params;
};

struct TrajectoryOptions {
    std::string layout;
    std::string to;
    std::string from;  // "X,Y"; empty: the layout's human start
    std::string side = "left";
    double dt = TrialOptions{}.dt;  // [s] the trials' observation step
    MotionParams motion;
};

void run_infer(const InferOptions& o) {
    as_usage([&] { validate(o.params); });  // bad options before any file is read
    const Layout layout = load_layout(o.layout);
    const Trajectory trajectory =
        o.trajectory == "-" ? parse_trajectory_csv(std::cin, "<stdin>") : read_trajectory_csv(o.trajectory);
    std::vector<Vec2> positions;
    for (const auto& p : trajectory) positions.push_back(p.pos);
    const BeliefTrace trace = infer_trajectory(task_positions(layout), positions, o.params);
    write_belief_csv(std::cout, layout, trajectory, trace);
}

void run_trajectory(const TrajectoryOptions& o) {
    // Bad options before any file is read.
    as_usage([&] { validate(o.motion); });
    if (!(std::isfinite(o.dt) && o.dt > 0))
        throw UsageError("--dt: " + format_number(o.dt) + " must be a finite number of seconds > 0");
    const std::optional<Vec2> start = o.from.empty() ? std::nullopt : std::optional(parse_point(o.from, "--from"));
    const Layout layout = load_layout(o.layout);
    const TaskIndex target = find_task(layout, o.to);
    if (target < 0) throw UsageError("--to: " + o.layout + " has no task with id " + quoted_excerpt(o.to));
    const Vec2 from = start.value_or(layout.human);
    static const std::map<std::string, Side> sides = {{"left", side_left}, {"right", side_right}, {"none", side_none}};
    const Path path = make_path(from, layout.tasks[static_cast<std::size_t>(target)].pos, sides.at(o.side), o.motion);
    write_trajectory_csv(std::cout, sample_path(path, layout.speed, o.dt));
}

}  // namespace

void register_inference(CLI::App& app) {
    auto infer_opts = std::make_shared<InferOptions>();
    auto* infer =
        app.add_subcommand("infer", "Bayesian goal inference along an observed trajectory (docs/model.md §4)");
    infer->add_option("LAYOUT", infer_opts->layout, "layout JSON file; every task is a candidate goal")->required();
    infer
        ->add_option("--trajectory", infer_opts->trajectory, "CSV with columns t,x,y, one observation a row; - = stdin")
        ->required();
    infer->add_option("--beta", infer_opts->params.beta, "rationality beta >= 0")->capture_default_str();
    infer->add_option("--gamma", infer_opts->params.gamma, "discount per unit of distance, in (0,1)")
        ->capture_default_str();
    infer->add_option("--utility", infer_opts->params.utility, "utility U of reaching the goal")->capture_default_str();
    infer->add_option("--cost", infer_opts->params.cost, "cost c per unit of distance")->capture_default_str();
    infer->add_option("--headings", infer_opts->params.headings, "number K of alternative headings, >= 3")
        ->check(integer_value)
        ->capture_default_str();
    infer->callback([infer_opts] { run_infer(*infer_opts); });

    auto traj_opts = std::make_shared<TrajectoryOptions>();
    auto* traj = app.add_subcommand("trajectory", "The human's path to a task as t,x,y CSV (docs/model.md §2.3, §2.5)");
    traj->add_option("LAYOUT", traj_opts->layout, "layout JSON file")->required();
    traj->add_option("--to", traj_opts->to, "id of the target task")->required();
    traj->add_option("--from", traj_opts->from, "start X,Y (default: the layout's human start)");
    traj->add_option("--side", traj_opts->side, "side the path first veers to")
        ->check(CLI::IsMember({"left", "right", "none"}))
        ->capture_default_str();
    traj->add_option("--dt", traj_opts->dt, "sampling interval [s], > 0")->capture_default_str();
    CLI::Option* a = traj->add_option("--bezier-a", traj_opts->motion.a, "control point along the way, in [0,1]")
                         ->capture_default_str();
    CLI::Option* b =
        traj->add_option("--bezier-b", traj_opts->motion.b, "control point offset to the side, >= 0 (0: straight)")
            ->capture_default_str();
    deprecated_alias(*traj, "--a", a, traj_opts->motion.a);
    deprecated_alias(*traj, "--b", b, traj_opts->motion.b);
    traj->callback([traj_opts] { run_trajectory(*traj_opts); });
}

}  // namespace hrc::cli
