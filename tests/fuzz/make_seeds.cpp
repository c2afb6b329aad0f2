// Writes small valid .aamq files (the synthetic test models) as the fuzzer's starting corpus.
#include "aamq_writer.h"
#include "synthetic_model.h"

#include <cstdio>
#include <string>

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_seeds DIR\n");
        return 2;
    }
    int written = 0;
    for (int channels : {1, 3})
        for (bool blend : {false, true})
            for (int side : {4, 9}) {
                auto content = aamtest::syntheticContent(channels, blend, side);
                content.texture_bits = side == 9 ? 16 : 8;
                content.mean_bits = blend ? 16 : 8;
                // Both blend index sizes (the 9x9 blend models with 32-bit indices).
                content.blend_index_bits = blend && side == 9 ? 32 : 0;
                if (side == 9) {  // half the seeds carry HEAD_3D, half of those C_BY_ANGLES
                    aamtest::addSyntheticHead(content, 3.0f, 0.2f);
                    if (blend)
                        content.c_by_angles = {2.0f, 0.5f, 0.0f, -1.0f, 0.0f, 0.25f};
                }
                const auto bytes = aam::aamq::write(content);
                const std::string path = std::string(argv[1]) + "/seed-" + std::to_string(written++) + ".aamq";
                std::FILE* f = std::fopen(path.c_str(), "wb");
                if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() || std::fclose(f) != 0) {
                    std::fprintf(stderr, "make_seeds: cannot write %s\n", path.c_str());
                    return 1;
                }
            }
    return 0;
}
