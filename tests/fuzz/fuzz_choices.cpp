// Fuzz harness: the choices CSV reader of hrc fit (read_choices, docs/model.md
// §7.8) and the fit's preparation of its records (prepare_choices). Every
// record it accepts is written back by write_choice_row and reads back as the
// same record (the writer never refuses what the reader accepted).

#include "harness.hpp"

#include "hrc/io/choices.hpp"
#include "hrc/error.hpp"
#include "hrc/fit.hpp"
#include "hrc/layout.hpp"
#include "hrc/io/layout_json.hpp"

#include <sstream>
#include <string>
#include <vector>

namespace {

bool same(const hrc::ChoiceRecord& a, const hrc::ChoiceRecord& b) {
    return a.participant == b.participant && a.condition == b.condition && a.robot == b.robot && a.layout == b.layout &&
           a.seed == b.seed && a.decision == b.decision && a.t == b.t && a.human == b.human &&
           a.remaining == b.remaining && a.robot_target == b.robot_target &&
           a.robot_target_visible == b.robot_target_visible && a.chosen == b.chosen;
}

// A layout the seed corpus names ("two"), so that prepare_choices gets past the lookup.
const hrc::Layout& two() {
    static const hrc::Layout layout = hrc::parse_layout(
        R"({"name": "two", "human": [0, 0], "robot": [5, 5], "speed": 1,
            "tasks": [{"id": "n", "type": "single", "pos": [1, 0]}, {"id": "f", "type": "single", "pos": [2, 0]},
                      {"id": "e1", "type": "single", "pos": [0, 1]}, {"id": "e2", "type": "single", "pos": [0, -1]},
                      {"id": "j", "type": "joint", "pos": [3, 3]}]})",
        "two", "two");
    return layout;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using hrc::fuzz::require;
    std::vector<hrc::ChoiceRecord> records;
    try {
        std::istringstream in{std::string(hrc::fuzz::as_text(data, size))};
        records = hrc::read_choices(in, "fuzz");
    } catch (const hrc::Error&) {
        return 0;  // rejected with a message: fine
    }
    std::ostringstream out;
    hrc::write_choices_header(out);
    for (const auto& r : records) {
        try {
            hrc::write_choice_row(out, r);
        } catch (const hrc::Error&) {
            require(false, "write_choice_row refuses a record read_choices accepted");
        }
    }
    std::istringstream again_in(out.str());
    std::vector<hrc::ChoiceRecord> again;
    try {
        again = hrc::read_choices(again_in, "round-trip");
    } catch (const hrc::Error&) {
        require(false, "read_choices refuses what write_choice_row wrote");
    }
    require(again.size() == records.size(), "choices round-trip: the number of records differs");
    for (std::size_t i = 0; i < records.size(); ++i)
        require(same(again[i], records[i]), "choices round-trip: a record differs");
    try {
        const std::vector<hrc::Layout> layouts = {two()};
        (void)hrc::prepare_choices(records, layouts, "fuzz");
    } catch (const hrc::Error&) {
    }
    return 0;
}
