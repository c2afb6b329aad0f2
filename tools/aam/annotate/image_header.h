// The pixel size a photo's file claims, read from its header without decoding it, so that a
// photo too large to annotate is refused with a clear message before anything is allocated
// for its pixels.
#pragma once

#include <filesystem>
#include <optional>

namespace aam::annotate {

struct HeaderSize {
    long long width = 0, height = 0;
};

// The size in the header of a PNG, JPEG, BMP, PPM or PGM file; nullopt for other formats
// (TIFF, WebP) and for a header that cannot be read (the decoder then says what is wrong).
std::optional<HeaderSize> readHeaderSize(const std::filesystem::path& path);

// What the annotator takes: the browser, the pyramid and the fitter all hold the whole photo.
constexpr long long kMaxImageSide = 16384;
constexpr long long kMaxImagePixels = 50'000'000;

}  // namespace aam::annotate
