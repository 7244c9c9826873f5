// Layouts and trials as SVG (docs/layouts.md, docs/trace.md pictures).

#include "hrc/io/svg.hpp"
#include "hrc/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace hrc {
namespace {

std::string fmt(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", std::abs(x) < 0.005 ? 0.0 : x);
    return buf;
}


constexpr double font_label = 13, font_tick = 11, font_title = 15, font_legend = 12;
// Width of a sans-serif string [px]: about 0.6 em a character (digits and
// lower case are narrower, so this errs on the side of more room).
double text_width(const std::string& s, double font) { return 0.6 * font * static_cast<double>(s.size()); }

struct Box {
    double x0, y0, x1, y1;  // [px], y down
    double overlap(const Box& o) const {
        const double w = std::min(x1, o.x1) - std::max(x0, o.x0), h = std::min(y1, o.y1) - std::max(y0, o.y0);
        return w > 0 && h > 0 ? w * h : 0.0;
    }
};

/// The picture's coordinate frame: the square [lo, hi]^2 with every point of
/// the layout inside, y up, `scale` px per unit, and the margins around it.
struct Frame {
    double lo = 0, hi = 10, s = 32;
    double left = 36, top = 34, right = 18, bottom = 26;
    double x(double u) const { return left + (u - lo) * s; }
    double y(double v) const { return top + (hi - v) * s; }
    double side() const { return (hi - lo) * s; }
    double width() const { return left + side() + right; }
    double plot_bottom() const { return top + side(); }
};

Frame make_frame(const Layout& layout, const SvgOptions& options, const std::vector<Vec2>& extra = {}) {
    if (!(std::isfinite(options.domain) && options.domain > 0))
        throw ParameterError("svg: domain " + fmt(options.domain) + " must be > 0");
    if (!(std::isfinite(options.scale) && options.scale > 0))
        throw ParameterError("svg: scale " + fmt(options.scale) + " must be > 0");
    Frame f;
    f.s = options.scale;
    f.lo = 0, f.hi = options.domain;
    auto fit = [&](const Vec2& p) {
        f.lo = std::min({f.lo, p.x(), p.y()});
        f.hi = std::max({f.hi, p.x(), p.y()});
    };
    fit(layout.human);
    fit(layout.robot);
    for (const Task& t : layout.tasks) fit(t.pos);
    for (const Vec2& p : extra) fit(p);
    // Whole units, so that the ticks fall on the border.
    f.lo = std::floor(f.lo), f.hi = std::ceil(f.hi);
    return f;
}

double grid_step(const Frame& f) {
    double step = 1;
    while ((f.hi - f.lo) / step > 20) step *= 10;
    return step;
}

/// The grid every unit (every 10^k units on large domains), the border and
/// the tick labels along the bottom and left edges.
void draw_axes(std::string& out, const Frame& f) {
    const double step = grid_step(f);
    const int every = (f.hi - f.lo) / step * f.s > 0 && step * f.s < 22 ? 2 : 1;  // thin out cramped ticks
    out += "<g stroke=\"#e6e6e6\" stroke-width=\"1\">\n";
    for (double g = std::ceil(f.lo / step) * step; g <= f.hi + 1e-9; g += step) {
        out += "<line x1=\"" + fmt(f.x(g)) + "\" y1=\"" + fmt(f.y(f.lo)) + "\" x2=\"" + fmt(f.x(g)) + "\" y2=\"" +
               fmt(f.y(f.hi)) + "\"/>\n";
        out += "<line x1=\"" + fmt(f.x(f.lo)) + "\" y1=\"" + fmt(f.y(g)) + "\" x2=\"" + fmt(f.x(f.hi)) + "\" y2=\"" +
               fmt(f.y(g)) + "\"/>\n";
    }
    out += "</g>\n";
    out += "<rect x=\"" + fmt(f.x(f.lo)) + "\" y=\"" + fmt(f.y(f.hi)) + "\" width=\"" + fmt(f.side()) + "\" height=\"" +
           fmt(f.side()) + "\" fill=\"none\" stroke=\"#888\" stroke-width=\"1.5\"/>\n";
    out += "<g font-size=\"" + fmt(font_tick) + "\" fill=\"#666\">\n";
    long k = 0;
    for (double g = std::ceil(f.lo / step) * step; g <= f.hi + 1e-9; g += step, ++k) {
        if (k % every != 0) continue;
        char label[32];
        std::snprintf(label, sizeof label, "%g", std::abs(g) < 1e-9 ? 0.0 : g);
        out += "<line x1=\"" + fmt(f.x(g)) + "\" y1=\"" + fmt(f.plot_bottom()) + "\" x2=\"" + fmt(f.x(g)) + "\" y2=\"" +
               fmt(f.plot_bottom() + 4) + "\" stroke=\"#888\"/>\n";
        out += "<text x=\"" + fmt(f.x(g)) + "\" y=\"" + fmt(f.plot_bottom() + 15) + "\" text-anchor=\"middle\">" +
               label + "</text>\n";
        out += "<line x1=\"" + fmt(f.left - 4) + "\" y1=\"" + fmt(f.y(g)) + "\" x2=\"" + fmt(f.left) + "\" y2=\"" +
               fmt(f.y(g)) + "\" stroke=\"#888\"/>\n";
        out += "<text x=\"" + fmt(f.left - 7) + "\" y=\"" + fmt(f.y(g) + 4) + "\" text-anchor=\"end\">" + label +
               "</text>\n";
    }
    out += "</g>\n";
}

void draw_task(std::string& out, double x, double y, double r, bool joint, const char* fill, const char* stroke) {
    if (joint) {
        const double d = r * 1.25;
        out += "<polygon points=\"" + fmt(x) + "," + fmt(y - d) + " " + fmt(x + d) + "," + fmt(y) + " " + fmt(x) + "," +
               fmt(y + d) + " " + fmt(x - d) + "," + fmt(y) + "\" fill=\"" + fill + "\" stroke=\"" + stroke +
               "\" stroke-width=\"1.5\"/>\n";
    } else {
        out += "<circle cx=\"" + fmt(x) + "\" cy=\"" + fmt(y) + "\" r=\"" + fmt(r) + "\" fill=\"" + fill +
               "\" stroke=\"" + stroke + "\" stroke-width=\"1.5\"/>\n";
    }
}

void draw_human(std::string& out, double x, double y, double r, const char* fill = "#1e88e5") {
    out += "<circle cx=\"" + fmt(x) + "\" cy=\"" + fmt(y) + "\" r=\"" + fmt(r) + "\" fill=\"" + fill + "\"/>\n";
    out += "<text x=\"" + fmt(x) + "\" y=\"" + fmt(y + 4.5) +
           "\" font-size=\"12\" font-weight=\"bold\" fill=\"white\" text-anchor=\"middle\">H</text>\n";
}

void draw_robot(std::string& out, double x, double y, double r, const char* fill = "#616161") {
    out += "<rect x=\"" + fmt(x - r) + "\" y=\"" + fmt(y - r) + "\" width=\"" + fmt(2 * r) + "\" height=\"" +
           fmt(2 * r) + "\" fill=\"" + fill + "\"/>\n";
    out += "<text x=\"" + fmt(x) + "\" y=\"" + fmt(y + 4.5) +
           "\" font-size=\"12\" font-weight=\"bold\" fill=\"white\" text-anchor=\"middle\">R</text>\n";
}

/// A label of one or more lines to put beside a marker at (x, y) of radius r.
struct Label {
    double x = 0, y = 0, r = 0;
    std::vector<std::string> lines;
    std::vector<const char*> colors;  // per line
    // Placed:
    double tx = 0, ty = 0;  // the first line's baseline start
    const char* anchor = "start";
};

/// Greedy placement: each label takes the spot around its marker, of eight
/// next to it (right first, then above, below, left and the corners) and
/// eight further out, that overlaps the least: markers and labels placed
/// before count fully, `soft` boxes (samples of the drawn paths) 0.8,
/// leaving the picture four times; a spot further out costs a little more,
/// so a free spot next to the marker wins.
void place_labels(std::vector<Label>& labels, std::vector<Box> obstacles, const Box& bounds, double font,
                  const std::vector<Box>& soft = {}) {
    const double lh = font * 1.15;
    for (Label& l : labels) {
        double w = 0;
        for (const auto& s : l.lines) w = std::max(w, text_width(s, font));
        const double h = lh * static_cast<double>(l.lines.size());
        double best = -1;
        Box chosen{};
        for (const double ring : {1.0, 1.9}) {
            const double g = (l.r + 3) * ring;  // gap from the marker's centre
            const double d = (l.r + 1) * ring;  // ... at the corners: clear of the marker's box
            const std::pair<double, double> spots[] = {
                {l.x + g, l.y - h / 2}, {l.x + d, l.y - d - h},     {l.x - w / 2, l.y - g - h}, {l.x - w / 2, l.y + g},
                {l.x + d, l.y + d},     {l.x - g - w, l.y - h / 2}, {l.x - d - w, l.y - d - h}, {l.x - d - w, l.y + d},
            };
            for (const auto& [x0, y0] : spots) {
                const Box b{x0, y0, x0 + w, y0 + h};
                double cost = ring > 1 ? 0.05 * w * h : 0.0;
                for (const Box& o : obstacles) cost += b.overlap(o);
                for (const Box& o : soft) cost += 0.8 * b.overlap(o);
                if (b.x0 < bounds.x0 || b.x1 > bounds.x1 || b.y0 < bounds.y0 || b.y1 > bounds.y1) cost += 4 * w * h;
                if (best < 0 || cost < best) best = cost, chosen = b;
            }
            if (best == 0) break;
        }
        l.tx = chosen.x0;
        l.ty = chosen.y0 + font * 0.95;
        obstacles.push_back(chosen);
    }
}

void draw_labels(std::string& out, const std::vector<Label>& labels, double font) {
    for (const Label& l : labels)
        for (std::size_t i = 0; i < l.lines.size(); ++i)
            out += "<text x=\"" + fmt(l.tx) + "\" y=\"" + fmt(l.ty + static_cast<double>(i) * font * 1.15) +
                   "\" font-size=\"" + fmt(i == 0 ? font : font - 1) + "\" fill=\"" + l.colors[i] + "\">" +
                   xml_escape(l.lines[i]) + "</text>\n";
}

/// Legend entries laid out in rows under the plot; returns the height used.
struct LegendItem {
    std::string icon;  // SVG drawn with its centre at (0, 0)
    std::string text;
};
double draw_legend(std::string& out, const std::vector<LegendItem>& items, double x0, double y0, double width) {
    double x = x0, y = y0 + 10;
    for (const LegendItem& it : items) {
        const double w = 22 + 0.92 * text_width(it.text, font_legend) + 14;  // legend text is mostly lower case
        if (x > x0 && x + w > x0 + width) x = x0, y += 20;
        out += "<g transform=\"translate(" + fmt(x + 8) + "," + fmt(y) + ")\">" + it.icon + "</g>\n";
        out += "<text x=\"" + fmt(x + 22) + "\" y=\"" + fmt(y + 4) + "\" font-size=\"" + fmt(font_legend) +
               "\" fill=\"#333\">" + xml_escape(it.text) + "</text>\n";
        x += w;
    }
    return y + 12 - y0;
}

std::string svg_open(double width, double height) {
    return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fmt(width) + "\" height=\"" + fmt(height) +
           "\" viewBox=\"0 0 " + fmt(width) + " " + fmt(height) + "\" font-family=\"sans-serif\">\n" +
           "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

/// The title above the plot, and an optional second line in smaller type
/// (the frame's top margin must hold both: Frame::top).
void draw_title(std::string& out, const Frame& f, const std::string& title, const std::string& subtitle = {}) {
    const double y = f.top - 12 - (subtitle.empty() ? 0 : 16);
    out += "<text x=\"" + fmt(f.left) + "\" y=\"" + fmt(y) + "\" font-size=\"" + fmt(font_title) +
           "\" font-weight=\"bold\" fill=\"#222\">" + xml_escape(title) + "</text>\n";
    if (!subtitle.empty())
        out += "<text x=\"" + fmt(f.left) + "\" y=\"" + fmt(y + 17) + "\" font-size=\"" + fmt(font_legend) +
               "\" fill=\"#555\">" + xml_escape(subtitle) + "</text>\n";
}

const std::vector<LegendItem>& layout_legend() {
    static const std::vector<LegendItem> items = {
        {"<circle r=\"7\" fill=\"#1e88e5\"/>", "human start"},
        {"<rect x=\"-7\" y=\"-7\" width=\"14\" height=\"14\" fill=\"#616161\"/>", "robot start"},
        {"<circle r=\"6\" fill=\"#ff9800\" stroke=\"#e65100\" stroke-width=\"1.5\"/>", "single task (one agent)"},
        {"<polygon points=\"0,-7 7,0 0,7 -7,0\" fill=\"#4caf50\" stroke=\"#1b5e20\" stroke-width=\"1.5\"/>",
         "joint task (both agents)"},
    };
    return items;
}

/// Boxes of every marker (tasks and starts), for the label placement.
std::vector<Box> marker_boxes(const Layout& layout, const Frame& f, double r) {
    std::vector<Box> boxes;
    auto add = [&](const Vec2& p, double rr) {
        boxes.push_back({f.x(p.x()) - rr, f.y(p.y()) - rr, f.x(p.x()) + rr, f.y(p.y()) + rr});
    };
    for (const Task& t : layout.tasks) add(t.pos, is_joint(t) ? r * 1.25 : r);
    add(layout.human, r);
    add(layout.robot, r);
    return boxes;
}

}  // namespace

std::string layout_svg(const Layout& layout, const SvgOptions& options) {
    Frame f = make_frame(layout, options);
    const double r = 0.28 * f.s;  // marker radius [px]
    const std::vector<LegendItem>& legend = layout_legend();
    // The legend's height, measured by drawing it once.
    std::string scratch;
    const double legend_h = draw_legend(scratch, legend, f.left, 0, f.side());
    const double height = f.plot_bottom() + f.bottom + legend_h + 6;

    std::string out = svg_open(f.width(), height);
    draw_title(out, f, options.caption.empty() ? layout.name : options.caption);
    draw_axes(out, f);
    for (const Task& t : layout.tasks)
        draw_task(out, f.x(t.pos.x()), f.y(t.pos.y()), r, is_joint(t), is_joint(t) ? "#4caf50" : "#ff9800",
                  is_joint(t) ? "#1b5e20" : "#e65100");
    draw_human(out, f.x(layout.human.x()), f.y(layout.human.y()), r);
    draw_robot(out, f.x(layout.robot.x()), f.y(layout.robot.y()), r);
    std::vector<Label> labels;
    for (const Task& t : layout.tasks) labels.push_back({f.x(t.pos.x()), f.y(t.pos.y()), r, {t.id}, {"#333"}});
    place_labels(labels, marker_boxes(layout, f, r), {f.left, f.top, f.left + f.side(), f.plot_bottom()}, font_label);
    draw_labels(out, labels, font_label);
    draw_legend(out, legend, f.left, f.plot_bottom() + f.bottom, f.side());
    out += "</svg>\n";
    return out;
}

std::string trial_svg(const Trace& trace, const SvgOptions& options) {
    const Layout& layout = trace.layout;
    // Both agents' paths: every position the trace records, in record order.
    std::vector<std::pair<int, std::pair<Vec2, Vec2>>> keys;  // line, (human, robot)
    for (const TraceStep& s : trace.steps) keys.push_back({s.line, {s.human, s.robot}});
    for (const TraceEvent& e : trace.events) keys.push_back({e.line, {e.human, e.robot}});
    std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Vec2> points;
    for (const auto& k : keys) points.push_back(k.second.first), points.push_back(k.second.second);
    Frame f = make_frame(layout, options, points);
    const bool subtitle = options.caption.empty();
    if (subtitle) f.top += 16;
    const double r = 0.28 * f.s;

    std::vector<LegendItem> legend = layout_legend();
    legend.insert(
        legend.begin() + 2,
        {{"<line x1=\"-9\" y1=\"0\" x2=\"9\" y2=\"0\" stroke=\"#1e88e5\" stroke-width=\"2.5\"/>", "human path"},
         {"<line x1=\"-9\" y1=\"0\" x2=\"9\" y2=\"0\" stroke=\"#7b1fa2\" stroke-width=\"2.5\" "
          "stroke-dasharray=\"5 3\"/>",
          "robot path"},
         {"<circle r=\"7\" fill=\"white\" stroke=\"#1e88e5\" stroke-width=\"1.5\"/><text y=\"3.5\" "
          "font-size=\"9\" text-anchor=\"middle\" fill=\"#1e88e5\">k</text>",
          "the human's k-th pick, on its path"}});
    legend.push_back({"<text y=\"4\" font-size=\"11\" text-anchor=\"middle\" fill=\"#333\">#k</text>",
                      "k-th completion: by whom, when [s]"});
    std::string scratch;
    const double legend_h = draw_legend(scratch, legend, f.left, 0, f.side());
    const double height = f.plot_bottom() + f.bottom + legend_h + 6;

    std::string out = svg_open(f.width(), height);
    if (subtitle)
        draw_title(out, f, layout.name,
                   std::string(to_string(trace.settings.robot)) + " robot, seed " + std::to_string(trace.settings.seed) + ", " +
                       fmt(trace.result.completion_time) + " s");
    else
        draw_title(out, f, options.caption);
    draw_axes(out, f);

    auto polyline = [&](bool human, const char* color, const char* dash) {
        out += "<polyline fill=\"none\" stroke=\"" + std::string(color) +
               "\" stroke-width=\"2.5\" stroke-opacity=\"0.85\"" + " stroke-linejoin=\"round\"" +
               (dash ? std::string(" stroke-dasharray=\"") + dash + "\"" : "") + " points=\"";
        Vec2 last(std::nan(""), std::nan(""));
        for (const auto& k : keys) {
            const Vec2 p = human ? k.second.first : k.second.second;
            if (p == last) continue;
            out += fmt(f.x(p.x())) + "," + fmt(f.y(p.y())) + " ";
            last = p;
        }
        out += "\"/>\n";
    };
    // Tasks under the paths, agents' starts on top.
    for (const Task& t : layout.tasks)
        draw_task(out, f.x(t.pos.x()), f.y(t.pos.y()), r, is_joint(t), is_joint(t) ? "#4caf50" : "#ff9800",
                  is_joint(t) ? "#1b5e20" : "#e65100");
    polyline(false, "#7b1fa2", "7 4");
    polyline(true, "#1e88e5", nullptr);
    draw_human(out, f.x(layout.human.x()), f.y(layout.human.y()), r);
    draw_robot(out, f.x(layout.robot.x()), f.y(layout.robot.y()), r);

    // The human's picks: numbered where its path leaves the pick point,
    // 0.6 units along (so a pick made on a task does not hide the task).
    std::vector<Box> obstacles = marker_boxes(layout, f, r);
    std::vector<std::pair<double, Vec2>> timeline;  // time, human position (record order)
    {
        std::vector<std::pair<int, std::pair<double, Vec2>>> tl;
        for (const TraceStep& s : trace.steps) tl.push_back({s.line, {s.t, s.human}});
        for (const TraceEvent& e : trace.events) tl.push_back({e.line, {e.t, e.human}});
        std::sort(tl.begin(), tl.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        for (const auto& x : tl) timeline.push_back(x.second);
    }
    auto position_after = [&](double t0, const Vec2& from, double distance) {
        // The first recorded point at least `distance` from `from` after t0, interpolated.
        Vec2 prev = from;
        for (const auto& [t, p] : timeline) {
            if (t < t0) continue;
            const double d = (p - from).norm();
            if (d >= distance) {
                const double dp = (prev - from).norm();
                const double u = d > dp ? (distance - dp) / (d - dp) : 1.0;
                return Vec2(prev + u * (p - prev));
            }
            prev = p;
        }
        return prev;
    };
    int pick = 0;
    const double badge = 8.5;
    for (const TraceEvent& e : trace.events) {
        if (e.kind != TraceEventKind::human_target) continue;
        ++pick;
        const Vec2 p = position_after(e.t, e.human, 0.6);
        const double x = f.x(p.x()), y = f.y(p.y());
        out += "<circle cx=\"" + fmt(x) + "\" cy=\"" + fmt(y) + "\" r=\"" + fmt(badge) +
               "\" fill=\"white\" stroke=\"#1e88e5\" stroke-width=\"1.5\"/>\n";
        out += "<text x=\"" + fmt(x) + "\" y=\"" + fmt(y + 3.8) +
               "\" font-size=\"10.5\" font-weight=\"bold\" fill=\"#1e88e5\" text-anchor=\"middle\">" +
               std::to_string(pick) + "</text>\n";
        obstacles.push_back({x - badge, y - badge, x + badge, y + badge});
    }

    // Completions: "#k H 12.3 s" under each task's id.
    std::vector<std::string> done(layout.tasks.size());
    std::vector<const char*> done_color(layout.tasks.size(), "#333");
    int order = 0;
    for (const TraceEvent& e : trace.events) {
        if (e.kind != TraceEventKind::complete) continue;
        ++order;
        const std::size_t i = static_cast<std::size_t>(e.task);
        const char* who = e.by == Actor::human ? "H" : e.by == Actor::robot ? "R" : "H+R";
        done[i] = "#" + std::to_string(order) + " " + who + " " + fmt(e.t) + " s";
        done_color[i] = e.by == Actor::human ? "#1565c0" : e.by == Actor::robot ? "#6a1b9a" : "#2e7d32";
    }
    std::vector<Label> labels;
    for (std::size_t i = 0; i < layout.tasks.size(); ++i) {
        const Task& t = layout.tasks[i];
        Label l{f.x(t.pos.x()), f.y(t.pos.y()), r, {t.id}, {"#222"}};
        if (!done[i].empty()) l.lines.push_back(done[i]), l.colors.push_back(done_color[i]);
        labels.push_back(l);
    }
    // The paths, sampled every few pixels, as soft obstacles: a label may
    // cross a path when nothing better is free, but not a marker.
    std::vector<Box> soft;
    for (bool human : {true, false}) {
        Vec2 last(std::nan(""), std::nan(""));
        for (const auto& k : keys) {
            const Vec2 p = human ? k.second.first : k.second.second;
            const Vec2 q(f.x(p.x()), f.y(p.y()));
            if (!(std::isnan(last.x())) && (q - last).norm() < 4) continue;
            soft.push_back({q.x() - 2, q.y() - 2, q.x() + 2, q.y() + 2});
            last = q;
        }
    }
    place_labels(labels, obstacles, {f.left, f.top, f.left + f.side(), f.plot_bottom()}, font_label, soft);
    draw_labels(out, labels, font_label);
    draw_legend(out, legend, f.left, f.plot_bottom() + f.bottom, f.side());
    out += "</svg>\n";
    return out;
}

std::string xml_escape(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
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

}  // namespace hrc
