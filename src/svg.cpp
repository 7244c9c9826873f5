// Layouts as SVG (docs/layouts.md pictures).

#include "hrc/svg.hpp"
#include "hrc/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace hrc {
namespace {

std::string fmt(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", std::abs(x) < 0.005 ? 0.0 : x);
    return buf;
}

std::string escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

}  // namespace

std::string layout_svg(const Layout& layout, const SvgOptions& options) {
    if (!(std::isfinite(options.domain) && options.domain > 0))
        throw ParameterError("svg: domain " + fmt(options.domain) + " must be > 0");
    if (!(std::isfinite(options.scale) && options.scale > 0))
        throw ParameterError("svg: scale " + fmt(options.scale) + " must be > 0");
    // The drawn square: [lo, hi]^2 with every point inside.
    double lo = 0, hi = options.domain;
    auto fit = [&](const Vec2& p) {
        lo = std::min({lo, p.x(), p.y()});
        hi = std::max({hi, p.x(), p.y()});
    };
    fit(layout.human);
    fit(layout.robot);
    for (const Task& t : layout.tasks) fit(t.pos);
    const double s = options.scale;
    const double margin = 24, caption_h = 28;
    const double side = (hi - lo) * s;
    const double width = side + 2 * margin, height = side + 2 * margin + caption_h;
    auto X = [&](double x) { return fmt(margin + (x - lo) * s); };
    auto Y = [&](double y) { return fmt(margin + (hi - y) * s); };

    std::string out;
    out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fmt(width) + "\" height=\"" + fmt(height) +
           "\" viewBox=\"0 0 " + fmt(width) + " " + fmt(height) + "\" font-family=\"sans-serif\">\n";
    out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    // Grid every unit (every 10^k units for large domains), then the border.
    double step = 1;
    while ((hi - lo) / step > 20) step *= 10;
    out += "<g stroke=\"#e4e4e4\" stroke-width=\"1\">\n";
    for (double g = std::ceil(lo / step) * step; g <= hi + 1e-9; g += step) {
        out += "<line x1=\"" + X(g) + "\" y1=\"" + Y(lo) + "\" x2=\"" + X(g) + "\" y2=\"" + Y(hi) + "\"/>\n";
        out += "<line x1=\"" + X(lo) + "\" y1=\"" + Y(g) + "\" x2=\"" + X(hi) + "\" y2=\"" + Y(g) + "\"/>\n";
    }
    out += "</g>\n";
    out += "<rect x=\"" + X(lo) + "\" y=\"" + Y(hi) + "\" width=\"" + fmt(side) + "\" height=\"" + fmt(side) +
           "\" fill=\"none\" stroke=\"#888\" stroke-width=\"1.5\"/>\n";

    const double r = 0.28 * s;  // marker radius [px]
    auto label = [&](const Vec2& p, const std::string& text, const char* color) {
        out += "<text x=\"" + fmt(margin + (p.x() - lo) * s + r + 3) + "\" y=\"" +
               fmt(margin + (hi - p.y()) * s - r + 2) + "\" font-size=\"13\" fill=\"" + color + "\">" + escape(text) +
               "</text>\n";
    };
    for (const Task& t : layout.tasks) {
        const std::string cx = X(t.pos.x()), cy = Y(t.pos.y());
        if (is_joint(t)) {
            const double x = margin + (t.pos.x() - lo) * s, y = margin + (hi - t.pos.y()) * s, d = r * 1.25;
            out += "<polygon points=\"" + fmt(x) + "," + fmt(y - d) + " " + fmt(x + d) + "," + fmt(y) + " " + fmt(x) +
                   "," + fmt(y + d) + " " + fmt(x - d) + "," + fmt(y) +
                   "\" fill=\"#4caf50\" stroke=\"#1b5e20\" stroke-width=\"1.5\"/>\n";
        } else {
            out += "<circle cx=\"" + cx + "\" cy=\"" + cy + "\" r=\"" + fmt(r) +
                   "\" fill=\"#ff9800\" stroke=\"#e65100\" stroke-width=\"1.5\"/>\n";
        }
        label(t.pos, t.id, "#333");
    }
    out += "<circle cx=\"" + X(layout.human.x()) + "\" cy=\"" + Y(layout.human.y()) + "\" r=\"" + fmt(r) +
           "\" fill=\"#1e88e5\"/>\n";
    out += "<text x=\"" + X(layout.human.x()) + "\" y=\"" + fmt(margin + (hi - layout.human.y()) * s + 4.5) +
           "\" font-size=\"12\" font-weight=\"bold\" fill=\"white\" text-anchor=\"middle\">H</text>\n";
    const double x = margin + (layout.robot.x() - lo) * s, y = margin + (hi - layout.robot.y()) * s;
    out += "<rect x=\"" + fmt(x - r) + "\" y=\"" + fmt(y - r) + "\" width=\"" + fmt(2 * r) + "\" height=\"" +
           fmt(2 * r) + "\" fill=\"#616161\"/>\n";
    out += "<text x=\"" + fmt(x) + "\" y=\"" + fmt(y + 4.5) +
           "\" font-size=\"12\" font-weight=\"bold\" fill=\"white\" text-anchor=\"middle\">R</text>\n";
    const std::string caption = options.caption.empty() ? layout.name : options.caption;
    out += "<text x=\"" + fmt(width / 2) + "\" y=\"" + fmt(height - 10) +
           "\" font-size=\"14\" fill=\"#222\" text-anchor=\"middle\">" + escape(caption) + "</text>\n";
    out += "</svg>\n";
    return out;
}

}  // namespace hrc
