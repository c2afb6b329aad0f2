// aam-stream-contexts: measures where the avatar stream's adaptive bits should start (packet
// version 5's starting probabilities, runtime/src/avatar_stream_start.inc). It decodes real
// calls' stream files of packet version 4 (aam-track --stream-version 4: their bits are version
// 5's, but they start at one half, so that they decode whatever table this program was built
// with), counts each adaptive bit by the starting entry it shares, and prints the entries as the
// table's C++ rows: the probability of a 0 in 2048ths, (zeros + 1) / (all + 2), kept within
// [kClamp, 2048 - kClamp] so that a bit against the odds costs at most log2(2048 / kClamp) bits.
// A tool for the format's maintainers: the table is part of the format, a new one is a new version.
//
//   aam-stream-contexts [--clamp N] MODEL.aamq CALL.aams [MODEL.aamq CALL.aams ...] > avatar_stream_start.inc
//   --clamp N: keep within [N, 2048 - N] instead of [128, 1920]
#include "aamq_file.h"
#include "aamrt/avatar_stream.h"
#include "avatar_stream_io.h"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr int kRowEntries = 10;  // the table's rows: avatar_stream.cpp's kStartBins
constexpr std::uint32_t kOne = 2048, kClamp = 128;  // 4 bits at most; 32 and 256 measured no better

// Adds the counts of one stream file's packets; false with a message naming the file.
bool countFile(const char* model_path, const char* stream_path, std::vector<std::uint32_t>& counts)
{
    aamrt::host::HostedModel hosted;
    if (!aamrt::host::loadAamqFile("aam-stream-contexts", model_path, aamrt::host::HostedUse::Decode, hosted))
        return false;
    // The reader checks the file whole (its messages name the file and the offset), then
    // decodes its frames again, counting their bits.
    auto reader = std::make_unique<aamrt::host::StreamFileReader>();
    if (!reader->open(stream_path, hosted.model)) {
        std::fprintf(stderr, "aam-stream-contexts: %s\n", reader->error());
        return false;
    }
    if (reader->settings().packet_version != 4) {
        std::fprintf(stderr,
                     "aam-stream-contexts: %s holds version %d packets, not 4 (write it with aam-track --stream-version 4)\n",
                     stream_path, reader->settings().packet_version);
        return false;
    }
    reader->countBits(counts.data());
    aamrt::StreamFrame frame;
    while (reader->next(&frame)) {
    }
    std::fprintf(stderr, "aam-stream-contexts: %s: %d frames\n", stream_path, reader->frameCount());
    return true;
}

}  // namespace

int main(int argc, char** argv)
{
    std::uint32_t clamp = kClamp;
    std::vector<std::string> files;
    CLI::App app{"where the avatar stream's adaptive bits should start: packet version 5's table, from version 4 calls"};
    app.add_option("--clamp", clamp, "keep each entry within [N, 2048 - N] (a bit against the odds costs at most log2(2048 / N) bits)")
        ->check(CLI::Range(1u, kOne / 2))
        ->capture_default_str();
    app.add_option("files", files, "MODEL.aamq CALL.aams pairs: each call (aam-track --stream-version 4) with the model it was sent for")
        ->required();
    CLI11_PARSE(app, argc, argv);
    if (files.size() % 2 != 0) {
        std::fprintf(stderr, "aam-stream-contexts: %s has no call beside it (give MODEL.aamq CALL.aams pairs)\n",
                     files.back().c_str());
        return 2;
    }
    std::vector<std::uint32_t> counts(2 * aamrt::stream::kStartEntries, 0);
    for (std::size_t i = 0; i < files.size(); i += 2)
        if (!countFile(files[i].c_str(), files[i + 1].c_str(), counts))
            return 1;
    std::printf("// Written by aam-stream-contexts (tools/stream/stream_contexts.cpp) from:");
    for (std::size_t i = 1; i < files.size(); i += 2)
        std::printf(" %s", files[i].c_str());
    std::printf("\n");
    for (int e = 0; e < aamrt::stream::kStartEntries; ++e) {
        const std::uint64_t zeros = counts[2 * std::size_t(e)], all = zeros + counts[2 * std::size_t(e) + 1];
        std::uint32_t p = std::uint32_t((kOne * (zeros + 1) + (all + 2) / 2) / (all + 2));
        p = p < clamp ? clamp : p > kOne - clamp ? kOne - clamp : p;
        std::printf("%4u,%s", unsigned(p), (e + 1) % kRowEntries == 0 || e + 1 == aamrt::stream::kStartEntries ? "\n" : " ");
    }
    return 0;
}
