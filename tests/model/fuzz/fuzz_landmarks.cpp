// libFuzzer target: the landmark (.pts, .asf), tracked landmark (aam-track --landmarks-out, read
// by aam shape3d and aam train --3d-from) and mesh file parsers on arbitrary bytes. They
// must either parse or throw aam::Error; anything else (a crash, a sanitizer report, another
// exception) is a bug.
#include "error.h"
#include "landmarks.h"
#include "mesh.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        aam::parsePts(text, "fuzz.pts");
    } catch (const aam::Error&) {
    }
    try {
        aam::parseAsf(text, "fuzz.asf", 640, 480);
    } catch (const aam::Error&) {
    }
    try {
        aam::parseTrackedLandmarks(text, "fuzz-points.txt");
    } catch (const aam::Error&) {
    }
    try {
        aam::parseMesh(text, "fuzz.txt", 58);
    } catch (const aam::Error&) {
    }
    return 0;
}
