// Recruitment platforms (include/hrc/study/platform.hpp, docs/study.md).

#include "hrc/study/platform.hpp"

#include "hrc/error.hpp"

#include <algorithm>

namespace hrc::study {

using nlohmann::json;

namespace {

// A platform's id: letters, digits, '_' and '-' (Prolific's are 24 hex
// digits, MTurk's upper-case letters and digits); anything else is refused.
bool is_id(const std::string& s) {
    return !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
}

std::string parameter(const json& params, const char* name, bool required) {
    const auto it = params.find(name);
    if (it == params.end() || !it->is_string() || it->get<std::string>().empty()) {
        if (required)
            throw InputError(std::string("the study's address has no ") + name +
                             ": open the study from its link on the platform");
        return {};
    }
    const std::string value = it->get<std::string>();
    if (!is_id(value)) throw InputError(std::string("the address's ") + name + " is not a platform id");
    return value;
}

std::string percent_encoded(const std::string& s) {
    static const char digits[] = "0123456789ABCDEF";
    std::string out;
    for (unsigned char c : s) {
        if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~')
            out += static_cast<char>(c);
        else {
            out += '%';
            out += digits[c >> 4];
            out += digits[c & 15];
        }
    }
    return out;
}

// MTurk's two hosts: an assignment is submitted to one of them, never elsewhere (no open redirect).
constexpr std::string_view mturk_live = "https://www.mturk.com", mturk_sandbox = "https://workersandbox.mturk.com";
constexpr std::string_view prolific_completion = "https://app.prolific.com/submissions/complete?cc={code}";

}  // namespace

std::string_view to_string(Platform platform) {
    switch (platform) {
        case Platform::prolific: return "prolific";
        case Platform::mturk: return "mturk";
        case Platform::none: break;
    }
    return "none";
}

Platform parse_platform(std::string_view text) {
    if (text == "none") return Platform::none;
    if (text == "prolific") return Platform::prolific;
    if (text == "mturk") return Platform::mturk;
    throw ParameterError("platform \"" + std::string(text) + "\" is not one of prolific, mturk, none");
}

PlatformIds read_platform_ids(Platform platform, const json& params) {
    PlatformIds ids;
    if (platform == Platform::none) return ids;
    if (!params.is_object()) throw InputError("the platform's parameters must be an object");
    if (platform == Platform::prolific) {
        ids.participant = parameter(params, "PROLIFIC_PID", true);
        ids.study = parameter(params, "STUDY_ID", false);
        ids.session = parameter(params, "SESSION_ID", false);
        return ids;
    }
    // MTurk shows the HIT's page before it is accepted, with this assignment id and no worker.
    const auto a = params.find("assignmentId");
    if (a != params.end() && a->is_string() && *a == "ASSIGNMENT_ID_NOT_AVAILABLE") {
        ids.preview = true;
        return ids;
    }
    ids.participant = parameter(params, "workerId", true);
    ids.session = parameter(params, "assignmentId", true);
    ids.study = parameter(params, "hitId", false);
    const auto to = params.find("turkSubmitTo");
    if (to == params.end() || !to->is_string())
        throw InputError("the study's address has no turkSubmitTo: open the study from its HIT on MTurk");
    std::string host = to->get<std::string>();
    while (!host.empty() && host.back() == '/') host.pop_back();
    if (host != mturk_live && host != mturk_sandbox)
        throw InputError("the address's turkSubmitTo is not MTurk's (" + std::string(mturk_live) + " or " +
                         std::string(mturk_sandbox) + ")");
    ids.return_to = host;
    return ids;
}

void validate(Platform platform, const Exits& exits) {
    for (const auto& [name, code] :
         {std::pair<const char*, const std::string&>{"--completion-code", exits.completion_code},
          {"--screen-out-code", exits.screen_out_code},
          {"--time-out-code", exits.time_out_code}})
        if (!code.empty() && !is_id(code))
            throw ParameterError(std::string(name) + " \"" + code +
                                 "\": a code is 1 to 64 letters, digits, '_' or '-'");
    if (platform == Platform::prolific && exits.completion_code.empty())
        throw ParameterError(
            "--platform prolific needs --completion-code (the code in the Prolific study's "
            "\"completion paths\")");
    const std::string& url = exits.redirect_url;
    if (!url.empty()) {
        if (url.rfind("https://", 0) != 0 && url.rfind("http://", 0) != 0)
            throw ParameterError("--redirect-url \"" + url + "\" is not an http(s) address");
        if (url.find("{code}") == std::string::npos)
            throw ParameterError("--redirect-url \"" + url + "\" has no {code} for the code");
        if (platform == Platform::mturk)
            throw ParameterError("--redirect-url is not for --platform mturk (an assignment is submitted to MTurk)");
    }
}

json exit_redirect(Platform platform, const Exits& exits, const std::string& code, const PlatformIds& ids) {
    if (platform == Platform::mturk) {
        if (ids.return_to.empty() || ids.session.empty()) return nullptr;  // never on MTurk (a participant from before)
        return {{"url", ids.return_to + "/mturk/externalSubmit"},
                {"method", "POST"},
                {"fields", {{"assignmentId", ids.session}, {"completion_code", code}}}};
    }
    std::string url = exits.redirect_url;
    if (url.empty() && platform == Platform::prolific) url = prolific_completion;
    if (url.empty()) return nullptr;
    const auto at = url.find("{code}");
    url.replace(at, 6, percent_encoded(code));
    return {{"url", url}, {"method", "GET"}, {"fields", json::object()}};
}

}  // namespace hrc::study
