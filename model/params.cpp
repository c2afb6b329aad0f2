#include "params.h"

#include "error.h"
#include "file_io.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace aam {

namespace {

double parseValue(const std::string& token, std::size_t position, const std::string& where)
{
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (token.empty() || end != token.c_str() + token.size())
        fail(where + ": value " + std::to_string(position) + " '" + token + "' is not a number");
    return v;
}

}  // namespace

Vec parseParams(const std::string& text, const std::string& where)
{
    // Values are separated by a comma or by spaces. Two commas with only spaces between leave a
    // value out: that is an error, not a skipped position, since every later value would move
    // to the mode before its own.
    std::vector<double> values;
    std::istringstream fields(text);
    bool first_field = true;
    for (std::string field; std::getline(fields, field, ',');) {
        std::istringstream tokens(field);
        std::string token;
        bool empty = true;
        while (tokens >> token) {
            values.push_back(parseValue(token, values.size() + 1, where));
            empty = false;
        }
        if (empty && (!first_field || !fields.eof()))
            fail(where + ": value " + std::to_string(values.size() + 1) +
                 " is missing (nothing between two commas, or a comma at either end)");
        first_field = false;
    }
    if (!text.empty() && text.back() == ',')
        fail(where + ": value " + std::to_string(values.size() + 1) + " is missing (a comma at the end)");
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
