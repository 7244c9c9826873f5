#pragma once
// Layout files (docs/model.md §1.2): the JSON format of a layout and folders
// of layouts. Part of hrc::io (compiled; nlohmann_json is private to it).

#include "hrc/error.hpp"
#include "hrc/layout.hpp"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace hrc {

/// Parses and validates the JSON text of a layout; `source` names it in errors.
/// Unknown keys are errors. A missing "name" defaults to `default_name`.
Layout parse_layout(std::string_view json_text, std::string_view source = "layout",
                    std::string_view default_name = "layout");

/// Reads, parses and validates a layout file; the name defaults to the file stem.
Layout load_layout(const std::filesystem::path& path);

/// The layout as JSON text in the file format of docs/model.md §1.2 (round-trips).
std::string layout_to_json(const Layout& layout);

/// The layout as the replay page's and the study page's scripts read it, one
/// line: {"name", "human": [x, y], "robot": [x, y], "speed", "tasks": [{"id",
/// "joint", "pos": [x, y]}]}, without "name" when `with_name` is false (the
/// study page's layouts have none). Numbers in full; keys in this order,
/// which is also their sorted order apart from "name", so that a
/// nlohmann::json parsed from the text dumps the same. Text, not a JSON
/// value: nlohmann_json stays private to hrc::io.
std::string layout_page_json(const Layout& layout, bool with_name = true);

/// Every *.json layout in a directory, sorted by file name, except the
/// records `hrc layouts` writes beside them (selection.json, generation.json).
/// Throws InputError on an unreadable or invalid file or an empty directory.
std::vector<NamedLayout> load_layout_dir(const std::filesystem::path& dir);
bool is_layout_metadata(const std::filesystem::path& file);

}  // namespace hrc
