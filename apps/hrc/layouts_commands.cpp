// `hrc layouts generate`, `hrc layouts select` and `hrc layouts svg`: parse,
// call the library (hrc/stimuli.hpp, hrc/io/svg.hpp), write files, print.

#include "cli_support.hpp"
#include "commands.hpp"

#include "hrc/error.hpp"
#include "hrc/io/csv.hpp"
#include "hrc/experiment.hpp"
#include "hrc/io/text_file.hpp"
#include "hrc/layout.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/stimuli.hpp"
#include "hrc/io/stimuli_json.hpp"
#include "hrc/io/svg.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace hrc::cli {
namespace {

namespace fs = std::filesystem;

std::optional<std::string> read_text_if_exists(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return std::nullopt;
    return read_file_text(path, "file");
}

/// Creates `dir` if needed; without --force refuses one that already holds
/// files with `extension`, so that no stale output of an earlier run is
/// mixed in or replaced.
void prepare_output_dir(const fs::path& dir, const char* option, bool force, const char* extension = ".json") {
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw InputError(std::string(option) + " " + dir.string() + ": exists and is not a directory");
    fs::create_directories(dir, ec);
    if (ec) throw InputError(std::string(option) + " " + dir.string() + ": cannot create (" + ec.message() + ")");
    if (force) return;
    for (const auto& entry : fs::directory_iterator(dir, ec))
        if (entry.path().extension() == extension)
            throw InputError(std::string(option) + " " + dir.string() + ": already holds " +
                             entry.path().filename().string() +
                             "; choose an empty or new folder, or add --force to write into it anyway");
    if (ec) throw InputError(std::string(option) + " " + dir.string() + ": cannot list (" + ec.message() + ")");
}

std::string fixed(double x, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, x);
    return buf;
}

// ---------------------------------------------------------------------------
// hrc layouts generate

struct GenerateArgs {
    GenerationSettings settings;
    std::string out;
    bool force = false;
};

void generate(const GenerateArgs& a) {
    as_usage([&] { validate(a.settings); });
    const std::vector<Layout> layouts = generate_layouts(a.settings);  // all or nothing
    const fs::path dir = a.out;
    prepare_output_dir(dir, "--out", a.force);
    // force: prepare_output_dir has refused the folder already if need be.
    for (const Layout& l : layouts) write_text_file(dir / (l.name + ".json"), layout_to_json(l), true);
    write_text_file(dir / "generation.json", generation_record(a.settings), true);
    std::cout << "wrote " << layouts.size() << (layouts.size() == 1 ? " layout to " : " layouts to ") << dir.string() << " (seed " << a.settings.seed
              << "; settings in " << (dir / "generation.json").string() << ")" << std::endl;
}

// ---------------------------------------------------------------------------
// hrc layouts select

struct SelectArgs {
    std::string candidates;
    std::string out;
    SelectionSettings selection;
    int jobs = 0;
    bool progress = false;
    bool force = false;
};

void select(const SelectArgs& a) {
    as_usage([&] { validate(a.selection); });
    const fs::path in_dir = a.candidates, out_dir = a.out;
    const auto candidates = load_candidate_dir(in_dir);
    const std::optional<std::string> generation = read_text_if_exists(in_dir / "generation.json");
    std::error_code same;
    if (fs::exists(out_dir, same) && fs::equivalent(in_dir, out_dir, same))
        throw UsageError("--out " + out_dir.string() + " is the --candidates folder");
    prepare_output_dir(out_dir, "--out", a.force);
    const int jobs = a.jobs > 0 ? a.jobs : available_cpus();

    const bool show = a.progress || isatty(STDERR_FILENO);
    const auto start = std::chrono::steady_clock::now();
    auto progress = [&](std::size_t done, std::size_t total) {
        if (!show) return;
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "\rhrc layouts select: %zu/%zu candidates, %.0f s   ", done, total, secs);
        if (done == total) std::fprintf(stderr, "\n");
        std::fflush(stderr);
    };
    const DecisionTreeOptions options;  // docs/model.md §9.6: beta_choice 1.05, a 0.25, b 0.35, dt 0.05, ...
    const auto evaluations = evaluate_candidates(candidates, options, jobs, progress);
    const Selection selection = select_stimuli(evaluations, a.selection);

    for (const SelectedLayout& s : selection.selected) {
        const std::string file = evaluations[s.candidate].name + ".json";
        std::error_code ec;
        fs::copy_file(in_dir / file, out_dir / file, fs::copy_options::overwrite_existing, ec);
        if (ec) throw InputError((out_dir / file).string() + ": cannot copy (" + ec.message() + ")");
    }
    write_text_file(out_dir / "selection.json",
                    selection_record(evaluations, selection, a.selection, options, generation), true);

    for (const SelectedLayout& s : selection.selected) {
        const CandidateEvaluation& e = evaluations[s.candidate];
        std::cout << (s.high ? "high " : "low  ") << e.name << "  ratio " << fixed(*e.ratio, 3) << "  rank bayesian "
                  << fixed(e.bayesian.rank, 3) << " reactive " << fixed(e.reactive.rank, 3) << "  expected bayesian "
                  << fixed(e.bayesian.expected_time, 3) << " s reactive " << fixed(e.reactive.expected_time, 3)
                  << " s\n";
    }
    int kept_high = 0;
    for (const SelectedLayout& s : selection.selected) kept_high += s.high ? 1 : 0;
    const int kept_low = static_cast<int>(selection.selected.size()) - kept_high;
    std::cout << "kept " << kept_high << " of " << selection.high_available << " candidates with ratio > "
              << a.selection.high << " and " << kept_low << " of " << selection.low_available << " with ratio < "
              << a.selection.low << " (" << candidates.size() << " candidates); wrote "
              << (out_dir / "selection.json").string() << std::endl;
    if (selection.high_available < a.selection.keep_high)
        std::cerr << "hrc layouts select: warning: only " << selection.high_available << " candidates have ratio > "
                  << a.selection.high << " (--keep-high " << a.selection.keep_high << ")\n";
    if (selection.low_available < a.selection.keep_low)
        std::cerr << "hrc layouts select: warning: only " << selection.low_available << " candidates have ratio < "
                  << a.selection.low << " (--keep-low " << a.selection.keep_low << ")\n";
}

