// The panel firmware compiler and the aam-panel-fw tool: byte-exact output, errors, round trip,
// and the init sequences shipped in firmware-config/panels/.
#include "panel_firmware.h"
#include "test_helpers.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>

using namespace aam::player;
using aam::player::test::TempDir;

namespace {

const std::string kSequence =
    "# a short ST7789 bring-up\n"
    "command 0x11            # sleep out\n"
    "delay 120\n"
    "command 0x3A 0x55       # 16 bits per pixel\n"
    "command 0x36 0\n"
    "command 0x2A 0x00 0x00 0x00 0xEF\n"
    "command 33              # 0x21, decimal\n"
    "command 0x29\n";

const std::vector<uint8_t> kExpected = {
    'M', 'I', 'P', 'I', ' ', 'D', 'B', 'I', 0, 0, 0, 0, 0, 0, 0,  // magic, 15 bytes
    1,                                                           // version
    0x11, 0,                                                     // sleep out
    0x00, 1, 120,                                                // delay 120 ms
    0x3A, 1, 0x55,
    0x36, 1, 0x00,
    0x2A, 4, 0x00, 0x00, 0x00, 0xEF,
    0x21, 0,
    0x29, 0,
};

std::string compileError(const std::string& text)
{
    std::vector<uint8_t> out;
    Diagnostic diag;
    REQUIRE(compilePanelFirmware(text, "panel.txt", out, diag) == -EINVAL);
    return diag.text;
}

std::string repoRoot() { return std::filesystem::path(AAM_DATA_DIR).parent_path().string(); }
#ifdef AAM_TEST_RUNS_TOOLS
std::string tool() { return std::string(AAM_BINARY_DIR) + "/tools/aam-panel-fw"; }

int run(const std::string& command)
{
    int status = std::system((command + " 2>/dev/null >/dev/null").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
#endif

}  // namespace

TEST_CASE("panel firmware: a known init sequence compiles byte for byte")
{
    std::vector<uint8_t> out;
    Diagnostic diag;
    REQUIRE(compilePanelFirmware(kSequence, "panel.txt", out, diag) == 0);
    CHECK(out == kExpected);

    std::string text;
    REQUIRE(decodePanelFirmware(out, "panel.bin", text, diag) == 0);
    CHECK(text ==
          "command 0x11\ndelay 120\ncommand 0x3A 0x55\ncommand 0x36 0x00\ncommand 0x2A 0x00 0x00 0x00 0xEF\n"
          "command 0x21\ncommand 0x29\n");
    std::vector<uint8_t> again;
    REQUIRE(compilePanelFirmware(text, "decoded", again, diag) == 0);
    CHECK(again == out);
}

TEST_CASE("panel firmware: bad lines are errors naming the line")
{
    CHECK(compileError("command 0x11\nsleep 5\n") ==
          "panel.txt:2: unknown keyword 'sleep' (expected 'command' or 'delay')");
    CHECK(compileError("command 0x3A 0x155\n") == "panel.txt:1: 0x155 does not fit in a byte (0..255)");
    CHECK(compileError("command 256\n") == "panel.txt:1: 256 does not fit in a byte (0..255)");
    CHECK(compileError("command 0x3G\n") == "panel.txt:1: '0x3G' is not a number");
    CHECK(compileError("command -1\n") == "panel.txt:1: '-1' is not a number");
    CHECK(compileError("command\n") == "panel.txt:1: 'command' needs a command byte");
    CHECK(compileError("command 0x00 1\n") == "panel.txt:1: command 0x00 is reserved for delays; use 'delay MS'");
    CHECK(compileError("\n\ndelay\n") == "panel.txt:3: 'delay' takes one value, the milliseconds (0..255)");
    CHECK(compileError("delay 300\n") == "panel.txt:1: 300 does not fit in a byte (0..255)");
    CHECK(compileError("delay 10 20\n") == "panel.txt:1: 'delay' takes one value, the milliseconds (0..255)");
    CHECK(compileError("# only comments\n") == "panel.txt: no commands");
    std::string many = "command 0xE0";
    for (int i = 0; i < 256; ++i)
        many += " 1";
    CHECK(compileError(many + "\n") == "panel.txt:1: 256 parameters (255 at most)");
}

TEST_CASE("panel firmware: decoding rejects files that are not firmware")
{
    Diagnostic diag;
    std::string text;
    std::vector<uint8_t> notFirmware = {'P', 'N', 'G'};
    CHECK(decodePanelFirmware(notFirmware, "x.bin", text, diag) == -EINVAL);
    std::vector<uint8_t> truncated = kExpected;
    truncated.resize(truncated.size() - 5);  // cuts the 0x2A parameters
    CHECK(decodePanelFirmware(truncated, "x.bin", text, diag) == -EINVAL);
    CHECK(std::string(diag.text) == "x.bin: command at byte 27 has 4 parameters but the file ends");
    std::vector<uint8_t> version2 = kExpected;
    version2[15] = 2;
    CHECK(decodePanelFirmware(version2, "x.bin", text, diag) == -EINVAL);
}

#ifdef AAM_TEST_RUNS_TOOLS
TEST_CASE("aam-panel-fw: writes the file, fails cleanly on bad input and leaves no file behind")
{
    TempDir dir;
    std::string input = dir.file("panel.txt"), output = dir.file("panel.bin");
    aam::player::test::writeText(input, kSequence);
    REQUIRE(run(tool() + " " + input + " -o " + output) == 0);
    CHECK(aam::player::test::readBytes(output) == kExpected);
    const std::string other = dir.file("other.bin");
    REQUIRE(run(tool() + " " + input + " --output=" + other) == 0);  // CLI11 style
    CHECK(aam::player::test::readBytes(other) == kExpected);
    std::filesystem::remove(other);
    // -o through a symlink (as /lib/firmware often is): the link stays, its target is written.
    const std::string real = dir.file("real.bin"), link = dir.file("link.bin");
    aam::player::test::writeText(real, "old");
    std::filesystem::create_symlink("real.bin", link);
    REQUIRE(run(tool() + " " + input + " -o " + link) == 0);
    CHECK(std::filesystem::is_symlink(link));
    CHECK(aam::player::test::readBytes(real) == kExpected);
    std::filesystem::remove(link);
    std::filesystem::remove(real);

    // A bad input keeps the earlier good output and leaves no temporary.
    aam::player::test::writeText(input, "command 0x11\nbogus\n");
    CHECK(run(tool() + " " + input + " -o " + output) == 1);
    CHECK(aam::player::test::readBytes(output) == kExpected);
    int files = 0;
    for (auto& entry : std::filesystem::directory_iterator(dir.path()))
        files += entry.is_regular_file();
    CHECK(files == 2);
    CHECK(run(tool() + " " + dir.file("missing.txt") + " -o " + output) == 1);
    CHECK(run(tool() + " " + input) == 2);  // no -o
    CHECK(run(tool() + " " + input + " -o " + dir.file("no/dir/out.bin")) == 1);
}
#endif

TEST_CASE("firmware-config: the shipped panel init sequences compile")
{
    for (const char* name : {"st7789-240x240.txt", "ili9341-320x240.txt"}) {
        INFO(name);
        std::string path = repoRoot() + "/firmware-config/panels/" + name;
        std::string text = aam::player::test::readText(path);
        REQUIRE_FALSE(text.empty());
        std::vector<uint8_t> out;
        Diagnostic diag;
        REQUIRE(compilePanelFirmware(text, path.c_str(), out, diag) == 0);
        // Sleep out, pixel format 16 bits (0x3A 0x55) and display on must all be there.
        std::string decoded;
        REQUIRE(decodePanelFirmware(out, name, decoded, diag) == 0);
        CHECK(decoded.find("command 0x11\n") != std::string::npos);
        CHECK(decoded.find("command 0x3A 0x55\n") != std::string::npos);
        CHECK(decoded.find("command 0x29\n") != std::string::npos);
    }
}
