#pragma once
// Layout validation (docs/model.md §1.2): the definitions behind hrc/layout.hpp.

#include "hrc/layout.hpp"

#include "hrc/error.hpp"
#include "hrc/impl/util.hpp"
#include "hrc/text.hpp"

#include <cmath>
#include <set>

namespace hrc {
namespace detail {

[[noreturn]] HRC_INLINE void layout_fail(std::string_view source, const std::string& what) {
    throw InputError(std::string(source) + ": " + what);
}

HRC_INLINE std::string layout_point(const Vec2& p) {
    std::string s = "[";  // not "[" + ...: GCC 12 warns falsely there (-Wrestrict, bug 105329)
    s += number(p.x());
    s += ", ";
    s += number(p.y());
    s += ']';
    return s;
}

inline constexpr std::array<EnumName<TaskKind>, 2> task_kind_names = {
    {{TaskKind::single, "single"}, {TaskKind::joint, "joint"}}};
}  // namespace detail

HRC_INLINE std::string_view to_string(TaskKind kind) { return detail::enum_name(detail::task_kind_names, kind); }

HRC_INLINE TaskKind parse_task_kind(std::string_view text) {
    return detail::parse_enum(detail::task_kind_names, text, "task type");
}

HRC_INLINE void validate_layout(const Layout& layout, std::string_view source) {
    using detail::layout_fail, detail::layout_point, detail::finite;
    const auto quoted = [](std::string_view s) { return detail::json_quote(s, true); };
    if (!(std::isfinite(layout.speed) && layout.speed > 0))
        layout_fail(source, "speed " + number(layout.speed) + " must be a finite number > 0");
    if (!finite(layout.human)) layout_fail(source, "human " + layout_point(layout.human) + " is not finite");
    if (!finite(layout.robot)) layout_fail(source, "robot " + layout_point(layout.robot) + " is not finite");
    if (layout.tasks.empty()) layout_fail(source, "tasks is empty: a layout needs at least one task");
    std::set<std::string, std::less<>> seen;
    for (std::size_t i = 0; i < layout.tasks.size(); ++i) {
        const Task& t = layout.tasks[i];
        const std::string where = "tasks[" + std::to_string(i) + "]";
        if (t.id.empty()) layout_fail(source, where + ".id is empty");
        if (!seen.insert(t.id).second) layout_fail(source, where + ".id " + quoted(t.id) + " is a duplicate");
        if (!finite(t.pos)) layout_fail(source, where + ".pos " + layout_point(t.pos) + " is not finite");
        for (std::size_t j = 0; j < i; ++j) {
            if ((layout.tasks[j].pos - t.pos).norm() < min_task_separation)
                layout_fail(source, where + " " + quoted(t.id) + " at " + layout_point(t.pos) +
                                        " coincides with tasks[" + std::to_string(j) + "] " +
                                        quoted(layout.tasks[j].id) + " (tasks must be at least 1e-6 apart)");
        }
    }
}

HRC_INLINE TaskIndex find_task(const Layout& layout, std::string_view id) {
    for (std::size_t i = 0; i < layout.tasks.size(); ++i)
        if (layout.tasks[i].id == id) return static_cast<TaskIndex>(i);
    return -1;
}

HRC_INLINE TaskIndex task_index(const Layout& layout, std::string_view id) {
    const TaskIndex t = find_task(layout, id);
    if (t >= 0) return t;
    // Appended piece by piece: GCC 12 warns falsely on "..." + std::string (-Wrestrict).
    std::string message = "layout ";
    message += detail::json_quote(layout.name, true);
    message += " has no task ";
    message += detail::json_quote(id, true);
    message += " (its tasks: ";
    for (std::size_t i = 0; i < layout.tasks.size(); ++i) {
        if (i > 0) message += ", ";
        message += detail::json_quote(layout.tasks[i].id, true);
    }
    message += ")";
    throw InputError(message);
}

}  // namespace hrc
