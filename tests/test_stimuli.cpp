// The paper's stimuli (docs/model.md §9): candidate generation, the decision tree
// against an independent brute force and hand-computed cases, the rank, the
// selection, and the SVG pictures.

#include "hrc/error.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/random.hpp"
#include "hrc/stimuli.hpp"
#include "hrc/io/stimuli_json.hpp"
#include "hrc/io/svg.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <set>

using namespace hrc;

namespace {

std::string task_id(char kind, std::size_t i) {
    std::string id(1, kind);
    id += std::to_string(i);  // not "t" + ...: GCC 12 warns falsely there (-Wrestrict, bug 105329)
    return id;
}

/// A random layout with n tasks uniform in [0,10]^2 (hrc's own transforms).
Layout random_layout(SplitMix64& rng, int n, int n_joint) {
    Layout l;
    l.name = "random";
    auto point = [&] { return Vec2(10 * uniform01(rng), 10 * uniform01(rng)); };
    l.human = point();
    l.robot = point();
    for (int i = 0; i < n; ++i) {
        const bool joint = i < n_joint;
        l.tasks.push_back({task_id(joint ? 'j' : 's', static_cast<std::size_t>(i)),
                           joint ? TaskKind::joint : TaskKind::single, point()});
    }
    return l;
}

/// The Boltzmann probability of picking `target` among `remaining` from `h`,
/// straight from docs/model.md §3 (no shift by the nearest distance).
double pick_probability(const Layout& l, const std::vector<TaskIndex>& remaining, Vec2 h, TaskIndex target,
                        double beta) {
    double sum = 0;
    for (TaskIndex t : remaining) sum += std::exp(-beta * (l.tasks[static_cast<std::size_t>(t)].pos - h).norm());
    return std::exp(-beta * (l.tasks[static_cast<std::size_t>(target)].pos - h).norm()) / sum;
}

struct BruteLeaf {
    double completion_time = 0;
    double probability = 0;
};

/// Every order of the tasks, each run from scratch (no copies): at every
/// decision the human takes the first task of the order still remaining,
/// veering to movement_side(). Orders that give the same picks (the robot took
/// a task first) are one leaf.
std::map<std::vector<TaskIndex>, BruteLeaf> brute_force(const Layout& l, RobotKind kind,
                                                        const DecisionTreeOptions& options) {
    const auto allocator = make_search_allocator();
    const auto robot = make_robot(kind, l, options.inference);
    HumanModel human;
    human.motion = options.motion;
    std::vector<TaskIndex> order(l.tasks.size());
    std::iota(order.begin(), order.end(), 0);
    std::map<std::vector<TaskIndex>, BruteLeaf> leaves;
    do {
        Trial trial(l, *robot, human, 99, allocator.get(), options.trial, true);
        std::vector<TaskIndex> picks;
        double p = 1;
        TaskIndex from = -1;
        while (trial.advance()) {
            const auto remaining = trial.remaining();
            TaskIndex next = -1;
            for (TaskIndex t : order)
                if (std::find(remaining.begin(), remaining.end(), t) != remaining.end()) {
                    next = t;
                    break;
                }
            REQUIRE(next >= 0);
            p *= pick_probability(l, remaining, trial.human_position(), next, options.beta_choice);
            trial.decide(next, movement_side(l, from, next));
            picks.push_back(next);
            from = next;
        }
        REQUIRE(trial.result().status == TrialStatus::ok);
        const BruteLeaf leaf{trial.result().completion_time, p};
        const auto [it, inserted] = leaves.emplace(picks, leaf);
        if (!inserted) CHECK(it->second.completion_time == leaf.completion_time);  // same picks, same trial
    } while (std::next_permutation(order.begin(), order.end()));
    return leaves;
}

void check_against_brute_force(const Layout& l, RobotKind kind, const DecisionTreeOptions& options = {}) {
    INFO("robot " << to_string(kind));
    auto allocator = make_search_allocator();
    const DecisionTreeStats tree = evaluate_decision_tree(l, kind, *allocator, options);
    const auto brute = brute_force(l, kind, options);
    REQUIRE(tree.leaves.size() == brute.size());
    CHECK(tree.leaf_count == brute.size());
    double expected = 0, sum = 0;
    std::vector<double> tree_times, brute_times;
    for (const DecisionLeaf& leaf : tree.leaves) {
        const auto it = brute.find(leaf.choices);
        REQUIRE(it != brute.end());
        CHECK(leaf.completion_time == Approx(it->second.completion_time).margin(1e-9));
        CHECK(leaf.probability == Approx(it->second.probability).epsilon(1e-12));
        tree_times.push_back(leaf.completion_time);
    }
    for (const auto& [picks, leaf] : brute) {
        expected += leaf.probability * leaf.completion_time;
        sum += leaf.probability;
        brute_times.push_back(leaf.completion_time);
    }
    // The multisets of completion times agree.
    std::sort(tree_times.begin(), tree_times.end());
    std::sort(brute_times.begin(), brute_times.end());
    for (std::size_t i = 0; i < tree_times.size(); ++i) CHECK(tree_times[i] == Approx(brute_times[i]).margin(1e-9));
    CHECK(sum == Approx(1.0).epsilon(1e-12));
    CHECK(tree.probability_sum == Approx(1.0).epsilon(1e-12));
    CHECK(tree.expected_time == Approx(expected).epsilon(1e-12));
    CHECK(tree.min_time == tree_times.front());
    CHECK(tree.max_time == tree_times.back());
    CHECK(tree.rank == expected_rank(tree.leaves, tree.expected_time));
    CHECK(tree.rank > 0);
    CHECK(tree.rank <= 1);
}

}  // namespace

