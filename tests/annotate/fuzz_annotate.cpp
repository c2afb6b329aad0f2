// libFuzzer target for what the annotator reads from outside: a points request body, a fit
// request body and a template file. The first input byte picks which. Any input must end in a clean refusal
// (RequestError, aam::Error) or a value that passes the same checks again, never a crash.
//   clang++: built with -fsanitize=fuzzer as annotate_fuzz (tests/annotate.cmake)
//   any compiler: fuzz_replay_main.cpp runs it over tests/annotate/fuzz_seeds/ as a ctest
#include "error.h"
#include "landmark_template.h"
#include "points_json.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size == 0)
        return 0;
    const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
    if (data[0] % 3 == 2) {
        try {
            const auto r = aam::annotate::parseFitRequest(text, 58);
            // What was accepted must be what the server can use without checking again.
            if (r.start == "box" && !(r.box.width >= 8 && r.box.height >= 8 && std::isfinite(r.box.x) &&
                                      std::isfinite(r.box.y) && std::isfinite(r.box.width) && std::isfinite(r.box.height)))
                std::abort();
            if (r.start == "points" && r.points.size() != 58)
                std::abort();
            for (int k : r.fixed)
                if (k < 0 || k >= 58 || !r.points[std::size_t(k)])
                    std::abort();
        } catch (const aam::annotate::RequestError& e) {
            if (e.status != 400)
                std::abort();
        }
    } else if (data[0] % 3 == 0) {
        for (bool allow_unplaced : {false, true}) {
            try {
                const auto points = aam::annotate::parsePointsBody(text, allow_unplaced);
                for (const auto& p : points)
                    if ((!p && !allow_unplaced) || (p && (!std::isfinite(p->x) || !std::isfinite(p->y))))
                        std::abort();  // the parser let through what it must refuse
            } catch (const aam::annotate::RequestError& e) {
                if (e.status != 400)
                    std::abort();
            }
        }
    } else {
        try {
            const auto t = aam::annotate::parseTemplate(text, "fuzz.json");
            // What was accepted must survive its own round trip.
            const auto again = aam::annotate::parseTemplate(aam::annotate::templateToJson(t).dump(), "again.json");
            if (again.pointCount() != t.pointCount() || again.groups.size() != t.groups.size())
                std::abort();
        } catch (const aam::Error&) {
        }
    }
    return 0;
}
