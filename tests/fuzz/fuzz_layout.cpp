// Fuzz harness: the layout reader (parse_layout, docs/model.md §1). A layout
// it accepts is valid and survives layout_to_json -> parse_layout unchanged.

#include "harness.hpp"

#include "hrc/error.hpp"
#include "hrc/layout.hpp"
#include "hrc/io/layout_json.hpp"

#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using hrc::fuzz::require;
    hrc::Layout layout;
    try {
        layout = hrc::parse_layout(hrc::fuzz::as_text(data, size), "fuzz", "fuzz");
    } catch (const hrc::Error&) {
        return 0;  // rejected with a message: fine
    }
    const std::string text = hrc::layout_to_json(layout);
    const hrc::Layout again = hrc::parse_layout(text, "round-trip", "other");  // must not throw
    require(again.name == layout.name && again.human == layout.human && again.robot == layout.robot &&
                again.speed == layout.speed && again.tasks.size() == layout.tasks.size(),
            "layout round-trip: header fields differ");
    for (std::size_t i = 0; i < layout.tasks.size(); ++i)
        require(again.tasks[i].id == layout.tasks[i].id && again.tasks[i].kind == layout.tasks[i].kind &&
                    again.tasks[i].pos == layout.tasks[i].pos,
                "layout round-trip: a task differs");
    require(hrc::layout_to_json(again) == text, "layout round-trip: the JSON text differs");
    return 0;
}
