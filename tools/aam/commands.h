// Subcommands of the `aam` program. Each command lives in its own tools/aam/aam_cmd_*.cpp and
// registers itself with a static AAM_COMMAND(...) object, so adding a command touches no other
// file. A command's callback returns the process exit code; aam::Error thrown by the library
// is caught in main and printed.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace aam::cli {

// Sets up `app` (a subcommand) and returns the function to run when it is chosen.
using CommandSetup = std::function<std::function<int()>(CLI::App& app)>;

struct CommandRegistration {
    CommandRegistration(int order, const char* name, const char* description, CommandSetup setup);
};

}  // namespace aam::cli

#define AAM_COMMAND_CONCAT2(a, b) a##b
#define AAM_COMMAND_CONCAT(a, b) AAM_COMMAND_CONCAT2(a, b)
// AAM_COMMAND(order, "name", "one line description", setup) — order sorts `aam --help`.
#define AAM_COMMAND(order, name, description, setup) \
    static ::aam::cli::CommandRegistration AAM_COMMAND_CONCAT(aam_command_, __COUNTER__)(order, name, description, setup)
