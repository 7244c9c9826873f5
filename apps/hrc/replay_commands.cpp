// `hrc replay`: a trial trace (docs/trace.md) as a self-contained HTML page
// that animates it, or as one static SVG picture.

#include "cli_support.hpp"
#include "commands.hpp"

#include "hrc/error.hpp"
#include "hrc/io/text_file.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/io/svg.hpp"
#include "hrc/io/replay_data.hpp"
#include "hrc/io/trace.hpp"

#include "replay_assets.hpp"  // generated from apps/hrc/replay/ (CMakeLists.txt)

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hrc::cli {
namespace {

namespace fs = std::filesystem;

/// The template with each marker replaced, markers found in the template
/// itself (never in a value put in: a layout may be named anything).
std::string fill_template(std::string_view text, std::vector<std::pair<std::string, std::string>> parts) {
    std::vector<std::pair<std::size_t, std::size_t>> at;  // position in `text`, index in `parts`
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const auto pos = text.find(parts[i].first);
        if (pos == std::string_view::npos)
            throw Error("replay page template: no " + parts[i].first + " (a build problem)");
        at.emplace_back(pos, i);
    }
    std::sort(at.begin(), at.end());
    std::string out;
    std::size_t from = 0;
    for (const auto& [pos, i] : at) {
        out.append(text.substr(from, pos - from));
        out += parts[i].second;
        from = pos + parts[i].first.size();
    }
    out.append(text.substr(from));
    return out;
}

std::string replay_page(const std::vector<Trace>& traces, const std::vector<std::string>& files) {
    const std::string json = replay_page_data(traces, files, std::string("hrc ") + HRC_VERSION);
    // Inside <script>: no "</script>" or "<!--" can appear once '<' is escaped.
    std::string safe;
    safe.reserve(json.size());
    for (char c : json) safe += c == '<' ? std::string("\\u003c") : std::string(1, c);

    std::string title = "hrc replay: " + traces.front().layout.name;
    for (const Trace& t : traces) title += std::string(" · ") + std::string(to_string(t.settings.robot));
    return fill_template(replay_assets::html, {{"@HRC_TITLE@", xml_escape(title)},
                                               {"/*@HRC_CSS@*/", replay_assets::css},
                                               {"@HRC_DATA@", safe},
                                               {"/*@HRC_JS@*/", replay_assets::js}});
}

struct ReplayArgs {
    std::vector<std::string> traces;
    std::string out;
    std::string svg;
    bool force = false;
    SvgOptions svg_options;
};

void replay(const ReplayArgs& a) {
    // Usage errors (exit 2), as CLI11 reports its own.
    if (a.out.empty() && a.svg.empty())
        throw CLI::ValidationError("replay: give --out PAGE.html, --svg PICTURE.svg or both");
    if (!a.svg.empty() && a.traces.size() != 1)
        throw CLI::ValidationError("replay --svg: draws one trial; give one trace");
    if (!a.out.empty() && a.out == a.svg) throw UsageError("replay: --out and --svg name the same file " + a.out);
    for (const std::string* f : {&a.out, &a.svg}) {
        if (f->empty()) continue;
        for (const std::string& t : a.traces)
            if (fs::exists(*f) && fs::exists(t) && fs::equivalent(*f, t))
                throw UsageError("replay: " + *f + " is the trace being drawn; choose another output file");
        refuse_overwrite(*f, a.force);  // none written unless all may be
    }
    std::vector<Trace> traces;
    for (const std::string& f : a.traces) traces.push_back(load_trace(f));
    if (traces.size() == 2) {
        const Trace &x = traces[0], &y = traces[1];
        if (layout_to_json(x.layout) != layout_to_json(y.layout))
            throw InputError(a.traces[1] + ": its layout differs from " + a.traces[0] +
                             "'s; side by side needs two trials of the same layout");
        if (x.settings.seed != y.settings.seed)
            std::cerr << "hrc replay: warning: " << a.traces[0] << " has seed " << x.settings.seed << " and "
                      << a.traces[1] << " seed " << y.settings.seed << ": the two humans make different choices\n";
    }
    if (!a.svg.empty()) {
        write_text_file(a.svg, trial_svg(traces.front(), a.svg_options), /*force=*/true);  // refused above if need be
    }
    if (!a.out.empty()) {
        std::vector<std::string> names;
        for (const std::string& f : a.traces) names.push_back(fs::path(f).filename().string());
        write_text_file(a.out, replay_page(traces, names), /*force=*/true);
    }
}

}  // namespace

void register_replay(CLI::App& app) {
    auto args = std::make_shared<ReplayArgs>();
    CLI::App* r = app.add_subcommand(
        "replay", "Draw a trial from its trace (hrc simulate --trace): an animated HTML page, or a static SVG");
    r->add_option("TRACE", args->traces, "one trace, or two of the same layout to show side by side")
        ->required()
        ->expected(1, 2);
    r->add_option("--out", args->out, "write the page here (one self-contained HTML file)");
    r->add_option("--svg", args->svg, "write the whole trial as one SVG picture here (one trace)");
    r->add_flag("--force", args->force, "replace an existing --out or --svg file");
    r->add_option("--scale", args->svg_options.scale, "--svg: pixels per unit")
        ->check(CLI::Range(1.0, 1000.0))
        ->capture_default_str();
    r->callback([args] { replay(*args); });
}

}  // namespace hrc::cli
