// Enrolment (docs/study.md "Enrolment", "Running on Prolific", "Running on
// MTurk"): a visitor from a platform, recognised when they come back; the
// places of the design, given at consent and freed when a session times out;
// the consent and the attention check.

#include "hrc/study/service.hpp"

#include "hrc/study/keyed_hash.hpp"

#include "participant_slot.hpp"
#include "request_fields.hpp"

#include <algorithm>
#include <chrono>
#include <utility>

namespace hrc::study {

using nlohmann::json;

json StudyService::create_participant(const json& body) {
    if (!body.is_object()) refuse(400, "the request body must be a JSON object");
    PlatformIds ids;
    try {
        ids = read_platform_ids(options_.platform, body.contains("platform") ? body.at("platform") : json::object());
    } catch (const InputError& e) {
        refuse(400, e.what());
    }
    // An MTurk HIT's preview: no participant until the worker accepts it.
    if (ids.preview) return {{"preview", true}};
    std::string hashed;
    if (options_.platform != Platform::none) {
        hashed = hmac_sha256_hex(options_.platform_key, ids.participant);
        if (const auto seen = store_.visitor_of_platform(hashed)) {  // their visitor id and session
            // The same session again (the link opened again, another browser): where they were.
            if (seen->second == ids.session) return {{"participant", seen->first}};
            refuse(409, options_.platform == Platform::prolific
                            ? "You have already taken part in this study (or started it) with this Prolific account, "
                              "and each person takes part once: please return the study on Prolific. Thank you!"
                            : "You have already taken part in this study (or started it) as this MTurk worker, and "
                              "each person takes part once: please return the HIT. Thank you!");
        }
    }
    {
        // Bots and reloading scripts cannot use up the server at once.
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
        const std::lock_guard lock(creation_mutex_);
        if (!creation_.take(t))
            throw RequestError(429, "too many new participants at once: try again in a moment", creation_.wait(t));
    }
    const std::string id = random_hex(16);
    StudyWrites writes;
    writes.add_visitor({id, now(), options_.platform, hashed, ids});
    store_.commit(std::move(writes));
    return {{"participant", id}};
}

void StudyService::note_request(Slot& s) {
    time_out_if_idle(s);  // their silence until now, if it was too long
    s.last_request = now();
}

void StudyService::time_out_if_idle(Slot& s) {
    Record& r = s.record;
    if (!holds_place(r) || now() - s.last_request <= options_.abandon_after) return;
    // Their running attempt, if any, is over too (the monitor counts running trials).
    StudyWrites writes;
    writes.end_session(r.id, now(), "timed_out");
    writes.interrupt_attempts(r.id);
    store_.commit(std::move(writes));
    r.ended = true;
    r.end_reason = "timed_out";
    s.active.reset();
}

std::vector<int> StudyService::places_in_use(const std::string& except, bool time_out) {
    // Only what a place needs of each participant (not load_records' counts of their trials and answers).
    std::vector<int> used;
    for (const PlaceHolder& p : store_.places()) {
        Record r;
        r.id = p.id;
        r.enrolled = true;
        r.slot = p.slot;
        r.consented = p.consented;
        r.final_attention = p.finished;
        r.ended = p.ended;
        if (r.id == except || !r.consented) continue;
        if (holds_place(r)) {
            double last = started_;  // not seen since the server started
            Slot* other = nullptr;
            {
                std::lock_guard lock(slots_mutex_);
                if (const auto it = slots_.find(r.id); it != slots_.end()) other = it->second.get();
            }
            if (other) last = other->last_request;
            if (now() - last > options_.abandon_after) {
                if (!time_out) continue;  // free for the asking
                if (!other) other = slot(r.id);
                // Locked only when it may be idle (so no request of theirs waits); never an enrolling one's: no cycle.
                const std::lock_guard other_lock(other->mutex);
                time_out_if_idle(*other);
                if (other->record.ended) continue;
            }
        } else if (!r.final_attention) {
            continue;  // ended without finishing: the place is free
        }
        used.push_back(r.slot);
    }
    std::sort(used.begin(), used.end());
    return used;
}

namespace {

/// The lowest place not in `used` (sorted).
int lowest_free(const std::vector<int>& used) {
    int place = 0;
    for (int u : used)
        if (u == place)
            ++place;
        else if (u > place)
            break;
    return place;
}

}  // namespace

std::string StudyService::enrolment_status() {
    if (store_.setting("enrolment") == std::string("closed")) return "closed";
    if (options_.participants > 0) {
        if (store_.finished_count() >= options_.participants) return "closed";
        // Full while every place is finished or held by someone still playing.
        if (lowest_free(places_in_use("", false)) >= options_.participants) return "full";
    }
    return "open";
}

void StudyService::set_enrolment(bool open) { store_.set_setting("enrolment", open ? "open" : "closed"); }

void StudyService::enrol(Slot& s) {
    const std::lock_guard lock(enrolment_mutex_);
    if (enrolment_status() == "closed") refuse(409, "consent: the study is not taking new participants");
    // The lowest place neither finished nor held by those still playing: a
    // holder idle for longer than --abandon-after is timed out here, and their place is free.
    const int place = lowest_free(places_in_use(s.record.id, true));
    if (options_.participants > 0 && place >= options_.participants)
        refuse(409, "consent: every place in the study is taken at the moment");
    Record& r = s.record;
    // A page load of an earlier hrc has a participants row and number already
    // (places were given at page load then): it keeps its number and seed and
    // gets its place, condition and colours now, like everyone else.
    const int number = r.enrolled ? r.number : store_.next_number();
    const Condition condition = options_.condition ? *options_.condition : condition_for(place);
    const auto colours = colours_for(place);
    const std::uint64_t seed = r.enrolled ? r.seed : random_seed();
    std::array<std::string, 3> names;
    for (int role = 0; role < roles; ++role)
        names[static_cast<std::size_t>(role)] =
            colour_names[static_cast<std::size_t>(colours[static_cast<std::size_t>(role)])];
    StudyWrites writes;
    writes.enrol({r.id, r.enrolled, number, seed, condition, names, now(), place});
    store_.commit(std::move(writes));
    r.enrolled = true;
    r.consented = true;
    r.number = number;
    r.slot = place;
    r.seed = seed;
    r.condition = condition;
    r.colours = names;
}

// The participant agrees to take part, and gets a place in the design; or declines.
json StudyService::consent(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const json& agreed = field(body, "consent");
    if (!agreed.is_boolean()) refuse(400, "consent: field \"consent\" must be true or false");
    if (agreed == false) {
        // Kept, so that the platform's screen-out code is given once and a repeat is recognised.
        StudyWrites writes;
        writes.decline(id, options_.platform, now());
        store_.commit(std::move(writes));
        r->declined = true;
        return state_of(*r);
    }
    enrol(s);
    return state_of(*r);
}

// The attention check's two answers (the colours named in the instructions).
json StudyService::attention(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::string single = string_field(body, "single"), joint = string_field(body, "joint");
    if (single.size() > 20 || joint.size() > 20) refuse(400, "attention: an answer is a colour name");
    const bool ok = single == "orange" && joint == "cyan";
    // A failed check ends the session when the study screens out (hrc serve --attention-screen-out).
    const bool screened_out = !ok && options_.attention_screen_out;
    StudyWrites writes;
    writes.attention(id, single, joint, ok);
    if (screened_out) writes.end_session(id, now(), "attention");
    store_.commit(std::move(writes));
    r->attention = true;
    if (screened_out) {
        r->ended = true;
        r->end_reason = "attention";
    }
    return state_of(*r);
}

}  // namespace hrc::study
