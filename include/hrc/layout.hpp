#pragma once
// Layouts: the planar domain model of docs/model.md §1. Its JSON file format
// (reading, writing) is hrc::io's: hrc/io/layout_json.hpp.

#include "hrc/error.hpp"
#include "hrc/config.hpp"

#include <Eigen/Core>

#include <string>
#include <string_view>
#include <vector>

namespace hrc {

using Vec2 = Eigen::Vector2d;

/// Index of a task in its layout's `tasks` vector (layout order).
using TaskIndex = int;

enum class TaskKind {
    single,  ///< done the moment any agent reaches it
    joint,   ///< done only when both agents are on it at once
};
std::string_view to_string(TaskKind kind);        // "single", "joint": the layout file's "type"
TaskKind parse_task_kind(std::string_view text);  // throws ParameterError

struct Task {
    std::string id;
    TaskKind kind = TaskKind::single;
    Vec2 pos = Vec2::Zero();  // [units]
};

struct Layout {
    std::string name;
    Vec2 human = Vec2::Zero();  // human start [units]
    Vec2 robot = Vec2::Zero();  // robot start [units]
    double speed = 1.0;         // both agents [units/s]
    std::vector<Task> tasks;
};

/// A layout of an experiment. What identifies it everywhere (the CSV's
/// `layout` column, the seed derivation, `hrc simulate`'s "layout") is its
/// file name without ".json" (the stem), unique within a folder; the "name"
/// inside the file is only a label.
struct NamedLayout {
    std::string name;  // file stem, the `layout` column
    Layout layout;
};

/// Minimum distance between two tasks of a layout (docs/model.md §1.2) [units].
inline constexpr double min_task_separation = 1e-6;

/// Throws InputError naming `source` and the offending entries when the layout
/// breaks docs/model.md §1.2 (no task, non-finite coordinate, duplicate or empty id,
/// coincident tasks, non-positive speed).
void validate_layout(const Layout& layout, std::string_view source = "layout");

/// Index of the task with this id, or -1.
TaskIndex find_task(const Layout& layout, std::string_view id);
/// Index of the task with this id; throws InputError naming the id and the
/// layout's ids when there is none, so a typo is an error, not another task.
TaskIndex task_index(const Layout& layout, std::string_view id);

inline bool is_joint(const Task& task) { return task.kind == TaskKind::joint; }

/// The tasks' positions, in layout order: the goals of goal inference (docs/model.md §4).
inline std::vector<Vec2> task_positions(const Layout& layout) {
    std::vector<Vec2> positions;
    positions.reserve(layout.tasks.size());
    for (const Task& t : layout.tasks) positions.push_back(t.pos);
    return positions;
}

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/layout_inl.hpp"
#endif
