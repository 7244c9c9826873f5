// Every enum hrc writes by name reads back from that name (issue 33, item 4):
// each value's to_string parses to the same value, no two values share a
// name, and the parser's refusal names the text and every valid name. The
// values are listed here, not taken from the name tables, so a table that
// lacks a value fails (its to_string falls back, and the parse does not
// give the value back).

#include "hrc/allocation.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/fit.hpp"
#include "hrc/humans.hpp"
#include "hrc/layout.hpp"
#include "hrc/motion.hpp"
#include "hrc/replanner.hpp"
#include "hrc/simulation.hpp"
#include "hrc/trial_observer.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <set>
#include <string>
#include <string_view>

using namespace hrc;

namespace {

template <class E, std::size_t N>
void check_names(const char* what, const std::array<E, N>& values, E (*parse)(std::string_view)) {
    INFO(what);
    std::set<std::string_view> names;
    for (const E value : values) {
        const std::string_view name = to_string(value);
        INFO("value " << static_cast<int>(value) << " named \"" << std::string(name) << "\"");
        CHECK(names.insert(name).second);
        // A value missing from its table gets the fallback name ("unknown",
        // "?", or "" for Actor and RobotAsked, whose none is ""): it does not
        // parse, or parses to another value, or shares none's name.
        CHECK(parse(name) == value);
    }
    CHECK(names.size() == N);
    const std::string bad = "no such name";
    try {
        (void)parse(bad);
        FAIL("\"" << bad << "\" parsed");
    } catch (const ParameterError& e) {
        const std::string message = e.what();
        CHECK_THAT(message, Catch::Contains(bad));
        for (const E value : values)
            if (!to_string(value).empty()) CHECK_THAT(message, Catch::Contains(std::string(to_string(value))));
    }
}

}  // namespace

TEST_CASE("every enum's every value is written and read back through one name table") {
    check_names("AllocatorKind", std::array{AllocatorKind::search, AllocatorKind::milp}, parse_allocator_kind);
    check_names(
        "SolveStatus",
        std::array{SolveStatus::optimal, SolveStatus::time_limit, SolveStatus::infeasible, SolveStatus::heuristic},
        parse_solve_status);
    check_names("Design", std::array{Design::paper, Design::all}, parse_design);
    check_names("ChoiceModel", std::array{ChoiceModel::blind, ChoiceModel::sees_robot, ChoiceModel::mixture},
                parse_choice_model);
    check_names(
        "Bound",
        std::array{Bound::interior, Bound::zero, Bound::infinite, Bound::not_identified, Bound::fixed, Bound::one},
        parse_bound);
    check_names("Side", std::array{Side::left, Side::right, Side::none}, parse_side);
    check_names(
        "ReplanReason",
        std::array{ReplanReason::none, ReplanReason::initial, ReplanReason::start, ReplanReason::tasks_completed,
                   ReplanReason::human_arrived, ReplanReason::human_picked, ReplanReason::step, ReplanReason::deadlock},
        parse_replan_reason);
    check_names(
        "ReplanStatus",
        std::array{ReplanStatus::unchanged, ReplanStatus::replanned, ReplanStatus::kept, ReplanStatus::finished},
        parse_replan_status);
    check_names("HumanActivity", std::array{HumanActivity::moving, HumanActivity::waiting, HumanActivity::idle},
                parse_human_activity);
    check_names("TrialStatus", std::array{TrialStatus::ok, TrialStatus::failed}, parse_trial_status);
    check_names("TrialEventKind",
                std::array{TrialEventKind::human_target, TrialEventKind::robot_target, TrialEventKind::complete,
                           TrialEventKind::wait, TrialEventKind::vanished, TrialEventKind::deadlock},
                parse_trial_event_kind);
    check_names("Actor", std::array{Actor::none, Actor::human, Actor::robot, Actor::both}, parse_actor);
    check_names("RobotAsked",
                std::array{RobotAsked::none, RobotAsked::deadlock, RobotAsked::human_arrived, RobotAsked::idle,
                           RobotAsked::step},
                parse_robot_asked);
    check_names("RobotDecisions",
                std::array{RobotDecisions::when_idle, RobotDecisions::at_human_arrivals, RobotDecisions::every_step},
                parse_robot_decisions);
    check_names("TaskKind", std::array{TaskKind::single, TaskKind::joint}, parse_task_kind);
    check_names("HumanKind", all_human_kinds, parse_human_kind);
    check_names("RobotKind", all_robot_kinds, parse_robot_kind);
}

TEST_CASE("enum names spelt unlike their enumerators stay as traces and files have them") {
    // Outputs are compared byte for byte with earlier commits (scripts/check-identical):
    // the names that differ from the enumerator's spelling are pinned here.
    CHECK(to_string(ChoiceModel::sees_robot) == "sees-robot");
    CHECK(to_string(RobotDecisions::at_human_arrivals) == "arrivals");  // hrc.env's decisions=
    CHECK(to_string(Bound::not_identified) == "not identified");
    CHECK(to_string(Actor::none).empty());
    CHECK(to_string(RobotAsked::none).empty());
    // A solve status is in every plan's JSON: one without a name is a bug, not "unknown".
    CHECK_THROWS_AS(to_string(static_cast<SolveStatus>(99)), LogicError);
}