// ---------------------------------------------------------------------------
// Generation

TEST_CASE("stimuli: generated layouts follow their settings", "[stimuli]") {
    GenerationSettings s;
    s.seed = 7;
    s.count = 40;
    const auto layouts = generate_layouts(s);
    REQUIRE(layouts.size() == 40);
    std::set<std::size_t> sizes, singles;
    for (std::size_t k = 0; k < layouts.size(); ++k) {
        const Layout& l = layouts[k];
        INFO(l.name);
        CHECK(l.name == generated_layout_name("candidate", static_cast<int>(k) + 1));
        CHECK_NOTHROW(validate_layout(l));
        sizes.insert(l.tasks.size());
        std::size_t n_single = 0;
        for (const Task& t : l.tasks) n_single += is_joint(t) ? 0 : 1;
        singles.insert(n_single);
        std::vector<Vec2> points = {l.human, l.robot};
        for (const Task& t : l.tasks) points.push_back(t.pos);
        for (std::size_t i = 0; i < points.size(); ++i) {
            for (int d = 0; d < 2; ++d) {
                CHECK(points[i][d] >= 0);
                CHECK(points[i][d] <= 10);
                CHECK(std::round(points[i][d] * 1000) / 1000 == points[i][d]);  // 1e-3 grid
            }
            for (std::size_t j = 0; j < i; ++j) CHECK((points[i] - points[j]).norm() >= 1.0);
        }
    }
    CHECK(sizes == std::set<std::size_t>{5, 6});
    CHECK(singles == std::set<std::size_t>{2, 3});
    CHECK(generated_layout_name("x", 1234) == "x-1234");
}

TEST_CASE("stimuli: generation is deterministic and layout k does not depend on the count", "[stimuli]") {
    GenerationSettings s;
    s.seed = 123;
    s.count = 12;
    const auto a = generate_layouts(s);
    const auto b = generate_layouts(s);
    s.count = 5;
    const auto c = generate_layouts(s);
    for (std::size_t k = 0; k < a.size(); ++k) {
        CHECK(layout_to_json(a[k]) == layout_to_json(b[k]));
        if (k < c.size()) CHECK(layout_to_json(a[k]) == layout_to_json(c[k]));
        CHECK(layout_to_json(a[k]) == layout_to_json(generate_layout(s, static_cast<int>(k) + 1)));
    }
    s.seed = 124;
    CHECK(layout_to_json(generate_layout(s, 1)) != layout_to_json(a[0]));
    // The file format round-trips the generated coordinates exactly.
    const Layout back = parse_layout(layout_to_json(a[3]));
    CHECK(layout_to_json(back) == layout_to_json(a[3]));
}

