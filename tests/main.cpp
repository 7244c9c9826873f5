// Catch2 main with hrc's own options: the number of random cases of the
// property tests and their seed, so that CI can run more than the default.
#define CATCH_CONFIG_RUNNER
#include "test_support.hpp"

#include <catch2/catch.hpp>

namespace hrc::test {
int property_cases = 500;
std::uint64_t property_seed = 20161;
}  // namespace hrc::test

int main(int argc, char* argv[]) {
    Catch::Session session;
    using Catch::clara::Opt;
    auto cli = session.cli() |
               Opt(hrc::test::property_cases, "n")["--property-cases"]("random cases per property test (500)") |
               Opt(hrc::test::property_seed, "seed")["--property-seed"]("seed of the property tests (20161)");
    session.cli(cli);
    if (const int rc = session.applyCommandLine(argc, argv); rc != 0) return rc;
    return session.run();
}
