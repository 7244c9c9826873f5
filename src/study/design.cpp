// The study's design (docs/study.md "Design"): pure functions, unit-tested in tests/study/.

#include "hrc/study/design.hpp"

#include "hrc/error.hpp"
#include "hrc/random.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

namespace hrc::study {
namespace {

/// Fisher-Yates with hrc's own stream (not std::shuffle, whose draws differ
/// between standard libraries): the same schedule on every platform.
template <class T>
void shuffle(std::vector<T>& v, SplitMix64& rng) {
    for (std::size_t i = v.size(); i > 1; --i) {
        const std::size_t j = static_cast<std::size_t>(uniform01(rng) * static_cast<double>(i));
        std::swap(v[i - 1], v[std::min(j, i - 1)]);
    }
}

}  // namespace

std::string_view to_string(Condition condition) { return condition == Condition::oracle ? "oracle" : "bayesian"; }

Condition parse_condition(std::string_view text) {
    if (text == "oracle") return Condition::oracle;
    if (text == "bayesian") return Condition::bayesian;
    throw ParameterError("condition \"" + std::string(text) + "\" is not one of oracle, bayesian, balanced");
}

RobotKind robot_of(Role role, Condition condition) {
    switch (role) {
        case Role::fixed: return RobotKind::fixed;
        case Role::reactive: return RobotKind::reactive;
        case Role::predictive: break;
    }
    return condition == Condition::oracle ? RobotKind::oracle : RobotKind::bayesian;
}

Condition condition_for(int number) { return number % 2 == 0 ? Condition::oracle : Condition::bayesian; }

std::array<int, roles> colours_for(int number) {
    std::array<int, roles> perm = {0, 1, 2};
    const int k = (number / 2) % 6;
    for (int i = 0; i < k; ++i) std::next_permutation(perm.begin(), perm.end());
    return perm;
}

std::vector<ScheduledTrial> make_schedule(int layouts, int number, std::uint64_t seed) {
    if (layouts < 9 || layouts % 3 != 0)
        throw ParameterError("the study needs a multiple of 3 stimulus layouts, at least 9 (the paper's 15); got " +
                             std::to_string(layouts));
    const int groups = layouts / 3;                              // = blocks
    SplitMix64 rng(derive_seed({seed, 0x7363686564756c65ull}));  // "schedule"
    std::vector<int> order(static_cast<std::size_t>(layouts));
    std::iota(order.begin(), order.end(), 0);
    shuffle(order, rng);                  // order[3g .. 3g+2] is group g
    std::vector<int> symbol = {0, 1, 2};  // the robot role each Latin-square symbol stands for
    shuffle(symbol, rng);
    std::vector<ScheduledTrial> out;
    for (int b = 0; b < groups; ++b) {
        const int row = (number + b) % 3;  // the cyclic square's row: symbols row, row+1, row+2
        for (int j = 0; j < 3; ++j) {
            const int role = symbol[static_cast<std::size_t>((row + j) % 3)];
            const int g = (b + role) % groups;
            std::vector<int> three(order.begin() + 3 * g, order.begin() + 3 * g + 3);
            shuffle(three, rng);
            for (int l : three) out.push_back({b, static_cast<Role>(role), l});
        }
    }
    return out;
}

int bonus_cents(std::vector<double> achievable, double time, double tie) {
    if (achievable.empty() || !std::isfinite(time)) return 0;
    std::sort(achievable.begin(), achievable.end());
    const double n = static_cast<double>(achievable.size());
    const auto fastest = [&](double p) {  // the largest of the ceil(p n) smallest times
        const auto k = static_cast<std::size_t>(std::max(1.0, std::ceil(p * n - 1e-9)));
        return achievable[std::min(k, achievable.size()) - 1];
    };
    if (time <= achievable.front() + tie) return 3;
    if (time <= fastest(0.05) + tie) return 2;
    if (time <= fastest(0.10) + tie) return 1;
    return 0;
}

// The library's default human (humans.hpp): MotionParams' Bezier motion and
// the paper's beta_choice, which are hrc experiment's defaults too.
HumanModel avatar_model() { return HumanModel{}; }

std::string random_hex(int bytes) {
    std::random_device device;  // /dev/urandom on Linux
    std::string out;
    for (int i = 0; i < bytes; ++i) {
        char two[3];
        std::snprintf(two, sizeof two, "%02x", static_cast<unsigned>(device() & 0xffu));
        out += two;
    }
    return out;
}

std::uint64_t random_seed() {
    std::random_device device;
    const std::uint64_t hi = device(), lo = device();
    return ((hi << 32) | lo) & max_seed;
}

}  // namespace hrc::study
