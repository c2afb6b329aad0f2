// aam-frame-psnr A B [MIN_DB]: PSNR between two raw frame streams of the same size (8-bit
// samples, e.g. aam-play --raw --format rgb888). Prints the figure; exits 1 when the files differ
// in size or the PSNR is below MIN_DB. Used by the cross-build stage to compare the aarch64 and
// armhf players (under qemu-user) with the native one.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

int main(int argc, char** argv)
{
    if (argc < 3) {
        std::fprintf(stderr, "usage: aam-frame-psnr A B [MIN_DB]\n");
        return 2;
    }
    auto read = [](const char* path, std::vector<unsigned char>& out) {
        std::ifstream in(path, std::ios::binary);
        out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        return bool(in) || in.eof();
    };
    std::vector<unsigned char> a, b;
    if (!read(argv[1], a) || !read(argv[2], b) || a.empty()) {
        std::fprintf(stderr, "aam-frame-psnr: cannot read %s or %s\n", argv[1], argv[2]);
        return 1;
    }
    if (a.size() != b.size()) {
        std::fprintf(stderr, "aam-frame-psnr: %s has %zu bytes, %s %zu\n", argv[1], a.size(), argv[2], b.size());
        return 1;
    }
    double squared = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        squared += (double(a[i]) - double(b[i])) * (double(a[i]) - double(b[i]));
    const double mse = squared / double(a.size());
    const double psnr = mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : INFINITY;
    std::printf("PSNR %s vs %s: %.2f dB%s\n", argv[1], argv[2], psnr, mse > 0 ? "" : " (identical)");
    const double min_db = argc > 3 ? std::atof(argv[3]) : 0;
    return psnr >= min_db ? 0 : 1;
}
