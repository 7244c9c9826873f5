#pragma once
// Pictures of layouts (docs/model.md §1) and of whole trials (docs/trace.md)
// as standalone SVG text, for docs, papers and for looking at stimuli.

#include "hrc/error.hpp"
#include "hrc/layout.hpp"
#include "hrc/io/trace.hpp"

#include <string>
#include <string_view>

namespace hrc {

struct SvgOptions {
    double domain = 10.0;  ///< the square [0, domain]^2 drawn (grown to whole units to fit every point) [units]
    double scale = 32.0;   ///< pixels per unit
    std::string caption;   ///< the title above the picture (empty: the layout's name; for a trial, its summary)
};

/// The layout as an SVG document: a title, y pointing up as in the layout's
/// coordinates with ticks on the bottom and left edges, the human start a
/// blue circle "H", the robot start a grey square "R", single tasks orange
/// circles, joint tasks green diamonds, each with its id placed where it
/// overlaps no marker and no other label when there is room, and a legend
/// under the plot. Throws ParameterError for a non-positive domain or scale.
std::string layout_svg(const Layout& layout, const SvgOptions& options = {});

/// The whole trial in one picture: the layout, the human's path (blue) and
/// the robot's (purple, dashed), the human's picks numbered on its path, and
/// at each task the order of its completion, who completed it and when.
std::string trial_svg(const Trace& trace, const SvgOptions& options = {});

/// Text made safe inside XML or HTML text and attribute values (& < > ").
std::string xml_escape(std::string_view text);

}  // namespace hrc
