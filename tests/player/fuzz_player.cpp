// libFuzzer target for the parsers of untrusted player input. The first byte picks the parser,
// the rest is its input: 0 OSC packet, 1 stdin lines, 2 keyframe script, 3 config file,
// 4 panel init sequence (compiled, then decoded), 5 panel firmware file (decoded).
// Built as `fuzz_player` with clang; the Catch2 test test_fuzz_replay.cpp runs the same entry
// point over seeds and their mutations in every build (and so under ASan/UBSan).
#include "keyframe_script.h"
#include "osc.h"
#include "panel_firmware.h"
#include "player_options.h"
#include "stdin_input.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

using namespace aam::player;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (size == 0)
        return 0;
    // Four modes and a head's yaw, pitch and roll (a model with a 3D shape), so that `head`
    // clauses and /aam/head are parsed, not refused at once.
    static ExpressionTable* space = [] {
        auto* s = new ExpressionTable({3.0f, 3.0f, 3.0f, 3.0f, 90.0f, 90.0f, 90.0f}, {}, 3);
        s->add("smile", {1.0f, -1.0f});
        return s;
    }();
    const uint8_t kind = data[0] % 6;
    const uint8_t* body = data + 1;
    const size_t n = size - 1;
    const std::string text(reinterpret_cast<const char*>(body), n);
    Diagnostic diag;
    switch (kind) {
    case 0: {
        LiveTarget target(*space);
        FaultCounter faults(nullptr);
        OscInput input(target, faults);
        // The parser reads in place: hand it an exact-size copy so overruns are caught.
        std::vector<uint8_t> packet(body, body + n);
        input.handlePacket(packet.data(), packet.size());
        break;
    }
    case 1: {
        LiveTarget target(*space);
        FaultCounter faults(nullptr);
        LineInput input(-1, "fuzz", target, faults);
        input.feed(text.data(), text.size());
        break;
    }
    case 2: {
        KeyframeScript script;
        if (script.parse(text.data(), text.size(), "fuzz", *space, Interpolation::Smooth, diag) == 0) {
            float c[kMaxParams];
            for (double t : {-1.0, 0.0, 0.37, 1.0, 2.5, 1e9})
                script.evaluate(t, c);
        }
        break;
    }
    case 3: {
        std::vector<ConfigEntry> entries;
        parseConfigText(text, "fuzz", entries, diag);
        break;
    }
    case 4: {
        std::vector<uint8_t> firmware;
        if (compilePanelFirmware(text, "fuzz", firmware, diag) == 0) {
            std::string decoded;
            if (decodePanelFirmware(firmware, "fuzz", decoded, diag) != 0)
                __builtin_trap();  // what we compile must decode
        }
        break;
    }
    case 5: {
        std::vector<uint8_t> firmware(body, body + n);
        std::string decoded;
        decodePanelFirmware(firmware, "fuzz", decoded, diag);
        break;
    }
    }
    return 0;
}