TEST_CASE("stimuli: generation settings are checked", "[stimuli]") {
    GenerationSettings s;
    s.min_separation = 20;  // no two points of [0,10]^2 are that far apart
    s.attempts = 50;
    CHECK_THROWS_AS(generate_layout(s, 1), ParameterError);
    CHECK_THROWS_WITH(generate_layout(s, 1), Catch::Contains("candidate-001") && Catch::Contains("--min-separation"));
    auto bad = [](auto change) {
        GenerationSettings g;
        change(g);
        return g;
    };
    CHECK_THROWS_AS(validate(bad([](auto& g) { g.task_counts = {}; })), ParameterError);
    CHECK_THROWS_AS(validate(bad([](auto& g) { g.task_counts = {0}; })), ParameterError);
    CHECK_THROWS_WITH(validate(bad([](auto& g) { g.single_counts = {6}; })), Catch::Contains("single-task count 6"));
    CHECK_THROWS_AS(validate(bad([](auto& g) { g.size = 0; })), ParameterError);
    CHECK_THROWS_AS(validate(bad([](auto& g) { g.min_separation = -1; })), ParameterError);
    CHECK_THROWS_AS(validate(bad([](auto& g) { g.prefix = "a/b"; })), ParameterError);
    CHECK_THROWS_AS(validate(bad([](auto& g) { g.prefix = ""; })), ParameterError);
    CHECK_THROWS_AS(generate_layout(GenerationSettings{}, 0), ParameterError);
}

// ---------------------------------------------------------------------------
// The side rule and the rank

TEST_CASE("stimuli: the side rule is a fixed function of the end points", "[stimuli]") {
    SplitMix64 rng(test::property_seed + 31);
    int left = 0, right = 0;
    for (int c = 0; c < 200; ++c) {
        Layout l = random_layout(rng, 4, 1);
        for (TaskIndex from = -1; from < 4; ++from)
            for (TaskIndex to = 0; to < 4; ++to) {
                const Side side = movement_side(l, from, to);
                REQUIRE((side == side_left || side == side_right));
                (side == side_left ? left : right) += 1;
                Layout renamed = l;
                renamed.name = "another name";
                CHECK(movement_side(renamed, from, to) == side);
            }
    }
    // About half each way: a pseudo-random rule, not a systematic one.
    CHECK(left > 1800);
    CHECK(right > 1800);
    Layout l = random_layout(rng, 2, 0);
    CHECK_THROWS_AS(movement_side(l, -2, 0), ParameterError);
    CHECK_THROWS_AS(movement_side(l, 0, 2), ParameterError);
}

TEST_CASE("stimuli: the rank counts faster leaves and half the ties", "[stimuli]") {
    std::vector<DecisionLeaf> leaves;
    for (double t : {1.0, 2.0, 2.0, 3.0, 4.0}) leaves.push_back({{}, t, 0.2});
    CHECK(expected_rank(leaves, 2.5) == Approx(3.0 / 5));
    CHECK(expected_rank(leaves, 2.0) == Approx((1 + 0.5 * 2) / 5));
    CHECK(expected_rank(leaves, 2.0 + 1e-12) == Approx((1 + 0.5 * 2) / 5));  // within the tie tolerance
    CHECK(expected_rank(leaves, 1.0) == Approx(0.5 / 5));
    CHECK(expected_rank(leaves, 4.0) == Approx(4.5 / 5));
    CHECK(expected_rank(leaves, 9.0) == Approx(1.0));
    CHECK(expected_rank({}, 1.0) == 0);
}

// ---------------------------------------------------------------------------
// The decision tree

TEST_CASE("stimuli: decision tree of a one-task layout", "[stimuli]") {
    Layout l;
    l.name = "one";
    l.human = Vec2(0, 0);
    l.robot = Vec2(10, 10);
    l.tasks.push_back({"s1", TaskKind::single, Vec2(3, 0)});
    auto allocator = make_search_allocator();
    for (RobotKind kind : {RobotKind::reactive, RobotKind::bayesian}) {
        const DecisionTreeStats t = evaluate_decision_tree(l, kind, *allocator);
        REQUIRE(t.leaves.size() == 1);
        // The human's Bezier path is shorter than the robot's 10.4 units.
        const double human = make_path(l.human, l.tasks[0].pos, movement_side(l, -1, 0)).length();
        CHECK(t.leaves[0].completion_time == Approx(human).margin(1e-12));
        CHECK(t.leaves[0].probability == 1.0);
        CHECK(t.leaves[0].choices == std::vector<TaskIndex>{0});
        CHECK(t.expected_time == t.leaves[0].completion_time);
        CHECK(t.rank == 0.5);
        CHECK(t.decision_points == 1);
    }
}

