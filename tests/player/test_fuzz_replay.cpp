// Runs the fuzz entry point over seed inputs of every parser and many deterministic mutations
// of them (flipped bits, cut ends, repeated and inserted bytes), so every build, and the
// sanitizer build, exercises the parsers on hostile input. Real fuzzing: fuzz_player (clang).
#include "osc_packets.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::vector<uint8_t> withKind(uint8_t kind, const std::vector<uint8_t>& body)
{
    std::vector<uint8_t> input(body.size() + 1);
    input[0] = kind;
    std::copy(body.begin(), body.end(), input.begin() + 1);
    return input;
}

std::vector<uint8_t> bytesOf(const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); }

}  // namespace

TEST_CASE("fuzz replay: parsers survive seeds and their mutations")
{
    using aam::player::test::OscBuilder;
    auto message = OscBuilder().string("/aam/c").string(",fidh").float32(0.5f).int32(2).float64(1.0).word(0).word(7).bytes();
    auto expr = OscBuilder().string("/aam/expr").string(",sf").string("smile").float32(0.5f).bytes();
    auto head = OscBuilder().string("/aam/head").string(",fif").float32(20.0f).int32(-5).float32(3.0f).bytes();
    auto blob = OscBuilder().string("/x").string(",bsTN").word(3).word(0x01020300).string("hi").bytes();
    std::vector<std::vector<uint8_t>> seeds = {
        withKind(0, message),
        withKind(0, expr),
        withKind(0, blob),
        withKind(0, head),
        withKind(1, bytesOf("smile 0.5 head 20 -5 3\nhead -30\n0.1 0.2 head 1 2\nhead\n")),
        withKind(2, bytesOf("units sd\n0 neutral head 0\n2 smile head 25 -5 linear\n3 1 0 head -20 0 6\n")),
        withKind(0, aam::player::test::bundleOf({message, aam::player::test::bundleOf({expr})})),
        withKind(1, bytesOf("0.5 -1, 2\nsmile 0.3\nfrown\n1 2 3 4 5\nnan\n")),
        withKind(2, bytesOf("interpolation linear\nloop\n0 neutral\n1.5 smile 0.8 smooth\n3 0.1 0.2\n")),
        withKind(3, bytesOf("fps = 30\ndisplay = fbdev:/dev/fb0 # panel\nscript = \"x y\"\n")),
        withKind(4, bytesOf("command 0x11\ndelay 120\ncommand 0x3A 0x55\ncommand 0x29\n")),
        withKind(5, {'M', 'I', 'P', 'I', ' ', 'D', 'B', 'I', 0, 0, 0, 0, 0, 0, 0, 1, 0x11, 0, 0, 1, 120, 0x3A, 1, 0x55}),
    };
    std::mt19937 random(12345);
    int runs = 0;
    for (const auto& seed : seeds) {
        REQUIRE(LLVMFuzzerTestOneInput(seed.data(), seed.size()) == 0);
        for (int i = 0; i < 2500; ++i) {
            std::vector<uint8_t> input = seed;
            int edits = 1 + int(random() % 4);
            for (int e = 0; e < edits && input.size() > 1; ++e) {
                size_t at = 1 + random() % (input.size() - 1);
                switch (random() % 5) {
                case 0: input[at] ^= uint8_t(1u << (random() % 8)); break;
                case 1: input.resize(at); break;
                case 2: input.insert(input.begin() + long(at), uint8_t(random())); break;
                case 3: {  // repeat up to 8 bytes (copied first: a vector cannot insert from itself)
                    std::vector<uint8_t> piece(input.begin() + long(at), input.begin() + long(std::min(input.size(), at + 8)));
                    input.insert(input.begin() + long(at), piece.begin(), piece.end());
                    break;
                }
                case 4: input[at] = uint8_t(random() % 3 == 0 ? 0 : (random() % 2 ? 0xFF : '\n')); break;
                }
            }
            REQUIRE(LLVMFuzzerTestOneInput(input.data(), input.size()) == 0);
            ++runs;
        }
    }
    CHECK(runs == 2500 * int(seeds.size()));
}
