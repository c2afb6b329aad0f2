// `aam`: the desktop trainer and tools. Each subcommand is in an aam_cmd_*.cpp file beside it.
#include "commands.h"

#include "error.h"

#include <algorithm>
#include <csignal>
#include <iostream>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam::cli {

namespace {

struct Entry {
    int order;
    std::string name, description;
    CommandSetup setup;
};

std::vector<Entry>& registry()
{
    static std::vector<Entry> entries;
    return entries;
}

}  // namespace

CommandRegistration::CommandRegistration(int order, const char* name, const char* description, CommandSetup setup)
{
    registry().push_back({order, name, description, std::move(setup)});
}

}  // namespace aam::cli

namespace {

// The command as typed, for a message that has no file of its own to name.
std::string commandLine(int argc, char** argv)
{
    std::string line = "aam";
    for (int i = 1; i < argc; ++i)
        line += std::string(" ") + argv[i];
    return line;
}

// Neither std::bad_alloc nor OpenCV's allocation error names what was being read or made.
int outOfMemory(int argc, char** argv)
{
    std::cerr << "aam: error: out of memory in '" << commandLine(argc, argv)
              << "' (an input or output larger than this machine can hold?)\n";
    return 1;
}

}  // namespace

int main(int argc, char** argv)
{
    using namespace aam::cli;
    CLI::App app{"aam: train a person's Active Appearance Model from annotated photos, inspect, project, "
                 "render and export it"};
    app.require_subcommand(1);
    auto entries = registry();
    std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
    std::function<int()> chosen;
    for (auto& e : entries) {
        CLI::App* sub = app.add_subcommand(e.name, e.description);
        auto run = std::make_shared<std::function<int()>>(e.setup(*sub));
        sub->callback([run, &chosen] { chosen = *run; });
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    // Past a file size limit (ulimit -f) a write then fails with EFBIG, which the atomic writer
    // reports and cleans up after, instead of the signal killing the program mid-write and
    // leaving its temporary file behind.
    std::signal(SIGXFSZ, SIG_IGN);
    try {
        return chosen ? chosen() : 2;
    } catch (const std::bad_alloc&) {
        return outOfMemory(argc, argv);
    } catch (const cv::Exception& e) {
        if (e.code == cv::Error::StsNoMem)
            return outOfMemory(argc, argv);
        std::cerr << "aam: error: " << e.what() << "\n";
        return 1;
    } catch (const aam::Error& e) {
        std::cerr << "aam: error: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "aam: error: " << e.what() << "\n";
        return 1;
    }
}
