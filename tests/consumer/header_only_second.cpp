// The second translation unit of the header-only check (header_only.cpp): the
// same headers again, so every definition they hold must be inline.

#include <hrc/calibration.hpp>
#include <hrc/fit.hpp>
#include <hrc/hrc.hpp>

#include <string>

int find_in_second_unit(const hrc::Layout& layout, const std::string& id) { return hrc::find_task(layout, id); }
