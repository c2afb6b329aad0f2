// The init sequence of a MIPI DBI panel as text, compiled into the firmware file the kernel's
// panel-mipi-dbi driver loads (/lib/firmware/<compatible>.bin):
//   bytes 0-14  "MIPI DBI" padded with zeros to 15 bytes
//   byte 15     format version, 1
//   then per command: command byte, parameter count, parameters;
//   a delay is command 0 with one parameter, the milliseconds.
// Text (the syntax of the driver author's mipi-dbi-cmd tool): one item a line, '#' comments,
// numbers decimal or 0x hex:
//   command 0x11        # sleep out
//   delay 120
//   command 0x3A 0x55   # 16 bits per pixel
#pragma once

#include "player_diagnostic.h"

#include <cstdint>
#include <string>
#include <vector>

namespace aam::player {

constexpr char kPanelFirmwareMagic[15] = {'M', 'I', 'P', 'I', ' ', 'D', 'B', 'I'};
constexpr uint8_t kPanelFirmwareVersion = 1;

// Errors are "NAME:LINE: problem".
int compilePanelFirmware(const std::string& text, const char* name, std::vector<uint8_t>& out, Diagnostic& diag);
// The reverse, for checking a firmware file: text in the same syntax.
int decodePanelFirmware(const std::vector<uint8_t>& bytes, const char* name, std::string& text, Diagnostic& diag);

}  // namespace aam::player
