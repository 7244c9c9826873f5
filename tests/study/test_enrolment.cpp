// The study's recruitment side (docs/study.md "Running on Prolific", "Running
// on MTurk", "Enrolment"): the keyed hash against FIPS 180-4's and RFC 4231's
// vectors and Python's hashlib; the platforms' ids and exits; places assigned
// at consent, quotas, abandoned places back in the pool, screen-outs, the
// enrolment switch and the monitor, on a clock the test moves.
#include "hrc/study/keyed_hash.hpp"
#include "hrc/study/platform.hpp"
#include "hrc/study/service.hpp"
#include "hrc/study/stimuli.hpp"
#include "hrc/study/store.hpp"
#include "hrc/study/study_store.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

using namespace hrc::study;
using nlohmann::json;

TEST_CASE("keyed hash: SHA-256 and HMAC-SHA256 against published vectors", "[study]") {
    const auto hex = [](const std::array<std::uint8_t, 32>& d) {
        std::string out;
        char two[3];
        for (auto b : d) {
            std::snprintf(two, sizeof two, "%02x", b);
            out += two;
        }
        return out;
    };
    // FIPS 180-4's examples.
    CHECK(hex(sha256("abc")) == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    CHECK(hex(sha256("")) == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    CHECK(hex(sha256("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")) ==
          "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    // Each side of the padding's block boundaries, from Python's hashlib.
    const std::pair<int, const char*> python[] = {
        {55, "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318"},
        {56, "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a"},
        {63, "7d3e74a05d7db15bce4ad9ec0658ea98e3f06eeecf16b4c6fff2da457ddc2f34"},
        {64, "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb"},
        {65, "635361c48bb9eab14198e76ea8ab7f1a41685d6ad62aa9146d301d4f17eb0ae0"},
        {119, "31eba51c313a5c08226adf18d4a359cfdfd8d2e816b13f4af952f7ea6584dcfb"},
        {1000, "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3"}};
    for (const auto& [n, digest] : python) CHECK(hex(sha256(std::string(static_cast<std::size_t>(n), 'a'))) == digest);
    // RFC 4231 test cases 1, 2 and 6 (a key longer than the block is hashed first).
    CHECK(hmac_sha256_hex(std::string(20, '\x0b'), "Hi There") ==
          "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
    CHECK(hmac_sha256_hex("Jefe", "what do ya want for nothing?") ==
          "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
    CHECK(hmac_sha256_hex(std::string(131, '\xaa'), "Test Using Larger Than Block-Size Key - Hash Key First") ==
          "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
}

TEST_CASE("keyed hash: the key file is made once, owner-only, and a bad one is refused", "[study]") {
    const auto dir = std::filesystem::temp_directory_path() / ("hrc-key-test-" + random_hex(4));
    std::filesystem::create_directories(dir);
    const auto path = dir / "s.sqlite.key";
    const std::string key = load_or_make_key(path);
    CHECK(key.size() == 32);
    CHECK(load_or_make_key(path) == key);
    CHECK((std::filesystem::status(path).permissions() & std::filesystem::perms::group_read) ==
          std::filesystem::perms::none);
    std::ofstream(dir / "bad.key") << "not a key\n";
    CHECK_THROWS_WITH(load_or_make_key(dir / "bad.key"), Catch::Contains("bad.key") && Catch::Contains("not a key"));
    std::filesystem::remove_all(dir);
}

TEST_CASE("platform: the ids a platform passes, and the exits", "[study]") {
    CHECK(read_platform_ids(Platform::none, json::object()).participant.empty());
    CHECK_THROWS_WITH(read_platform_ids(Platform::prolific, json::object()), Catch::Contains("PROLIFIC_PID"));
    CHECK_THROWS_WITH(read_platform_ids(Platform::prolific, {{"PROLIFIC_PID", "a b"}}),
                      Catch::Contains("PROLIFIC_PID is not a platform id"));
    const auto p =
        read_platform_ids(Platform::prolific, {{"PROLIFIC_PID", "5f1a2b3c"}, {"STUDY_ID", "st"}, {"SESSION_ID", "se"}});
    CHECK((p.participant == "5f1a2b3c" && p.study == "st" && p.session == "se"));
    CHECK(
        read_platform_ids(Platform::mturk, {{"assignmentId", "ASSIGNMENT_ID_NOT_AVAILABLE"}, {"hitId", "H"}}).preview);
    const json worker = {{"workerId", "W1"}, {"assignmentId", "A1"}, {"hitId", "H1"}};
    CHECK_THROWS_WITH(read_platform_ids(Platform::mturk, worker), Catch::Contains("turkSubmitTo"));
    json evil = worker;
    evil["turkSubmitTo"] = "https://evil.example.org";
    CHECK_THROWS_WITH(read_platform_ids(Platform::mturk, evil), Catch::Contains("not MTurk's"));
    json sandbox = worker;
    sandbox["turkSubmitTo"] = "https://workersandbox.mturk.com/";
    const auto m = read_platform_ids(Platform::mturk, sandbox);
    CHECK(m.return_to == "https://workersandbox.mturk.com");

    Exits exits;
    CHECK_THROWS_WITH(validate(Platform::prolific, exits), Catch::Contains("--completion-code"));
    exits.completion_code = "C0DE";
    validate(Platform::prolific, exits);
    CHECK(exit_redirect(Platform::prolific, exits, "C0DE", p)["url"] ==
          "https://app.prolific.com/submissions/complete?cc=C0DE");
    CHECK(exit_redirect(Platform::none, exits, "C0DE", p).is_null());  // shown, not sent anywhere
    const json submit = exit_redirect(Platform::mturk, exits, "HRC-1", m);
    CHECK(submit["url"] == "https://workersandbox.mturk.com/mturk/externalSubmit");
    CHECK(submit["method"] == "POST");
    CHECK(submit["fields"] == json{{"assignmentId", "A1"}, {"completion_code", "HRC-1"}});
    exits.redirect_url = "https://lab.example.org/done?code={code}";
    CHECK(exit_redirect(Platform::none, exits, "a&b", p)["url"] == "https://lab.example.org/done?code=a%26b");
    exits.redirect_url = "ftp://x/{code}";
    CHECK_THROWS_WITH(validate(Platform::none, exits), Catch::Contains("not an http(s) address"));
    exits.redirect_url = "https://x/";
    CHECK_THROWS_WITH(validate(Platform::none, exits), Catch::Contains("{code}"));
    exits.redirect_url.clear();
    exits.screen_out_code = "no spaces";
    CHECK_THROWS_WITH(validate(Platform::none, exits), Catch::Contains("--screen-out-code"));
}

namespace {

const Stimuli& paper_stimuli() {
    static const Stimuli stimuli = load_stimuli(std::filesystem::path(HRC_SOURCE_DIR) / "data/layouts/paper", 2);
    return stimuli;
}
/// Nine layouts of three tasks (hrc layouts generate --count 9 --seed 24 --tasks 3 --single 2): the
/// study's logic without the paper's decision trees (which take most of a minute under the sanitizers).
const Stimuli& small_stimuli() {
    static const Stimuli stimuli =
        load_stimuli(std::filesystem::path(HRC_SOURCE_DIR) / "tests/fixtures/study-small", 2);
    return stimuli;
}

/// A study in a fresh folder, on a clock the test sets.
struct Study {
    std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hrc-enrol-test-" + random_hex(4));
    double clock = 1.8e9;
    std::unique_ptr<StudyStore> store;
    std::unique_ptr<Store> db;  // a second connection, to see the rows themselves
    std::unique_ptr<StudyService> service;
    explicit Study(StudyOptions options) {
        std::filesystem::create_directories(dir);
        store = std::make_unique<StudyStore>(dir / "s.sqlite", false);
        db = std::make_unique<Store>(dir / "s.sqlite", "", false);
        options.clock = [this] { return clock; };
        options.creation.burst = 1000;
        service = std::make_unique<StudyService>(*store, small_stimuli(), std::move(options));
    }
    ~Study() {
        service.reset();
        db.reset();
        store.reset();
        std::filesystem::remove_all(dir);
    }
    std::string create(const json& body = json::object()) { return service->create_participant(body)["participant"]; }
    std::string phase(const std::string& id) { return service->state(id)["phase"]; }
    std::optional<std::int64_t> column(const std::string& id, const std::string& name) {
        return db->integer("SELECT " + name + " FROM participants WHERE id = ?", {id});
    }
    /// Plays a participant from where they are to the end, choosing the first remaining task each time.
    json finish(const std::string& id) {
        for (;;) {
            const json st = service->state(id);
            const std::string ph = st["phase"];
            if (ph == "consent") {
                service->act(id, "consent", {{"consent", true}});
            } else if (ph == "attention") {
                service->act(id, "attention", {{"single", "orange"}, {"joint", "cyan"}});
            } else if (ph == "practice" || ph == "trial") {
                json segment = service->act(id, "trial", {{"seq", st["seq"]}})["segment"];
                while (segment["pending"].get<bool>())
                    segment = service->act(
                        id, "decide",
                        {{"seq", segment["seq"]}, {"step", segment["step"]}, {"task", segment["remaining"][0]}});
            } else if (ph == "preference") {
                service->act(id, "preference", {{"block", st["block"]}, {"colour", "red"}});
            } else if (ph == "survey") {
                json likert = json::object();
                for (const char* c : {"red", "blue", "yellow"}) likert[c] = json(std::vector<int>(11, 4));
                service->act(id, "survey", {{"likert", likert}, {"most", "red"}, {"least", "blue"}});
            } else if (ph == "final") {
                service->act(id, "final", {{"answer", "yes"}});
            } else {
                return st;
            }
        }
    }
};

int status_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const RequestError& e) {
        return e.status;
    }
    return 200;
}

}  // namespace

TEST_CASE("enrolment: places at consent, a quota, an abandoned place back in the pool", "[study]") {
    StudyOptions options;
    options.participants = 2;
    options.abandon_after = 600;
    options.exits.time_out_code = "TIMED-OUT";
    Study study(options);
    const std::string a = study.create(), b = study.create(), c = study.create();
    // Page loads are visitors: no place, no participant number yet.
    CHECK(study.phase(a) == "consent");
    CHECK(study.db->integer("SELECT count(*) FROM participants") == 0);
    CHECK(study.service->monitor()["phases"]["consent"]["no place"] == 3);
    // Places go in the order of consent, not of the page loads.
    study.service->act(b, "consent", {{"consent", true}});
    study.service->act(a, "consent", {{"consent", true}});
    CHECK(study.column(b, "slot") == 0);
    CHECK(study.column(a, "slot") == 1);
    CHECK(study.column(b, "number") == 0);
    // Both places held: the third must wait.
    CHECK(study.service->state(c)["enrolment"] == "full");
    CHECK(status_of([&] { study.service->act(c, "consent", {{"consent", true}}); }) == 409);
    // b is active, a leaves: once a has been silent for longer than 600 s, a's place is c's.
    study.clock += 300;
    study.service->state(b);
    study.clock += 301;
    CHECK(study.service->state(c)["enrolment"] == "open");
    study.service->act(c, "consent", {{"consent", true}});
    CHECK(study.column(c, "slot") == 1);
    CHECK(study.column(c, "number") == 2);
    const json gone = study.service->state(a);
    CHECK(gone["phase"] == "timed_out");
    CHECK(gone["completion_code"] == "TIMED-OUT");
    CHECK(gone["redirect"].is_null());  // no platform, no redirect URL: the page shows the code
    CHECK(status_of([&] { study.service->act(a, "attention", {{"single", "orange"}, {"joint", "cyan"}}); }) == 409);
    // The conditions follow the place: 0 oracle, 1 bayesian.
    std::string condition_b, condition_c;
    study.db->query("SELECT id, condition FROM participants", {}, [&](Statement& s) {
        if (s.text(0) == b) condition_b = s.text(1);
        if (s.text(0) == c) condition_c = s.text(1);
    });
    CHECK(condition_b == "oracle");
    CHECK(condition_c == "bayesian");
    // Two finish: enrolment closes.
    const json done_b = study.finish(b), done_c = study.finish(c);
    CHECK(done_b["phase"] == "done");
    CHECK(done_c["phase"] == "done");
    const std::string d = study.create();
    CHECK(study.service->state(d)["enrolment"] == "closed");
    CHECK(status_of([&] { study.service->act(d, "consent", {{"consent", true}}); }) == 409);
    const json m = study.service->monitor();
    CHECK(m["enrolment"]["status"] == "closed");
    CHECK(m["enrolment"]["finished"] == 2);
    CHECK(m["enrolment"]["timed_out"] == 1);
    CHECK(m["conditions"]["oracle"]["finished"] == 1);
    CHECK(m["conditions"]["bayesian"]["finished"] == 1);
    CHECK(m["bonus_cents"]["owed"] == done_b["bonus_cents"].get<int>() + done_c["bonus_cents"].get<int>());
    CHECK(m["trials"]["finished"] == 2 * 27);  // 9 stimuli x 3 robots each
    CHECK(m["trials"]["running"] == 0);
    CHECK(m.at("phases").at("timed_out").at("bayesian") == 1);  // a held place 1
}

TEST_CASE("enrolment: the switch, a decline, and a failed attention check that screens out", "[study]") {
    StudyOptions options;
    options.attention_screen_out = true;
    options.exits.screen_out_code = "SCREENED";
    Study study(options);
    const std::string a = study.create(), b = study.create(), c = study.create();
    study.service->set_enrolment(false);
    CHECK(study.service->state(a)["enrolment"] == "closed");
    CHECK(status_of([&] { study.service->act(a, "consent", {{"consent", true}}); }) == 409);
    study.service->set_enrolment(true);
    study.service->act(a, "consent", {{"consent", true}});
    // A wrong colour ends the session, with the screen-out code; the place is free again.
    const json out = study.service->act(a, "attention", {{"single", "red"}, {"joint", "cyan"}});
    CHECK(out["phase"] == "screened_out");
    CHECK(out["completion_code"] == "SCREENED");
    study.service->act(b, "consent", {{"consent", true}});
    CHECK(study.column(b, "slot") == 0);  // a's
    // Declining is recorded, and gets the screen-out code too.
    const json declined = study.service->act(c, "consent", {{"consent", false}});
    CHECK(declined["phase"] == "declined");
    CHECK(declined["completion_code"] == "SCREENED");
    CHECK(study.phase(c) == "declined");
    CHECK(study.service->monitor()["phases"]["declined"]["no place"] == 1);
    CHECK(study.service->monitor()["enrolment"]["screened_out"] == 1);
}

TEST_CASE("enrolment: a page load of an earlier hrc gets its place at consent, keeping its number", "[study]") {
    Study study(StudyOptions{});
    // As an earlier hrc made it: a participants row at page load, number 0, not consented.
    const std::string old = "0123456789abcdef0123456789abcdef";
    study.db->run(
        "INSERT INTO participants (id, number, seed, condition, colour_fixed, colour_reactive, "
        "colour_predictive, created) VALUES (?, 0, 7, 'oracle', 'red', 'blue', 'yellow', 1)",
        {old});
    CHECK(study.phase(old) == "consent");
    // A newcomer consents first: place 0 is free (an unconsented page load holds none), their number is 1.
    const std::string newcomer = study.create();
    study.service->act(newcomer, "consent", {{"consent", true}});
    CHECK(study.column(newcomer, "slot") == 0);
    CHECK(study.column(newcomer, "number") == 1);
    // The old page load consents: the next place (bayesian), its number and seed kept.
    CHECK(study.service->act(old, "consent", {{"consent", true}})["phase"] == "attention");
    CHECK(study.column(old, "slot") == 1);
    CHECK(study.column(old, "number") == 0);
    CHECK(study.column(old, "seed") == 7);
    std::string condition;
    study.db->query("SELECT condition FROM participants WHERE id = ?", {old},
                       [&](Statement& st) { condition = st.text(0); });
    CHECK(condition == "bayesian");
}

TEST_CASE("platform: Prolific's ids, a repeat refused, and no platform identity in the database", "[study]") {
    StudyOptions options;
    options.platform = Platform::prolific;
    options.platform_key = "the study's key";
    options.exits.completion_code = "C0MPLETE";
    options.exits.screen_out_code = "SCREENOUT";
    Study study(options);
    const std::string pid = "5f1a2b3c4d5e6f7a8b9c0d1e";
    const json ids = {{"PROLIFIC_PID", pid}, {"STUDY_ID", "study1"}, {"SESSION_ID", "session1"}};
    CHECK(status_of([&] { study.create(); }) == 400);  // opened without the platform's ids
    const std::string id = study.create({{"platform", ids}});
    // The same session again (the link opened in another browser): the same participant.
    CHECK(study.create({{"platform", ids}}) == id);
    // Another session of the same person: refused.
    json again = ids;
    again["SESSION_ID"] = "session2";
    try {
        study.create({{"platform", again}});
        FAIL("a repeat participant was let in");
    } catch (const RequestError& e) {
        CHECK(e.status == 409);
        CHECK_THAT(e.what(), Catch::Contains("already taken part"));
    }
    CHECK(study.db->integer("SELECT count(*) FROM visitors WHERE platform_participant = ?",
                               {hmac_sha256_hex("the study's key", pid)}) == 1);
    // Declining sends them back to Prolific with the screen-out code.
    const json declined = study.service->act(id, "consent", {{"consent", false}});
    CHECK(declined["redirect"]["url"] == "https://app.prolific.com/submissions/complete?cc=SCREENOUT");
    // The file never holds the platform's id (the WAL too: nothing is checkpointed yet or all is).
    std::string bytes;
    for (const char* f : {"s.sqlite", "s.sqlite-wal"}) {
        std::ifstream in(study.dir / f, std::ios::binary);
        bytes.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    CHECK(bytes.find("session1") != std::string::npos);  // what it does hold (to pay by)
    CHECK(bytes.find(pid) == std::string::npos);
}

TEST_CASE("platform: an MTurk HIT's preview makes no participant", "[study]") {
    StudyOptions options;
    options.platform = Platform::mturk;
    options.platform_key = "k";
    Study study(options);
    CHECK(study.service->create_participant({{"platform", {{"assignmentId", "ASSIGNMENT_ID_NOT_AVAILABLE"}}}}) ==
          json{{"preview", true}});
    CHECK(study.db->integer("SELECT count(*) FROM visitors") == 0);
    const std::string id = study.create({{"platform",
                                          {{"workerId", "A1B2C3"},
                                           {"assignmentId", "3XYZ"},
                                           {"hitId", "H"},
                                           {"turkSubmitTo", "https://www.mturk.com"}}}});
    CHECK(study.phase(id) == "consent");
}

// The paper's stimuli (their decision trees: most of a minute under the sanitizers, so [large]).
TEST_CASE("consent: the session's estimated length against a measured session", "[study][large]") {
    // The measurement: a whole scripted session at speed 1 with quick
    // 1.2 s choices took 27.2 minutes. At that pace the estimate's trials
    // alone must take less, and with the screens at a person's pace more.
    const SessionEstimate quick = estimate_session(paper_stimuli(), 1.2);
    CHECK(quick.trials / 60 < 27.2);
    CHECK(quick.total() / 60 > 27.2);
    CHECK(quick.trials / 60 >
          27.2 * 0.75);  // and not far off: the screens took the script minutes, not half the session
    // Slower choices, a longer session: 45 + 4 trials of several decisions each.
    CHECK(estimate_session(paper_stimuli(), 3.0).trials > quick.trials + 49 * 1.8 * 2);
    // The keys study: no pause to choose, and the ready cue once before each of the 49 trials, none of it trial time.
    const SessionEstimate keys = estimate_session(paper_stimuli(), 0, keys_ready_seconds);
    const SessionEstimate motion = estimate_session(paper_stimuli(), 0);
    CHECK(keys.trials == motion.trials);
    CHECK(keys.screens == Approx(motion.screens + 49 * keys_ready_seconds));
}
