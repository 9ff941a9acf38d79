// The command-line parse every tool ends its flag list with (CLI11, header-only): --help
// prints the help and exits 0; a malformed command line is one line on stderr naming the
// tool and exit 2 (README, "Commands").
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <optional>

namespace btf {

// Parses argv into `app`'s options. Returns the exit code when the tool should stop now
// (help shown: 0; bad command line: 2), or nothing when it should go on.
inline std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv, const char* tool) {
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << app.help();
        return 0;
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "%s: %s (see --help)\n", tool, e.what());
        return 2;
    }
    return std::nullopt;
}

}  // namespace btf
