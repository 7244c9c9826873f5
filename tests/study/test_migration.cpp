// The study store's versions (docs/study.md "Databases of an earlier hrc"): the
// databases of tests/fixtures/study/, made by the release before the store
// (version 0), open migrated, after a backup, and export exactly what that
// release exported of them; a later version is refused.

#include "hrc/study/export.hpp"
#include "hrc/study/service.hpp"
#include "hrc/study/stimuli.hpp"
#include "hrc/study/store.hpp"
#include "hrc/study/study_store.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

using namespace hrc::study;

namespace {

const std::filesystem::path fixtures = std::filesystem::path(HRC_SOURCE_DIR) / "tests/fixtures/study";

std::string read_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    REQUIRE(in);
    return {std::istreambuf_iterator<char>(in), {}};
}

/// A fresh folder holding a copy of the fixture `name`.sqlite.
struct Copy {
    std::filesystem::path dir = std::filesystem::temp_directory_path() / ("hrc-migration-test-" + random_hex(4));
    std::filesystem::path db;
    explicit Copy(const std::string& name) : db(dir / (name + ".sqlite")) {
        std::filesystem::create_directories(dir);
        std::filesystem::copy_file(fixtures / (name + ".sqlite"), db);
    }
    ~Copy() { std::filesystem::remove_all(dir); }
};

int user_version(const std::filesystem::path& db) {
    Store raw(db, "");
    return static_cast<int>(raw.integer("PRAGMA user_version").value_or(-1));
}

/// Every file of the release's export of `name` and this export in `out` are the same bytes.
void check_same_export(const std::string& name, const std::filesystem::path& out) {
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(fixtures / (name + "-export"))) {
        INFO(name << ": " << entry.path().filename());
        CHECK(read_file(out / entry.path().filename()) == read_file(entry.path()));
        ++files;
    }
    CHECK(files == 6);
}

}  // namespace

TEST_CASE("study store: a database of the release before it is migrated, its export byte for byte the same",
          "[study]") {
    for (const std::string name : {"choices", "keys"}) {
        INFO(name);
        Copy copy(name);
        REQUIRE(user_version(copy.db) == 0);
        const std::string before = read_file(copy.db);
        {
            std::ostringstream log;
            StudyStore store(copy.db, true, &log);
            // The copy first, said, then the migration.
            CHECK(store.backup() == std::filesystem::path(copy.db.string() + ".v0.bak"));
            CHECK(log.str().find(store.backup().string()) != std::string::npos);
            CHECK(log.str().find("migrated to version 1") != std::string::npos);
        }
        CHECK(user_version(copy.db) == study_schema_version);
        {
            // The text columns are gone: the rows are columns now.
            Store raw(copy.db, "");
            CHECK_FALSE(has_column(raw, "trials", "csv_row"));
            CHECK_FALSE(has_column(raw, "decisions", "choice_row"));
            CHECK(has_column(raw, "trials", "error_rate_belief"));
            CHECK(has_column(raw, "decisions", "remaining"));
        }
        // The backup is the database as it was: version 0, its rows as text.
        const auto backup = copy.db.string() + ".v0.bak";
        CHECK(user_version(backup) == 0);
        {
            Store raw(backup, "");
            CHECK(has_column(raw, "trials", "csv_row"));
            CHECK(raw.integer("SELECT count(*) FROM decisions WHERE choice_row <> ''") > 50);
        }
        export_study(copy.db, copy.dir / "out", false);
        check_same_export(name, copy.dir / "out");
        // Opened again: nothing to migrate, no second backup, the same export.
        {
            std::ostringstream log;
            StudyStore store(copy.db, true, &log);
            CHECK(store.backup().empty());
            CHECK(log.str().empty());
        }
        CHECK_FALSE(std::filesystem::exists(copy.db.string() + ".v0.2.bak"));
        export_study(copy.db, copy.dir / "again", false);
        check_same_export(name, copy.dir / "again");
        CHECK(before != read_file(copy.db));
    }
}