// ---------------------------------------------------------------------------
// hrc layouts svg

struct SvgArgs {
    std::vector<std::string> files;
    std::string out;
    SvgOptions options;
    bool force = false;
};

void svg(const SvgArgs& a) {
    std::vector<Layout> layouts;
    for (const std::string& f : a.files) layouts.push_back(load_layout(f));  // all valid before writing any
    const fs::path dir = a.out;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw InputError("--out " + dir.string() + ": cannot create (" + ec.message() + ")");
    std::vector<fs::path> paths;
    for (const std::string& f : a.files) {
        paths.push_back(dir / (fs::path(f).stem().string() + ".svg"));
        for (std::size_t j = 0; j + 1 < paths.size(); ++j)
            if (paths[j] == paths.back())
                throw UsageError(f + " and " + a.files[j] + " would both be drawn to " + paths.back().string());
        refuse_overwrite(paths.back(), a.force);  // none written unless all may be
    }
    for (std::size_t i = 0; i < layouts.size(); ++i) {
        write_text_file(paths[i], layout_svg(layouts[i], a.options), true);
        std::cout << paths[i].string() << "\n";
    }
}

}  // namespace

void register_layouts(CLI::App& app) {
    CLI::App* layouts =
        app.add_subcommand("layouts", "Generate candidate layouts, select the paper's stimuli, draw and check them");
    layouts->require_subcommand(1);

    auto gen = std::make_shared<GenerateArgs>();
    CLI::App* g = layouts->add_subcommand("generate", "Write COUNT random layouts (docs/model.md §9.1) and generation.json");
    g->add_option("--count", gen->settings.count, "number of layouts")
        ->required()
        ->check(integer_value)
        ->check(CLI::Range(1, 100000));
    g->add_option("--seed", gen->settings.seed, "seed, 0 .. 2^53-1; layout k draws from derive_seed({seed, k})")
        ->required()
        ->check(seed_value);
    g->add_option("--out", gen->out, "output folder (new or without *.json files)")->required();
    g->add_flag("--force", gen->force, "write into a folder that has *.json files (same names are replaced)");
    g->add_option("--tasks", gen->settings.task_counts, "task counts to draw from")
        ->delimiter(',')
        ->type_name("N,...")
        ->capture_default_str();
    g->add_option("--single", gen->settings.single_counts, "single-task counts to draw from")
        ->delimiter(',')
        ->type_name("N,...")
        ->capture_default_str();
    g->add_option("--size", gen->settings.size, "side of the square domain [units]")->capture_default_str();
    g->add_option("--min-separation", gen->settings.min_separation,
                  "minimum distance between any two tasks or starts [units]")
        ->capture_default_str();
    g->add_option("--prefix", gen->settings.prefix, "layout names: PREFIX-001, ...")->capture_default_str();
    g->callback([gen] { generate(*gen); });

    auto sel = std::make_shared<SelectArgs>();
    CLI::App* s = layouts->add_subcommand(
        "select",
        "Rank candidates by the bayesian/reactive rank ratio (docs/model.md §9); copy the kept ones and write "
        "selection.json");
    s->add_option("--candidates", sel->candidates, "folder of candidate layouts")->required();
    s->add_option("--out", sel->out, "output folder (new or without *.json files)")->required();
    s->add_flag("--force", sel->force, "write into a folder that has *.json files (same names are replaced)");
    s->add_option("--high", sel->selection.high, "keep layouts with ratio above this")->capture_default_str();
    s->add_option("--low", sel->selection.low, "keep layouts with ratio below this")->capture_default_str();
    s->add_option("--keep-high", sel->selection.keep_high, "at most this many above --high (the most extreme)")
        ->check(integer_value)
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    s->add_option("--keep-low", sel->selection.keep_low, "at most this many below --low (the most extreme)")
        ->check(integer_value)
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    s->add_option("--jobs", sel->jobs, "worker threads (default: the CPUs this process may use)")
        ->check(integer_value)
        ->check(CLI::Range(1, 4096));
    s->add_flag("--progress", sel->progress, "show progress on stderr even when it is not a terminal");
    s->callback([sel] { select(*sel); });

    auto pic = std::make_shared<SvgArgs>();
    CLI::App* v = layouts->add_subcommand("svg", "Draw layouts as SVG: OUT/<file stem>.svg per layout");
    v->add_option("LAYOUT", pic->files, "layout files (JSON)")->required();
    v->add_option("--out", pic->out, "output folder")->required();
    v->add_flag("--force", pic->force, "replace existing .svg files");
    v->add_option("--scale", pic->options.scale, "pixels per unit")
        ->check(CLI::Range(1.0, 1000.0))
        ->capture_default_str();
    v->add_option("--domain", pic->options.domain, "draw at least [0, D]^2 [units]")
        ->check(CLI::Range(0.001, 1e6))
        ->capture_default_str();
    v->callback([pic] { svg(*pic); });
}

}  // namespace hrc::cli
