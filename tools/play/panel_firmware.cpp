#include "panel_firmware.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace aam::player {

namespace {

// A number 0..255 in decimal or 0x hex; false otherwise.
bool parseByte(const std::string& token, unsigned* value)
{
    if (token.empty())
        return false;
    const char* s = token.c_str();
    int base = 10;
    if (token.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
        base = 16;
        s += 2;
    }
    for (const char* p = s; *p; ++p) {
        bool digit = base == 16 ? std::strchr("0123456789abcdefABCDEF", *p) != nullptr : (*p >= '0' && *p <= '9');
        if (!digit)
            return false;
    }
    if (std::strlen(s) > 8)
        *value = 256;
    else
        *value = unsigned(std::strtoul(s, nullptr, base));
    return true;
}

}  // namespace

int compilePanelFirmware(const std::string& text, const char* name, std::vector<uint8_t>& out, Diagnostic& diag)
{
    out.assign(kPanelFirmwareMagic, kPanelFirmwareMagic + sizeof kPanelFirmwareMagic);
    out.push_back(kPanelFirmwareVersion);
    std::istringstream in(text);
    std::string line;
    int number = 0, items = 0;
    while (std::getline(in, line)) {
        ++number;
        size_t hash = line.find('#');
        if (hash != std::string::npos)
            line.erase(hash);
        std::istringstream words(line);
        std::string keyword;
        if (!(words >> keyword))
            continue;
        std::vector<unsigned> values;
        std::string token;
        while (words >> token) {
            unsigned v;
            if (!parseByte(token, &v))
                return diag.failAt(-EINVAL, name, number, "'%.40s' is not a number", token.c_str());
            if (v > 255)
                return diag.failAt(-EINVAL, name, number, "%.40s does not fit in a byte (0..255)", token.c_str());
            values.push_back(v);
        }
        if (keyword == "command") {
            if (values.empty())
                return diag.failAt(-EINVAL, name, number, "'command' needs a command byte");
            if (values[0] == 0)
                return diag.failAt(-EINVAL, name, number, "command 0x00 is reserved for delays; use 'delay MS'");
            if (values.size() - 1 > 255)
                return diag.failAt(-EINVAL, name, number, "%zu parameters (255 at most)", values.size() - 1);
            out.push_back(uint8_t(values[0]));
            out.push_back(uint8_t(values.size() - 1));
            for (size_t i = 1; i < values.size(); ++i)
                out.push_back(uint8_t(values[i]));
        } else if (keyword == "delay") {
            if (values.size() != 1)
                return diag.failAt(-EINVAL, name, number, "'delay' takes one value, the milliseconds (0..255)");
            out.push_back(0);
            out.push_back(1);
            out.push_back(uint8_t(values[0]));
        } else {
            return diag.failAt(-EINVAL, name, number, "unknown keyword '%.40s' (expected 'command' or 'delay')",
                               keyword.c_str());
        }
        ++items;
    }
    if (items == 0)
        return diag.failAt(-EINVAL, name, 0, "no commands");
    return 0;
}

int decodePanelFirmware(const std::vector<uint8_t>& bytes, const char* name, std::string& text, Diagnostic& diag)
{
    if (bytes.size() < 16 || std::memcmp(bytes.data(), kPanelFirmwareMagic, sizeof kPanelFirmwareMagic) != 0)
        return diag.failAt(-EINVAL, name, 0, "not a panel-mipi-dbi firmware file (no \"MIPI DBI\" header)");
    if (bytes[15] != kPanelFirmwareVersion)
        return diag.failAt(-EINVAL, name, 0, "firmware format version %u (only 1 is known)", bytes[15]);
    text.clear();
    char buffer[16];
    for (size_t pos = 16; pos < bytes.size();) {
        if (bytes.size() - pos < 2)
            return diag.failAt(-EINVAL, name, 0, "truncated command at byte %zu", pos);
        unsigned command = bytes[pos], length = bytes[pos + 1];
        if (bytes.size() - pos - 2 < length)
            return diag.failAt(-EINVAL, name, 0, "command at byte %zu has %u parameters but the file ends", pos,
                               length);
        if (command == 0) {
            if (length != 1)
                return diag.failAt(-EINVAL, name, 0, "delay at byte %zu has %u parameters (1 expected)", pos, length);
            text += "delay " + std::to_string(bytes[pos + 2]) + "\n";
        } else {
            std::snprintf(buffer, sizeof buffer, "command 0x%02X", command);
            text += buffer;
            for (unsigned i = 0; i < length; ++i) {
                std::snprintf(buffer, sizeof buffer, " 0x%02X", bytes[pos + 2 + i]);
                text += buffer;
            }
            text += "\n";
        }
        pos += 2 + length;
    }
    return 0;
}

}  // namespace aam::player
