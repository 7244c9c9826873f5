#pragma once
// Layouts: the planar domain model of docs/model.md §1 and its JSON file format.

#include <Eigen/Core>

#include <filesystem>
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

/// Minimum distance between two tasks of a layout (docs/model.md §1.2) [units].
inline constexpr double min_task_separation = 1e-6;

/// Throws InputError naming `source` and the offending entries when the layout
/// breaks docs/model.md §1.2 (no task, non-finite coordinate, duplicate or empty id,
/// coincident tasks, non-positive speed).
void validate_layout(const Layout& layout, std::string_view source = "layout");

/// Parses and validates the JSON text of a layout; `source` names it in errors.
/// Unknown keys are errors. A missing "name" defaults to `default_name`.
Layout parse_layout(std::string_view json_text, std::string_view source = "layout",
                    std::string_view default_name = "layout");

/// Reads, parses and validates a layout file; the name defaults to the file stem.
Layout load_layout(const std::filesystem::path& path);

/// The layout as JSON text in the file format of docs/model.md §1.2 (round-trips).
std::string layout_to_json(const Layout& layout);

/// Index of the task with this id, or -1.
TaskIndex find_task(const Layout& layout, std::string_view id);

inline bool is_joint(const Task& task) { return task.kind == TaskKind::joint; }

}  // namespace hrc
