#include "params.h"

#include "error.h"
#include "file_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace aam {

Vec parseParams(const std::string& text, const std::string& where)
{
    std::string s = text;
    std::replace(s.begin(), s.end(), ',', ' ');
    std::istringstream in(s);
    std::vector<double> values;
    for (std::string token; in >> token;) {
        char* end = nullptr;
        double v = std::strtod(token.c_str(), &end);
        if (end != token.c_str() + token.size())
            fail(where + ": '" + token + "' is not a number");
        values.push_back(v);
    }
    Vec c(Eigen::Index(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i)
        c[Eigen::Index(i)] = values[i];
    return c;
}

std::vector<Vec> readParamsFile(const std::string& path)
{
    std::istringstream in(readFileText(path));
    std::vector<Vec> out;
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        auto hash = line.find('#');
        if (hash != std::string::npos)
            line.resize(hash);
        if (line.find_first_not_of(" \t\r,") == std::string::npos)
            continue;
        out.push_back(parseParams(line, path + ":" + std::to_string(number)));
    }
    return out;
}

std::string formatParams(const Vec& c)
{
    std::string out;
    char buf[32];
    for (Eigen::Index k = 0; k < c.size(); ++k) {
        std::snprintf(buf, sizeof buf, "%s%.6g", k ? "," : "", c[k]);
        out += buf;
    }
    return out;
}

}  // namespace aam
