// `aam export -o` writes as every program's -o does (output/output_file.h): through a symlink
// (the link stays, its target gets the model) and straight into a FIFO (which stays a FIFO).
#include "fifo_reader.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct TempDir {
    TempDir() : path(fs::temp_directory_path() / ("aam-export-output-test-" + std::to_string(::getpid())))
    {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
    fs::path path;
};

int runAam(const std::string& args, const fs::path& dir)
{
    const std::string command = std::string(AAM_TOOL) + " " + args + " > " + (dir / "out.txt").string() + " 2>&1";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readText(const fs::path& path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

const std::string kAamqMagic("\x89" "AAMQ\r\n\x1a", 8);

}  // namespace

TEST_CASE("aam export -o follows a symlink and writes through a FIFO", "[output][desktop]")
{
    TempDir t;
    const fs::path model = t.path / "m.aam";
    REQUIRE(runAam("train " + std::string(AAM_DATA_DIR) + "/cootes/train -o " + model.string(), t.path) == 0);

    const fs::path real = t.path / "real.aamq", link = t.path / "link.aamq";
    std::ofstream(real) << "old";
    fs::create_symlink("real.aamq", link);
    REQUIRE(runAam("export " + model.string() + " -o " + link.string() + " --no-report", t.path) == 0);
    CHECK(fs::is_symlink(link));
    const std::string exported = readText(real);
    CHECK(exported.compare(0, 8, kAamqMagic) == 0);

    const fs::path fifo = t.path / "pipe.aamq";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    aam::test::FifoReader reader(fifo.string());
    const int status = runAam("export " + model.string() + " -o " + fifo.string() + " --no-report", t.path);
    const auto& received = reader.finish();
    CHECK(status == 0);
    CHECK(fs::is_fifo(fifo));
    CHECK(std::string(received.begin(), received.end()) == exported);
}
