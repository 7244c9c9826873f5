// The questions between and after the trials (docs/study.md "The procedure"):
// the preference after each block, the survey, and the final attention
// question with its completion code.

#include "hrc/study/service.hpp"

#include "participant_slot.hpp"
#include "request_fields.hpp"

#include <algorithm>
#include <cctype>
#include <utility>

namespace hrc::study {

using nlohmann::json;

// After a block: the robot the participant would rather work with.
json StudyService::preference(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::int64_t block = int_field(body, "block");
    if (block != r->preferences + 1)
        refuse(409, "preference: block " + std::to_string(block) + " is not the one asked (" +
                        std::to_string(r->preferences + 1) + ")");
    const int c = colour_index(string_field(body, "colour"));
    if (c < 0) refuse(400, "preference: \"colour\" must be one of red, blue, yellow");
    int role = 0;
    while (r->colours[static_cast<std::size_t>(role)] != colour_names[static_cast<std::size_t>(c)]) ++role;
    StudyWrites writes;
    writes.add_preference(id, static_cast<int>(block), r->trials_done - practice_trials,
                          role_names[static_cast<std::size_t>(role)], now());
    store_.commit(std::move(writes));
    ++r->preferences;
    return state_of(*r);
}

// The Likert items for each robot and the forced choices (most and least preferred).
json StudyService::survey(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const json& likert = field(body, "likert");
    if (!likert.is_object()) refuse(400, "survey: \"likert\" must be an object of colour: [11 answers]");
    StudyWrites writes;  // validated first, then committed at once
    for (int role = 0; role < roles; ++role) {
        const std::string& colour = r->colours[static_cast<std::size_t>(role)];
        const auto it = likert.find(colour);
        if (it == likert.end() || !it->is_array() || it->size() != likert_items.size())
            refuse(400, "survey: \"likert\"." + colour + " must be an array of " + std::to_string(likert_items.size()) +
                            " answers");
        for (std::size_t i = 0; i < likert_items.size(); ++i) {
            const json& v = (*it)[i];
            if (!v.is_number_integer() || v.get<std::int64_t>() < 1 || v.get<std::int64_t>() > 7)
                refuse(400, "survey: \"likert\"." + colour + "[" + std::to_string(i) + "] must be 1 to 7");
            writes.add_survey_answer(id, role_names[static_cast<std::size_t>(role)], std::string(likert_items[i].scale),
                                     std::to_string(likert_items[i].item), likert_items[i].reversed,
                                     static_cast<int>(v.get<std::int64_t>()));
        }
    }
    const int most = colour_index(string_field(body, "most")), least = colour_index(string_field(body, "least"));
    if (most < 0 || least < 0) refuse(400, "survey: \"most\" and \"least\" must be red, blue or yellow");
    if (most == least) refuse(400, "survey: the most and the least preferred robot must differ");
    for (int role = 0; role < roles; ++role)
        for (const auto& [item, c] : {std::pair<const char*, int>{"most", most}, {"least", least}})
            writes.add_survey_answer(
                id, role_names[static_cast<std::size_t>(role)], "forced_choice", item, false,
                r->colours[static_cast<std::size_t>(role)] == colour_names[static_cast<std::size_t>(c)]);
    store_.commit(std::move(writes));
    r->survey = true;
    return state_of(*r);
}

// The final attention question; gives the completion code.
json StudyService::final_answer(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::string answer = string_field(body, "answer");
    if (answer != "yes" && answer != "no") refuse(400, "final: \"answer\" must be yes or no");
    // The platform's code (Prolific's is the study's), else one of their own to paste back.
    std::string code = options_.exits.completion_code;
    if (code.empty()) {
        code = random_hex(5);
        std::transform(code.begin(), code.end(), code.begin(),
                       [](char c) { return static_cast<char>(std::toupper(c)); });
        code = "HRC-" + code;
    }
    StudyWrites writes;
    writes.finish_session(id, answer, code, now());
    store_.commit(std::move(writes));
    r->final_attention = true;
    r->completion_code = code;
    return state_of(*r);
}

}  // namespace hrc::study
