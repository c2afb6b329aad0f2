#include "param_sequence.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace aam::stream {

bool readParamSequence(const std::string& path, int modes, std::vector<ParamFrame>& frames, std::string& error)
{
    std::ifstream in(path);
    if (!in) {
        error = path + ": cannot open";
        return false;
    }
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        line = line.substr(0, line.find('#'));
        std::istringstream fields(line);
        std::vector<float> values;
        for (std::string field; fields >> field;) {
            char* end = nullptr;
            const float v = std::strtof(field.c_str(), &end);
            if (*end) {
                error = path + ":" + std::to_string(number) + ": '" + field + "' is not a number";
                return false;
            }
            values.push_back(v);
        }
        if (values.empty())
            continue;
        if (int(values.size()) != modes && int(values.size()) != modes + 4) {
            error = path + ":" + std::to_string(number) + ": " + std::to_string(values.size()) + " values, expected " +
                    std::to_string(modes) + " (c) or " + std::to_string(modes + 4) + " (c and the pose)";
            return false;
        }
        ParamFrame f;
        f.c.assign(values.begin(), values.begin() + modes);
        if (int(values.size()) == modes + 4) {
            f.pose = {values[modes], values[modes + 1], values[modes + 2], values[modes + 3]};
            f.has_pose = true;
        }
        frames.push_back(std::move(f));
    }
    if (frames.empty()) {
        error = path + ": no frames";
        return false;
    }
    return true;
}

std::vector<ParamFrame> interpolateSequence(const std::vector<ParamFrame>& keys, int steps)
{
    if (steps <= 1 || keys.size() < 2)
        return keys;
    std::vector<ParamFrame> out;
    for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
        const ParamFrame &a = keys[k], &b = keys[k + 1];
        for (int s = 0; s < steps; ++s) {
            const double u = double(s) / steps, w = u * u * (3 - 2 * u);
            ParamFrame f;
            f.has_pose = a.has_pose && b.has_pose;
            for (std::size_t i = 0; i < a.c.size(); ++i)
                f.c.push_back(float(a.c[i] + w * (b.c[i] - a.c[i])));
            const double turn = std::remainder(double(b.pose.rotation) - a.pose.rotation, 2 * M_PI);
            f.pose.scale = float(a.pose.scale * std::pow(double(b.pose.scale) / a.pose.scale, w));
            f.pose.rotation = float(a.pose.rotation + w * turn);
            f.pose.tx = float(a.pose.tx + w * (b.pose.tx - a.pose.tx));
            f.pose.ty = float(a.pose.ty + w * (b.pose.ty - a.pose.ty));
            out.push_back(std::move(f));
        }
    }
    out.push_back(keys.back());
    return out;
}

}  // namespace aam::stream
