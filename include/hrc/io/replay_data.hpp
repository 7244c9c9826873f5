#pragma once
// What `hrc replay`'s page script reads (docs/trace.md, "hrc replay"): the
// layout and, for each trace, its settings, its result and its records as
// columns of numbers. Part of hrc::io (nlohmann_json is private to it).

#include "hrc/io/trace.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace hrc {

/// One JSON object (text) for the page: {"generator", "format", "layout",
/// "traces": [...]}, the traces in the given order, each named by its file
/// name `files[i]`. The layout is the first trace's (the page draws one).
std::string replay_page_data(const std::vector<Trace>& traces, const std::vector<std::string>& files,
                             std::string_view generator);

}  // namespace hrc