TEST_CASE("study store: the migrated database goes on with the study where the release left it", "[study]") {
    Copy copy("choices");
    StudyStore store(copy.db, false);
    const Stimuli stimuli = load_stimuli(std::filesystem::path(HRC_SOURCE_DIR) / "tests/fixtures/study-small", 2);
    StudyOptions options;
    options.condition = Condition::bayesian;
    StudyService service(store, stimuli, options);
    const nlohmann::json figures = service.monitor();
    CHECK(figures["enrolment"]["finished"] == 1);
    CHECK(figures["trials"]["restarted"] == 1);
    CHECK(figures["trials"]["interrupted"] == 2);
    // The participant who left trial 6 running restarts it (attempt 2) and plays it on.
    const auto people = store.participants();
    REQUIRE(people.size() == 2);
    const std::string id = people[1].id;
    CHECK(service.state(id)["seq"] == 6);
    nlohmann::json segment = service.act(id, "trial", {{"seq", 6}, {"cause", "page"}});
    CHECK(segment["attempt"] == 2);
    segment = segment["segment"];
    while (segment["pending"].get<bool>())
        segment = service.act(id, "decide", {{"seq", 6}, {"step", segment["step"]}, {"task", segment["remaining"][0]}});
    CHECK(segment.contains("finished"));
    export_study(copy.db, copy.dir / "out", false);
    // The release's rows, then the new trial's, through the same columns.
    const std::string trials = read_file(copy.dir / "out" / "trials.csv");
    const std::string released = read_file(fixtures / "choices-export" / "trials.csv");
    CHECK(trials.substr(0, released.size()) == released);
    CHECK(std::count(trials.begin(), trials.end(), '\n') == std::count(released.begin(), released.end(), '\n') + 1);
}

TEST_CASE("study store: a database of a later version is refused, naming both versions, and left alone", "[study]") {
    Copy copy("keys");
    {
        Store raw(copy.db, "");
        raw.run("PRAGMA user_version = 7");
    }
    const std::string before = read_file(copy.db);
    CHECK_THROWS_AS(StudyStore(copy.db), StoreError);
    CHECK_THROWS_WITH(StudyStore(copy.db), Catch::Contains("keys.sqlite: the database is of version 7") &&
                                               Catch::Contains("reads versions 0 to 1"));
    CHECK_THROWS_WITH(export_study(copy.db, copy.dir / "out", false), Catch::Contains("version 7"));
    CHECK(user_version(copy.db) == 7);
    CHECK(read_file(copy.db) == before);
    CHECK_FALSE(std::filesystem::exists(copy.db.string() + ".v7.bak"));
    CHECK_FALSE(std::filesystem::exists(copy.dir / "out" / "trials.csv"));
}

TEST_CASE("study store: a row that does not read back as it was stops the migration, nothing changed", "[study]") {
    Copy copy("choices");
    {
        // A number written otherwise than hrc writes it ("1.050", not "1.05"): its column would export "1.05".
        Store raw(copy.db, "");
        raw.run("UPDATE trials SET csv_row = replace(csv_row, ',1.05,', ',1.050,') WHERE seq = 10");
        REQUIRE(raw.integer("SELECT count(*) FROM trials WHERE csv_row LIKE '%,1.050,%'") == 1);
    }
    CHECK_THROWS_WITH(StudyStore(copy.db), Catch::Contains("cannot migrate the database from version 0 to 1") &&
                                               Catch::Contains("trial 10 does not read back as it was"));
    // Rolled back whole: still version 0 with its text; the backup was made first.
    CHECK(user_version(copy.db) == 0);
    Store raw(copy.db, "");
    CHECK(has_column(raw, "trials", "csv_row"));
    CHECK_FALSE(has_column(raw, "trials", "beta_choice"));
    CHECK(std::filesystem::exists(copy.db.string() + ".v0.bak"));
}

TEST_CASE("study store: a database a server is using is not migrated under its feet", "[study]") {
    Copy copy("choices");
    {
        Store server(copy.db, "");
        server.claim_single_writer();  // as an hrc serve of the release holds it while it runs
        CHECK_THROWS_WITH(StudyStore(copy.db), Catch::Contains("another hrc serve is using this database"));
        CHECK(user_version(copy.db) == 0);
    }
    StudyStore store(copy.db);  // once it has stopped
    CHECK(user_version(copy.db) == study_schema_version);
}

TEST_CASE("study store: no migration without its backup", "[study]") {
    Copy copy("keys");
    // The backup's name leads nowhere that can be written (a link into a folder that does not exist).
    const std::filesystem::path backup = copy.db.string() + ".v0.bak";
    std::filesystem::create_symlink(copy.dir / "missing" / "backup.sqlite", backup);
    CHECK_THROWS_WITH(StudyStore(copy.db), Catch::Contains("the copy " + backup.string() + " cannot be written") &&
                                               Catch::Contains("migrates to version 1"));
    CHECK(user_version(copy.db) == 0);
    Store raw(copy.db, "");
    CHECK(has_column(raw, "trials", "csv_row"));
}
