#pragma once
// A layout as a JSON document, both ways, for the files that hold one inside
// their own (a trace's header): the object itself, not its text parsed
// again. Private to src/ (nlohmann_json is not part of hrc's public
// interface); layout_json.cpp's parse_layout and layout_to_json are these
// with the text around them.

#include "hrc/layout.hpp"

#include <nlohmann/json.hpp>

#include <string_view>

namespace hrc::detail {

/// The layout file's object (docs/model.md §1.2), in the file's key order.
nlohmann::ordered_json layout_document(const Layout& layout);

/// The layout as a page's script reads it (layout_page_json's object).
nlohmann::ordered_json layout_page_document(const Layout& layout, bool with_name);

/// The layout `doc` describes, checked as parse_layout checks a file's
/// (InputError "SOURCE: what is wrong").
Layout layout_from_document(const nlohmann::json& doc, std::string_view source, std::string_view default_name = "");

}  // namespace hrc::detail