TEST_CASE("stimuli: decision tree of two joint tasks, by hand", "[stimuli]") {
    // Both start at the origin; joint tasks A = (1, 0), B = (0, 2); straight
    // human. Every robot first heads for A (the plan A, B: 1 + sqrt 5).
    //  - The human picks A (probability 1 / (1 + e^-1.05)): both complete A at
    //    1, then B at 1 + sqrt 5.
    //  - The human picks B: the reactive robot waits at A from t = 1; the human
    //    waits at B from t = 2: deadlock, the robot goes to B (2 + sqrt 5),
    //    then both to A: 2 + 2 sqrt 5.
    Layout l;
    l.name = "two-joint";
    l.tasks.push_back({"A", TaskKind::joint, Vec2(1, 0)});
    l.tasks.push_back({"B", TaskKind::joint, Vec2(0, 2)});
    DecisionTreeOptions options;
    options.motion.b = 0;
    auto allocator = make_search_allocator();
    const double p_a = 1 / (1 + std::exp(-1.05)), s5 = std::sqrt(5.0);

    const DecisionTreeStats r = evaluate_decision_tree(l, RobotKind::reactive, *allocator, options);
    REQUIRE(r.leaves.size() == 2);
    CHECK(r.leaves[0].choices == std::vector<TaskIndex>{0, 1});
    CHECK(r.leaves[0].probability == Approx(p_a).epsilon(1e-14));
    CHECK(r.leaves[0].completion_time == Approx(1 + s5).margin(1e-12));
    CHECK(r.leaves[1].choices == std::vector<TaskIndex>{1, 0});
    CHECK(r.leaves[1].probability == Approx(1 - p_a).epsilon(1e-14));
    CHECK(r.leaves[1].completion_time == Approx(2 + 2 * s5).margin(1e-12));
    CHECK(r.expected_time == Approx(p_a * (1 + s5) + (1 - p_a) * (2 + 2 * s5)).epsilon(1e-14));
    CHECK(r.rank == 0.5);           // between the two leaves
    CHECK(r.decision_points == 3);  // the start, after A, after B

    // The bayesian robot sees the human head for B within a step or two and
    // follows it there: much faster than waiting for the deadlock.
    const DecisionTreeStats b = evaluate_decision_tree(l, RobotKind::bayesian, *allocator, options);
    REQUIRE(b.leaves.size() == 2);
    CHECK(b.leaves[0].completion_time == Approx(1 + s5).margin(1e-12));
    CHECK(b.leaves[1].completion_time > 2 + s5);
    CHECK(b.leaves[1].completion_time < 2 + s5 + 0.2);
}

TEST_CASE("stimuli: the decision tree matches a brute force over every order", "[stimuli]") {
    SplitMix64 rng(test::property_seed + 37);
    const int cases = std::max(2, test::property_cases / 100);
    for (int c = 0; c < cases; ++c) {
        for (auto [n, joint] : {std::pair{3, 1}, std::pair{3, 2}, std::pair{4, 2}}) {
            const Layout l = random_layout(rng, n, joint);
            INFO("case " << c << ": " << layout_to_json(l));
            for (RobotKind kind : {RobotKind::reactive, RobotKind::bayesian}) check_against_brute_force(l, kind);
        }
    }
    // A generated paper-like layout (5 tasks), once.
    GenerationSettings s;
    s.seed = 5;
    s.task_counts = {5};
    const Layout l = generate_layout(s, 1);
    for (RobotKind kind : {RobotKind::reactive, RobotKind::bayesian}) check_against_brute_force(l, kind);
}

TEST_CASE("stimuli: decision tree options are checked", "[stimuli]") {
    Layout l;
    l.tasks.push_back({"s1", TaskKind::single, Vec2(3, 0)});
    auto allocator = make_search_allocator();
    DecisionTreeOptions o;
    o.beta_choice = -1;
    CHECK_THROWS_AS(evaluate_decision_tree(l, RobotKind::reactive, *allocator, o), ParameterError);
    o = {};
    o.trial.dt = 0;
    CHECK_THROWS_AS(evaluate_decision_tree(l, RobotKind::reactive, *allocator, o), ParameterError);
    SplitMix64 rng(3);
    const Layout big = random_layout(rng, 5, 2);
    o = {};
    o.max_leaves = 10;
    CHECK_THROWS_WITH(evaluate_decision_tree(big, RobotKind::reactive, *allocator, o),
                      Catch::Contains("more than 10 leaves"));
}

// ---------------------------------------------------------------------------
// Selection

