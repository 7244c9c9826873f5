// `hrc serve` and `hrc study export`: parse, call hrc::study and the server, print (docs/study.md).

#include "../cli_support.hpp"
#include "../commands.hpp"
#include "study_server.hpp"

#include "hrc/study/design.hpp"
#include "hrc/study/export.hpp"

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
    serve->add_option("--threads", o->threads,
                      "HTTP worker threads; a connection holds one while it lasts, and one that finds none free "
                      "within 0.3 s gets a 503 (its page waits and tries again)")
        ->check(CLI::Range(1, 256))
        ->capture_default_str();
    serve->add_option("--read-timeout", o->read_timeout,
                      "seconds a request's headers and body may take to arrive (a half-sent request is dropped)")
        ->check(CLI::Range(1, 3600))
        ->capture_default_str();
    serve->add_option("--keep-alive-timeout", o->keep_alive_timeout,
                      "seconds a connection may stay idle between requests before it is closed (its thread freed)")
        ->check(CLI::Range(1, 3600))
        ->capture_default_str();
    serve->add_option("--new-per-second", o->creation.per_second,
                      "new participants per second, after a burst of --new-burst (more get a 429 and their page "
                      "retries)")
        ->check(CLI::Range(0.001, 1e6))
        ->capture_default_str();
    serve->add_option("--new-burst", o->creation.burst, "new participants at once")
        ->check(CLI::Range(1.0, 1e6))
        ->capture_default_str();
    serve->add_flag("--pilot", o->pilot,
                    "a pilot study: the page's ?speed=N runs the trials N times faster (recorded in the export); "
                    "without it ?speed is ignored and every trial runs in real time");
    auto sync = std::make_shared<std::string>("full");
    serve
        ->add_option("--sync", *sync,
                     "full: every answer is on disk before it is acknowledged (survives a power cut); normal: in "
                     "the OS's cache (survives a killed server)")
        ->check(CLI::IsMember({"full", "normal"}))
        ->capture_default_str();
    serve->callback([o, condition, stimuli, sync] {
        o->sync_full = *sync == "full";
        o->stimuli = stimuli->empty() ? std::filesystem::path(HRC_DATA_DIR) / "layouts" / "paper"
                                      : std::filesystem::path(*stimuli);
        if (*condition != "balanced") o->condition = study::parse_condition(*condition);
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
        "write trials.csv (hrc experiment's format), choices.csv (hrc fit's), preferences.csv, survey.csv "
        "and participants.csv");
    ex->add_option("--db", *db, "the study's SQLite database")->required();
    ex->add_option("--out", *out, "folder to write the CSV files into (created)")->required();
    ex->add_flag("--force", *force, "replace existing CSV files in --out");
    ex->callback([db, out, force] { study::export_study(*db, *out, *force); });
}

}  // namespace hrc::cli
