#pragma once
// Pictures of layouts (docs/model.md §1) as standalone SVG text, for docs and for
// looking at stimuli: the domain, the two starts and the tasks with their ids.

#include "hrc/layout.hpp"

#include <string>

namespace hrc {

struct SvgOptions {
    double domain = 10.0;  ///< the square [0, domain]^2 drawn (grown to fit every point) [units]
    double scale = 32.0;   ///< pixels per unit
    std::string caption;   ///< a line under the picture (empty: the layout's name only)
};

/// The layout as an SVG document: y points up as in the layout's coordinates;
/// the human start is a blue circle "H", the robot start a grey square "R",
/// single tasks orange circles, joint tasks green diamonds, each with its id.
/// Throws ParameterError for a non-positive domain or scale.
std::string layout_svg(const Layout& layout, const SvgOptions& options = {});

}  // namespace hrc
