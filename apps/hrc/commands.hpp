#pragma once
// The hrc CLI's subcommands. Each file registers one area's subcommands on the
// app; the work itself is library code. Errors: hrc::Error -> exit 1 with a
// one-line message on stderr; CLI11 usage errors and UsageError -> exit 2.

#include <CLI/CLI.hpp>

namespace hrc::cli {

void register_allocate(CLI::App& app);   // allocate
void register_layout_check(CLI::App& app);  // layouts check (after register_layouts), deprecated layout check
void register_inference(CLI::App& app);  // infer, trajectory
void register_simulation(CLI::App& app); // simulate, experiment, merge
void register_layouts(CLI::App& app);    // layouts generate, select, svg
void register_fit(CLI::App& app);        // fit
void register_replay(CLI::App& app);     // replay
void register_serve(CLI::App& app);      // serve, study export (serve/serve_commands.cpp)

/// Thrown by a subcommand that ends with a specific exit code (130: interrupted).
struct Exit {
    int code = 0;
};

}  // namespace hrc::cli
