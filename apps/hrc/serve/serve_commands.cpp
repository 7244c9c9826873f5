// `hrc serve` and `hrc study export`: parse, call hrc::study and the server, print (docs/study.md).

#include "../cli_support.hpp"
#include "../commands.hpp"
#include "study_server.hpp"

#include "hrc/study/design.hpp"
#include "hrc/study/export.hpp"
#include "hrc/study/platform.hpp"

#include <memory>

namespace hrc::cli {

void register_serve(CLI::App& app) {
    auto o = std::make_shared<ServeOptions>();
    auto condition = std::make_shared<std::string>("balanced");
    auto stimuli = std::make_shared<std::string>();
    CLI::App* serve = app.add_subcommand("serve", "run the paper's experiment for participants in a browser");
    serve->add_option("--db", o->db, "SQLite database of the study (created if new; resumed otherwise)")->required();
    serve->add_option("--port", o->port, "TCP port (0: any free port; the URL is printed)")
        ->check(CLI::Range(0, 65535))
        ->capture_default_str();
    serve->add_option("--host", o->host, "address to listen on (default: loopback only)")->capture_default_str();
    serve->add_option("--stimuli", *stimuli, "folder of stimulus layouts (default: the shipped paper stimuli)");
    serve->add_option("--condition", *condition, "every new participant's condition, or balanced (alternating)")
        ->check(CLI::IsMember({"oracle", "bayesian", "balanced"}))
        ->capture_default_str();
    serve
        ->add_option("--threads", o->threads,
                     "HTTP worker threads: requests answered at once (a connection holds one only while its "
                     "request, in whole, is answered); a request that finds none free within 0.3 s gets a 503 (its "
                     "page waits and tries again)")
        ->check(CLI::Range(1, 256))
        ->capture_default_str();
    serve
        ->add_option("--backlog", o->backlog,
                     "connections the kernel holds until the server accepts them (more at once wait a second for "
                     "the client's retry); at most net.core.somaxconn")
        ->check(CLI::Range(1, 65535))
        ->capture_default_str();
    serve
        ->add_option("--read-timeout", o->read_timeout,
                     "seconds a request's line, headers and body may take to arrive in whole, from its first byte "
                     "(a half-sent or trickled request gets a 408 and is closed; it holds no thread meanwhile)")
        ->check(CLI::Range(1, 3600))
        ->capture_default_str();
    serve
        ->add_option("--keep-alive-timeout", o->keep_alive_timeout,
                     "seconds a connection may stay idle between requests before it is closed (an idle "
                     "connection holds no thread)")
        ->check(CLI::Range(1, 3600))
        ->capture_default_str();
    serve
        ->add_option("--new-per-second", o->study.creation.per_second,
                     "new participants per second, after a burst of --new-burst (more get a 429 and their page "
                     "retries)")
        ->check(CLI::Range(0.001, 1e6))
        ->capture_default_str();
    serve->add_option("--new-burst", o->study.creation.burst, "new participants at once")
        ->check(CLI::Range(1.0, 1e6))
        ->capture_default_str();
    auto control = std::make_shared<std::string>("choices");
    serve
        ->add_option("--control", *control,
                     "choices: participants click each next task and their avatar moves there (the paper's study); "
                     "keys: they steer it with the arrow keys or WASD, the timer never pauses, and the robots are "
                     "fixed, reactive and bayesian (the paper's future study; docs/study.md \"The keys study\")")
        ->check(CLI::IsMember({"choices", "keys"}))
        ->capture_default_str();
    serve->add_flag("--pilot", o->study.pilot,
                    "a pilot study: the page's ?speed=N runs the trials N times faster (recorded in the export); "
                    "without it ?speed is ignored and every trial runs in real time");
    // Recruitment (docs/study.md "Running on Prolific", "Running on MTurk").
    auto platform = std::make_shared<std::string>("none");
    serve
        ->add_option("--platform", *platform,
                     "where participants come from: prolific or mturk (their ids are read from the URL, the "
                     "participant's stored only as a keyed hash, a repeat participant refused, and the page returns "
                     "them to the platform at the end), or none")
        ->check(CLI::IsMember({"prolific", "mturk", "none"}))
        ->capture_default_str();
    serve->add_option("--key-file", o->key_file,
                      "the key of the platform ids' hash (made if missing; default: the database's path + .key)");
    serve->add_option("--completion-code", o->study.exits.completion_code,
                      "the code of those who finish (Prolific: the study's completion code, required; default: "
                      "each participant's own HRC-XXXXX)");
    serve->add_option("--screen-out-code", o->study.exits.screen_out_code,
                      "the code of those who decline the consent or fail the attention check (with "
                      "--attention-screen-out); default: none");
    serve->add_option("--time-out-code", o->study.exits.time_out_code,
                      "the code of those whose session ended for inactivity (--abandon-after); default: none");
    serve->add_option("--redirect-url", o->study.exits.redirect_url,
                      "where the page sends a participant with a code, {code} replaced by it (default: Prolific's "
                      "completion URL with --platform prolific; MTurk's submit with mturk; else the code is shown)");
    serve->add_flag("--attention-screen-out", o->study.attention_screen_out,
                    "a wrong answer to the attention check ends the session (with --screen-out-code)");
    serve
        ->add_option("--participants", o->study.participants,
                     "enrolment closes when this many have finished, balanced over the conditions (the design's "
                     "first N places; an even number); 0: no quota")
        ->check(CLI::Range(0, 1000000))
        ->capture_default_str();
    auto abandon_minutes = std::make_shared<double>(30);
    serve
        ->add_option("--abandon-after", *abandon_minutes,
                     "minutes without a request after which a participant's session ends (timed out) and their place "
                     "goes back to the pool")
        ->check(CLI::Range(0.1, 10080.0))
        ->capture_default_str();
    serve
        ->add_option("--minutes", o->study.consent_minutes,
                     "the duration the consent states (default: estimated from the design and the recorded pace, "
                     "printed at start)")
        ->check(CLI::Range(1, 600));
    serve->add_flag("--monitor-remote", o->monitor_remote,
                    "the monitor (/monitor) answers requests from other hosts too, not only loopback (it always "
                    "needs the token printed at start)");
    serve->add_flag("--behind-proxy", o->behind_proxy,
                    "behind a reverse proxy on this machine: every request is taken as from another host, so the "
                    "monitor answers only with --monitor-remote (docs/study.md \"Running a study\")");
    auto sync = std::make_shared<std::string>("full");
    serve
        ->add_option("--sync", *sync,
                     "full: every answer is on disk before it is acknowledged (survives a power cut); normal: in "
                     "the OS's cache (survives a killed server)")
        ->check(CLI::IsMember({"full", "normal"}))
        ->capture_default_str();
    serve->callback([o, condition, stimuli, sync, platform, abandon_minutes, control] {
        o->sync_full = *sync == "full";
        o->stimuli = stimuli->empty() ? std::filesystem::path(HRC_DATA_DIR) / "layouts" / "paper"
                                      : std::filesystem::path(*stimuli);
        if (*condition != "balanced") o->study.condition = study::parse_condition(*condition);
        o->study.platform = study::parse_platform(*platform);
        o->study.control = study::parse_control(*control);
        o->study.abandon_after = *abandon_minutes * 60;
        const int rc = run_server(*o);
        if (rc != 0) throw Exit{rc};
    });

    CLI::App* st = app.add_subcommand("study", "the data of a study run with hrc serve");
    st->require_subcommand(1);
    auto db = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto force = std::make_shared<bool>(false);
    CLI::App* ex = st->add_subcommand(
        "export",
        "write trials.csv (hrc experiment's format), choices.csv (hrc fit's), preferences.csv, survey.csv, "
        "participants.csv and trajectories.csv (a keys study's samples, which hrc simulate --human trajectory "
        "replays exactly)");
    ex->add_option("--db", *db, "the study's SQLite database")->required();
    ex->add_option("--out", *out, "folder to write the CSV files into (created)")->required();
    ex->add_flag("--force", *force, "replace existing CSV files in --out");
    ex->callback([db, out, force] { study::export_study(*db, *out, *force); });
}

}  // namespace hrc::cli
