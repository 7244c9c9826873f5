#pragma once
// The recruitment platform a study runs on (docs/study.md "Running on
// Prolific", "Running on MTurk"): the ids it passes in the study's URL, and
// where a participant goes at the end, or when screened out or timed out.

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace hrc::study {

enum class Platform { none, prolific, mturk };
std::string_view to_string(Platform platform);
Platform parse_platform(std::string_view text);  // throws ParameterError

/// What the platform says of a participant, from the page's URL parameters.
struct PlatformIds {
    std::string participant;  // PROLIFIC_PID | workerId: stored only as a keyed hash
    std::string study;        // STUDY_ID | hitId
    std::string session;      // SESSION_ID | assignmentId: what the platform pays by
    std::string return_to;    // mturk's turkSubmitTo (https://www.mturk.com or the sandbox's)
    bool preview = false;     // mturk: the HIT is previewed, not accepted (no participant yet)
};

/// Reads the platform's parameters from `params` (an object of the URL's
/// query parameters, strings). Throws InputError naming the parameter that
/// is missing or malformed; for Platform::none, returns no ids.
PlatformIds read_platform_ids(Platform platform, const nlohmann::json& params);

/// The codes a participant leaves with, and where the page sends them.
struct Exits {
    std::string completion_code;  // "": each participant's own (HRC-XXXXX); Prolific needs the study's
    std::string screen_out_code;  // declined consent, or a failed attention check ("": no code)
    std::string time_out_code;    // the session ended for inactivity ("": no code)
    /// Where the page goes with a code, "{code}" replaced by it: "" is the
    /// platform's own (Prolific's completion URL; MTurk's externalSubmit);
    /// with Platform::none "" shows the code instead.
    std::string redirect_url;
};
/// Throws ParameterError when a code or the URL cannot be used (a code's
/// characters, Prolific without a completion code, a URL not http(s)).
void validate(Platform platform, const Exits& exits);

/// The page's way out with `code`: {"url", "method" (GET|POST), "fields"} or
/// null when the page shows the code instead.
nlohmann::json exit_redirect(Platform platform, const Exits& exits, const std::string& code, const PlatformIds& ids);

}  // namespace hrc::study
