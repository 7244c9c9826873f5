// Where the CLI finds the shipped paper stimuli when --layouts is not given.

#include "cli_support.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace hrc::cli {
namespace {

namespace fs = std::filesystem;

/// This process's executable (Linux: /proc/self/exe, symlinks resolved); empty when unknown.
fs::path own_executable() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe;
}

/// Is `path` inside `dir` (both absolute and normal)?
bool is_inside(const fs::path& path, const fs::path& dir) {
    const fs::path rel = path.lexically_relative(dir);
    return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

fs::path default_stimuli(std::string_view command) {
    const fs::path exe = own_executable();
    std::vector<fs::path> looked;
    std::error_code ec;
    // A binary in its build tree uses the source tree's stimuli. Only there: a
    // copy or an installed binary must find its own prefix's, not the sources'
    // (which may be gone, or be another version's).
    const fs::path build_dir = fs::weakly_canonical(fs::path(HRC_BUILD_DIR), ec);
    if (!exe.empty() && !ec && is_inside(exe.lexically_normal(), build_dir)) {
        const fs::path source = fs::path(HRC_DATA_DIR) / "layouts" / "paper";
        if (fs::is_directory(source, ec)) return source;
        looked.push_back(source);
    }
    // An installed hrc: <prefix>/bin/hrc, the stimuli in <prefix>/share/hrc/layouts/paper.
    if (!exe.empty()) {
        const fs::path installed =
            (exe.parent_path() / ".." / "share" / "hrc" / "layouts" / "paper").lexically_normal();
        if (fs::is_directory(installed, ec)) return installed;
        looked.push_back(installed);
    }
    std::string where;
    for (const auto& p : looked) where += (where.empty() ? "" : ", ") + p.string();
    if (where.empty()) where = "nowhere: the location of this hrc is unknown";
    throw InputError(std::string(command) + ": no --layouts given, and the shipped stimuli are not where this hrc " +
                     "looks for them (" + where + "); pass --layouts DIR, a folder of layout files");
}

}  // namespace hrc::cli
