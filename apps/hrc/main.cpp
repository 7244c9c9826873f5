// hrc: the command-line tool. Thin: parse, call the library, print.
// Exit codes: 0 ok; 1 bad input files and failures (hrc::Error); 2 usage
// errors (CLI11's and UsageError: a bad option value, options that do not go
// together); 130 interrupted.

#include "cli_support.hpp"
#include "commands.hpp"

#include "hrc/error.hpp"

#include <exception>
#include <iostream>

int main(int argc, char** argv) {
    CLI::App app{"hrc: human-robot collaboration with goal inference and optimal task allocation"};
    app.set_version_flag("--version", std::string("hrc ") + HRC_VERSION);
    app.require_subcommand(1);
    hrc::cli::register_allocate(app);
    hrc::cli::register_inference(app);
    hrc::cli::register_simulation(app);
    hrc::cli::register_layouts(app);
    hrc::cli::register_layout_check(app);
    hrc::cli::register_fit(app);
    hrc::cli::register_replay(app);
    hrc::cli::register_serve(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // --help and --version are "errors" with exit code 0.
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    } catch (const hrc::cli::Exit& e) {
        return e.code;
    } catch (const hrc::cli::UsageError& e) {
        std::cerr << "hrc: " << e.what() << "\n";
        return 2;
    } catch (const hrc::Error& e) {
        std::cerr << "hrc: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "hrc: error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
