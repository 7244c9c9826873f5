#pragma once
// Private to src/study/: a request body's fields, each read with the 400 that
// names what is wrong with it (service.hpp's RequestError).

#include "hrc/study/design.hpp"
#include "hrc/study/service.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace hrc::study {

[[noreturn]] inline void refuse(int status, const std::string& message) { throw RequestError(status, message); }

inline const nlohmann::json& field(const nlohmann::json& body, const char* name) {
    const auto it = body.find(name);
    if (it == body.end()) refuse(400, std::string("missing field \"") + name + "\"");
    return *it;
}
inline std::int64_t int_field(const nlohmann::json& body, const char* name) {
    const nlohmann::json& v = field(body, name);
    if (!v.is_number_integer()) refuse(400, std::string("field \"") + name + "\" must be a whole number");
    return v.get<std::int64_t>();
}
/// An optional number field: nullopt when absent; `wrong` (a 400) unless a number in [lo, hi].
inline std::optional<double> optional_number_field(const nlohmann::json& body, const char* name, double lo, double hi,
                                                   const std::string& wrong) {
    const auto it = body.find(name);
    if (it == body.end()) return std::nullopt;
    if (!it->is_number() || !(it->get<double>() >= lo && it->get<double>() <= hi)) refuse(400, wrong);
    return it->get<double>();
}
inline std::string string_field(const nlohmann::json& body, const char* name) {
    const nlohmann::json& v = field(body, name);
    if (!v.is_string()) refuse(400, std::string("field \"") + name + "\" must be a string");
    return v.get<std::string>();
}
inline int colour_index(const std::string& colour) {
    for (std::size_t i = 0; i < colour_names.size(); ++i)
        if (colour == colour_names[i]) return static_cast<int>(i);
    return -1;
}

}  // namespace hrc::study
