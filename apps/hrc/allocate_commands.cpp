// `hrc allocate` and `hrc layouts check`: parse, call the library, print.

#include "cli_support.hpp"
#include "commands.hpp"

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"
#include "hrc/layout.hpp"
#include "hrc/io/plan_json.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/problem_builder.hpp"
#include "hrc/text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace hrc::cli {
namespace {

struct AllocateArgs {
    std::string layout;
    std::string allocator = "search";
    std::string human_first, robot_first;
    std::string human_pos, robot_pos;
    std::vector<std::string> done;
    AllocatorOptions options;  // --allocator-time-limit
};

/// The options that set the problem builder's and the allocator's parameters.
constexpr OptionName allocate_option_names[] = {
    {"done", "--done"},
    {"human first", "--human-first"},
    {"robot first", "--robot-first"},
    {"allocator time limit", "--allocator-time-limit"},
};

void run_allocate(const AllocateArgs& args) {
    AllocatorKind kind = AllocatorKind::search;
    as_usage(
        [&] {
            kind = parse_allocator_kind(args.allocator);
            validate(args.options);
        },
        allocate_option_names);
    const auto allocator = cli_allocator(kind, args.options);
    const Layout layout = load_layout(args.layout);
    // A task id given on the command line that the layout lacks is a usage error.
    const auto option_task = [&](const std::string& id, const char* option) {
        try {
            return require_task(layout, id, option);
        } catch (const InputError& e) {
            throw UsageError(e.what());
        }
    };

    LayoutState state;
    for (const std::string& id : args.done) state.done.push_back(option_task(id, "--done"));
    const std::string* first_arg[2] = {&args.human_first, &args.robot_first};
    const char* first_option[2] = {"--human-first", "--robot-first"};
    const std::string* pos_arg[2] = {&args.human_pos, &args.robot_pos};
    const char* pos_option[2] = {"--human-pos", "--robot-pos"};
    for (int a = 0; a < 2; ++a) {
        if (!first_arg[a]->empty())
            state.first[static_cast<std::size_t>(a)] = option_task(*first_arg[a], first_option[a]);
        if (!pos_arg[a]->empty()) state.position[static_cast<std::size_t>(a)] = parse_point(*pos_arg[a], pos_option[a]);
    }
    AllocationProblem problem;
    try {
        problem = make_problem(layout, state);
    } catch (const ProblemError& e) {  // the state the options describe cannot be planned from
        throw UsageError(in_option_terms(e, allocate_option_names));
    }
    const Plan plan = allocator->solve(problem);

    std::cout << plan_json(layout, plan, allocator->name()) << std::endl;
}

/// One line per file; throws when any failed, so that the exit code is 1.
void run_layout_check(const std::vector<std::string>& files) {
    std::size_t failed = 0;
    for (const std::string& file : files) {
        try {
            const Layout layout = load_layout(file);
            std::size_t joint = 0;
            for (const Task& t : layout.tasks) joint += is_joint(t) ? 1 : 0;
            std::cout << file << ": ok (" << layout.tasks.size() << " tasks: " << layout.tasks.size() - joint
                      << " single, " << joint << " joint)" << std::endl;
        } catch (const Error& e) {
            ++failed;
            std::cout << std::flush;
            std::cerr << e.what() << std::endl;  // already "FILE: what is wrong"
        }
    }
    if (failed > 0)
        throw InputError("layouts check: " + std::to_string(failed) + " of " + std::to_string(files.size()) +
                         (files.size() == 1 ? " file" : " files") + " failed");
}

}  // namespace

void register_allocate(CLI::App& app) {
    // CLI11 binds options to variables that must outlive this function and are
    // read by the callback: both own the arguments.
    auto args = std::make_shared<AllocateArgs>();
    CLI::App* allocate = app.add_subcommand(
        "allocate", "Optimal team task allocation for a layout (docs/model.md §5): prints the plan as one JSON object");
    allocate->add_option("LAYOUT", args->layout, "Layout file (JSON, docs/model.md §1)")->required();
    CLI::Option* allocator =
        allocate
            ->add_option("--allocator", args->allocator, "Allocator: search (exact, fast) or milp (GLPK, the paper's)")
            ->check(CLI::IsMember({"search", "milp"}))
            ->capture_default_str();
    deprecated_alias(*allocate, "--solver", allocator, args->allocator)->check(CLI::IsMember({"search", "milp"}));
    allocate->add_option("--human-first", args->human_first, "Task id forced to be the human's first task")
        ->type_name("ID");
    allocate->add_option("--robot-first", args->robot_first, "Task id forced to be the robot's first task")
        ->type_name("ID");
    allocate->add_option("--human-pos", args->human_pos, "Human position instead of the layout's start")
        ->type_name("X,Y");
    allocate->add_option("--robot-pos", args->robot_pos, "Robot position instead of the layout's start")
        ->type_name("X,Y");
    allocate
        ->add_option("--done", args->done,
                     "Tasks already done (ids, comma-separated or repeated): left out of the plan")
        ->delimiter(',')
        ->type_name("ID");
    CLI::Option* time_limit =
        allocate
            ->add_option("--allocator-time-limit", args->options.time_limit,
                         "Per solve [s], in (0, 86400]; when it runs out, the best plan found (status time_limit)")
            ->type_name("SECONDS")
            ->capture_default_str();
    deprecated_alias(*allocate, "--time-limit", time_limit, args->options.time_limit)->type_name("SECONDS");
    allocate->footer(
        "Status: optimal (proven lexicographically optimal, and the canonical plan among equally good ones);\n"
        "time_limit (the time limit ran out: the best valid plan found); infeasible (no plan satisfies the\n"
        "forced first tasks); heuristic (search only: too many tasks for the exact search, which was not\n"
        "tried: the plan of its greedy insertion and local search, valid but not proven optimal).");
    allocate->callback([args] { run_allocate(*args); });
}

void register_layout_check(CLI::App& app) {
    // `hrc layouts check` sits with generate, select and svg; `hrc layout
    // check` is its deprecated spelling (hidden from --help).
    auto files = std::make_shared<std::vector<std::string>>();
    CLI::App* layouts = app.get_subcommand("layouts");
    CLI::App* check = layouts->add_subcommand("check", "Validate layout files (docs/model.md §1): one line per file");
    check->add_option("LAYOUT", *files, "Layout files")->required();
    check->callback([files] { run_layout_check(*files); });

    auto old_files = std::make_shared<std::vector<std::string>>();
    CLI::App* layout = app.add_subcommand("layout", "deprecated: use hrc layouts check")->group("");
    layout->require_subcommand(1);
    CLI::App* old_check = layout->add_subcommand("check", "deprecated: use hrc layouts check");
    old_check->add_option("LAYOUT", *old_files, "Layout files")->required();
    old_check->callback([old_files] {
        std::cerr << "hrc: layout check is deprecated, use layouts check" << std::endl;
        run_layout_check(*old_files);
    });
}

}  // namespace hrc::cli