TEST_CASE("stimuli: selection keeps the most extreme ratios", "[stimuli]") {
    std::vector<CandidateEvaluation> e;
    const std::vector<std::optional<double>> ratios = {2.0, 0.5, 1.0, 3.0, 0.2, std::nullopt, 1.6, 0.5, 0.59, 1.5};
    for (std::size_t i = 0; i < ratios.size(); ++i) {
        CandidateEvaluation c;
        c.name = task_id('c', i);
        c.ratio = ratios[i];
        e.push_back(c);
    }
    SelectionSettings s;
    s.keep_high = 2;
    s.keep_low = 3;
    const Selection sel = select_stimuli(e, s);
    CHECK(sel.high_available == 3);  // 2.0, 3.0, 1.6 (1.5 is not above 1.5)
    CHECK(sel.low_available == 4);   // 0.5, 0.2, 0.5, 0.59
    std::vector<std::pair<std::size_t, bool>> got;
    for (const auto& x : sel.selected) got.emplace_back(x.candidate, x.high);
    const std::vector<std::pair<std::size_t, bool>> want = {{3, true}, {0, true}, {4, false}, {1, false}, {7, false}};
    CHECK(got == want);  // equal ratios (0.5) in candidate order

    s.low = 2;
    CHECK_THROWS_AS(select_stimuli(e, s), ParameterError);  // low above high
    s = {};
    s.keep_high = -1;
    CHECK_THROWS_AS(validate(s), ParameterError);
}

TEST_CASE("stimuli: candidate evaluation does not depend on the number of jobs", "[stimuli]") {
    GenerationSettings g;
    g.seed = 11;
    g.count = 5;
    g.task_counts = {4};
    std::vector<NamedLayout> candidates;
    for (const Layout& l : generate_layouts(g)) candidates.push_back({l.name, l});
    const DecisionTreeOptions o;
    const auto one = evaluate_candidates(candidates, o, 1);
    std::size_t calls = 0, last = 0;
    const auto three = evaluate_candidates(candidates, o, 3, [&](std::size_t done, std::size_t total) {
        ++calls;
        last = done;
        CHECK(total == 5);
    });
    CHECK(calls == 5);
    CHECK(last == 5);
    SelectionSettings s;
    s.high = 1.0;
    s.low = 1.0;
    const std::string a = selection_record(one, select_stimuli(one, s), s, o, generation_record(g));
    const std::string b = selection_record(three, select_stimuli(three, s), s, o, generation_record(g));
    CHECK(a == b);
    CHECK_THAT(a, Catch::Contains("\"seed\": 11") && Catch::Contains("\"candidate-005\""));
    for (const auto& c : one) {
        CHECK(c.tasks == 4);
        CHECK(c.reactive.leaves.empty());  // dropped unless keep_leaves
        CHECK(c.reactive.leaf_count > 0);
        CHECK(c.reactive.probability_sum == Approx(1.0).epsilon(1e-12));
        CHECK(c.bayesian.probability_sum == Approx(1.0).epsilon(1e-12));
        REQUIRE(c.ratio);
        CHECK(*c.ratio == Approx(c.bayesian.rank / c.reactive.rank));
    }
    CHECK_THROWS_AS(evaluate_candidates(candidates, o, 0), ParameterError);
    CHECK_THROWS_AS(selection_record(one, {}, s, o, std::string("{ not json")), InputError);
}

// ---------------------------------------------------------------------------
// Pictures

TEST_CASE("stimuli: layouts as SVG", "[stimuli]") {
    Layout l;
    l.name = "a<b>&\"c\"";
    l.human = Vec2(1, 2);
    l.robot = Vec2(12, 3);  // outside [0, 10]: the picture grows
    l.tasks.push_back({"s1", TaskKind::single, Vec2(3, 4)});
    l.tasks.push_back({"j1", TaskKind::joint, Vec2(6, 1.5)});
    const std::string svg = layout_svg(l);
    CHECK_THAT(svg, Catch::StartsWith("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    CHECK_THAT(svg, Catch::EndsWith("</svg>\n"));
    CHECK_THAT(svg, Catch::Contains(">s1</text>") && Catch::Contains(">j1</text>") &&
                        Catch::Contains("a&lt;b&gt;&amp;&quot;c&quot;") && Catch::Contains("<polygon"));
    CHECK(svg.find("a<b>") == std::string::npos);
    // 12 units wide at 32 px per unit, plus the margins for the ticks (36 px left, 18 px right).
    CHECK_THAT(svg, Catch::Contains("width=\"438.00\""));
    SvgOptions bad;
    bad.scale = 0;
    CHECK_THROWS_AS(layout_svg(l, bad), ParameterError);
}
