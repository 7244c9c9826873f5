// Fuzz harness: the trajectory CSV reader (parse_trajectory_csv over the RFC
// 4180 reader of hrc/io/csv.hpp). A trajectory it accepts has finite points and
// non-decreasing t, and survives write_trajectory_csv -> parse unchanged.

#include "harness.hpp"

#include "hrc/error.hpp"
#include "hrc/io/trajectory_csv.hpp"

#include <cmath>
#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using hrc::fuzz::require;
    hrc::Trajectory trajectory;
    try {
        trajectory = hrc::parse_trajectory_csv(hrc::fuzz::as_text(data, size), "fuzz");
    } catch (const hrc::Error&) {
        return 0;
    }
    require(!trajectory.empty(), "an accepted trajectory is empty");
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
        const auto& p = trajectory[i];
        require(std::isfinite(p.t) && std::isfinite(p.pos.x()) && std::isfinite(p.pos.y()), "a point is not finite");
        require(i == 0 || trajectory[i - 1].t <= p.t, "t decreases");
    }
    std::ostringstream out;
    hrc::write_trajectory_csv(out, trajectory);
    const hrc::Trajectory again = hrc::parse_trajectory_csv(out.str(), "round-trip");  // must not throw
    require(again.size() == trajectory.size(), "trajectory round-trip: the row count differs");
    for (std::size_t i = 0; i < again.size(); ++i)
        require(again[i].t == trajectory[i].t && again[i].pos == trajectory[i].pos,  // -0 == 0 too
                "trajectory round-trip: a point differs");
    return 0;
}
