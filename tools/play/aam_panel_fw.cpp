// aam-panel-fw: the init sequence of a MIPI DBI panel (text) to the firmware file the kernel's
// panel-mipi-dbi driver loads, and back (--decode) for checking a file.
//   aam-panel-fw firmware-config/panels/st7789-240x240.txt -o st7789-aam.bin
//   aam-panel-fw --decode /lib/firmware/st7789-aam.bin
#include "output_file.h"
#include "panel_firmware.h"

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace {

bool readFile(const std::string& path, std::string& out)
{
    std::ifstream file(path, std::ios::binary);
    if (!file)
        return false;
    out.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
    return !file.bad();
}

// A regular file (or a symlink's target) is replaced only when complete; a device or FIFO is
// written through (aam::output::OutputFile).
int writeOutput(const std::string& path, const std::vector<uint8_t>& bytes)
{
    char error[8600];
    if (!aam::output::writeFile(path.c_str(), bytes.data(), bytes.size(), error, sizeof error)) {
        std::fprintf(stderr, "aam-panel-fw: %s\n", error);
        return 1;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    std::string input, output;
    bool decode = false;
    CLI::App app{"aam-panel-fw: a MIPI DBI panel's init sequence (text) to the firmware file the kernel's "
                 "panel-mipi-dbi driver loads, or back (--decode). Input lines: 'command CMD [PARAM...]' or "
                 "'delay MS', numbers decimal or 0x hex, '#' comments."};
    app.add_option("input", input, "the init sequence (.txt), or with --decode a firmware file")->required();
    app.add_option("-o,--output", output, "the firmware file to write (replaced whole, or written through a device)");
    app.add_flag("--decode", decode, "print a firmware file as text");
    CLI11_PARSE(app, argc, argv);
    if (!decode && output.empty()) {
        std::fprintf(stderr, "aam-panel-fw: -o OUTPUT.bin is needed to compile (or --decode)\n");
        return 2;
    }
    std::string text;
    if (!readFile(input, text)) {
        std::fprintf(stderr, "aam-panel-fw: %s: cannot read: %s\n", input.c_str(), std::strerror(errno));
        return 1;
    }
    aam::player::Diagnostic diag;
    if (decode) {
        std::vector<uint8_t> bytes(text.begin(), text.end());
        std::string listing;
        if (aam::player::decodePanelFirmware(bytes, input.c_str(), listing, diag) < 0) {
            std::fprintf(stderr, "aam-panel-fw: %s\n", diag.text);
            return 1;
        }
        std::fputs(listing.c_str(), stdout);
        return 0;
    }
    std::vector<uint8_t> bytes;
    if (aam::player::compilePanelFirmware(text, input.c_str(), bytes, diag) < 0) {
        std::fprintf(stderr, "aam-panel-fw: %s\n", diag.text);
        return 1;
    }
    return writeOutput(output, bytes);
}
