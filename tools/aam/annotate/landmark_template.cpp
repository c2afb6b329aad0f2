#include "landmark_template.h"

#include "aam_model.h"

#include "error.h"
#include "file_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace aam::annotate {

namespace {

using nlohmann::json;

constexpr int kMaxPoints = 1000;            // far more than any face scheme
constexpr std::size_t kMaxFileBytes = 1 << 20;

[[noreturn]] void bad(const std::string& origin, const std::string& what) { failAt(origin, 0, what); }

const json& member(const json& object, const char* key, const std::string& origin)
{
    auto it = object.find(key);
    if (it == object.end())
        bad(origin, std::string("missing \"") + key + "\"");
    return *it;
}

int pointIndex(const json& value, int count, const std::string& origin, const std::string& where)
{
    if (!value.is_number_integer())
        bad(origin, where + ": a point index must be a whole number, found " + value.dump());
    // Read as unsigned when it is one, so that 2^64 - 1 cannot wrap round to -1.
    const double i = value.is_number_unsigned() ? double(value.get<std::uint64_t>()) : double(value.get<std::int64_t>());
    if (i < 0 || i >= count)
        bad(origin, where + ": point index " + value.dump() + " outside 0.." + std::to_string(count - 1));
    return int(i);
}

std::vector<int> indexList(const json& value, std::size_t expected, int count, const std::string& origin,
                           const std::string& where)
{
    if (!value.is_array() || (expected && value.size() != expected) || (!expected && value.empty()))
        bad(origin, where + ": expected " + (expected ? std::to_string(expected) : std::string("a non-empty list of")) +
                        " point indices, found " + value.dump().substr(0, 80));
    std::vector<int> out;
    for (const auto& v : value)
        out.push_back(pointIndex(v, count, origin, where));
    return out;
}

void parsePoints(const json& doc, LandmarkTemplate& t, const std::string& origin)
{
    const json& points = member(doc, "points", origin);
    if (!points.is_array() || points.empty() || points.size() > kMaxPoints)
        bad(origin, "\"points\" must be a list of 1 to " + std::to_string(kMaxPoints) + " point names");
    for (const auto& p : points) {
        if (!p.is_string())
            bad(origin, "\"points\": every point name must be a string, found " + p.dump().substr(0, 80));
        t.point_names.push_back(p.get<std::string>());
    }
}

void parseGroups(const json& doc, LandmarkTemplate& t, const std::string& origin)
{
    if (!doc.contains("groups"))
        return;
    const json& groups = doc["groups"];
    if (!groups.is_array())
        bad(origin, "\"groups\" must be a list");
    for (std::size_t g = 0; g < groups.size(); ++g) {
        const std::string where = "group " + std::to_string(g);
        if (!groups[g].is_object())
            bad(origin, where + " must be an object with \"name\" and \"points\"");
        PointGroup group;
        const json& name = member(groups[g], "name", origin);
        if (!name.is_string())
            bad(origin, where + ": \"name\" must be a string");
        group.name = name.get<std::string>();
        group.points = indexList(member(groups[g], "points", origin), 0, t.pointCount(), origin, where);
        if (groups[g].contains("closed")) {
            if (!groups[g]["closed"].is_boolean())
                bad(origin, where + ": \"closed\" must be true or false");
            group.closed = groups[g]["closed"].get<bool>();
        }
        t.groups.push_back(std::move(group));
    }
}

void parseLinesAndTriangles(const json& doc, LandmarkTemplate& t, const std::string& origin)
{
    if (doc.contains("lines")) {
        if (!doc["lines"].is_array())
            bad(origin, "\"lines\" must be a list of [a, b] pairs");
        for (std::size_t i = 0; i < doc["lines"].size(); ++i) {
            auto ab = indexList(doc["lines"][i], 2, t.pointCount(), origin, "line " + std::to_string(i));
            t.lines.emplace_back(ab[0], ab[1]);
        }
    }
    if (doc.contains("triangles")) {
        if (!doc["triangles"].is_array())
            bad(origin, "\"triangles\" must be a list of [a, b, c] triples");
        for (std::size_t i = 0; i < doc["triangles"].size(); ++i) {
            auto abc = indexList(doc["triangles"][i], 3, t.pointCount(), origin, "triangle " + std::to_string(i));
            t.triangles.push_back({abc[0], abc[1], abc[2]});
        }
    }
}

void parseMeanShape(const json& doc, LandmarkTemplate& t, const std::string& origin)
{
    if (!doc.contains("mean_shape"))
        return;
    const json& mean = doc["mean_shape"];
    if (!mean.is_array() || int(mean.size()) != t.pointCount())
        bad(origin, "\"mean_shape\" must hold one [x, y] per point (" + std::to_string(t.pointCount()) + ")");
    Shape s(2 * t.pointCount());
    for (int i = 0; i < t.pointCount(); ++i) {
        const json& p = mean[std::size_t(i)];
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
            bad(origin, "\"mean_shape\" point " + std::to_string(i) + " must be [x, y], found " + p.dump().substr(0, 80));
        s[2 * i] = p[0].get<double>();
        s[2 * i + 1] = p[1].get<double>();
    }
    t.mean_shape = toUnitBox(s, origin + " (mean_shape)");
}

}  // namespace

Shape toUnitBox(const Shape& shape, const std::string& origin)
{
    if (shape.size() < 4 || shape.size() % 2 != 0 || !shape.allFinite())
        bad(origin, "a shape needs at least two points with finite coordinates");
    const int n = pointCount(shape);
    double x0 = shape[0], x1 = shape[0], y0 = shape[1], y1 = shape[1];
    for (int i = 1; i < n; ++i) {
        x0 = std::min(x0, shape[2 * i]);
        x1 = std::max(x1, shape[2 * i]);
        y0 = std::min(y0, shape[2 * i + 1]);
        y1 = std::max(y1, shape[2 * i + 1]);
    }
    if (!(x1 - x0 > 0) || !(y1 - y0 > 0))
        bad(origin, "the shape has no width or no height");
    Shape out(shape.size());
    for (int i = 0; i < n; ++i) {
        out[2 * i] = (shape[2 * i] - x0) / (x1 - x0);
        out[2 * i + 1] = (shape[2 * i + 1] - y0) / (y1 - y0);
    }
    return out;
}

LandmarkTemplate parseTemplate(const std::string& text, const std::string& origin)
{
    json doc;
    try {
        doc = json::parse(text);
    } catch (const json::exception& e) {  // syntax errors, numbers out of range
        bad(origin, std::string("not valid JSON: ") + e.what());
    }
    if (!doc.is_object())
        bad(origin, "a template file holds one JSON object");
    LandmarkTemplate t;
    const json& name = member(doc, "name", origin);
    if (!name.is_string() || name.get<std::string>().empty())
        bad(origin, "\"name\" must be a non-empty string");
    t.name = name.get<std::string>();
    parsePoints(doc, t, origin);
    parseGroups(doc, t, origin);
    parseLinesAndTriangles(doc, t, origin);
    parseMeanShape(doc, t, origin);
    return t;
}

LandmarkTemplate loadTemplateFile(const std::string& path)
{
    std::error_code ec;
    auto size = std::filesystem::file_size(path, ec);
    if (ec)
        failAt(path, 0, "cannot read the template file: " + ec.message());
    if (size > kMaxFileBytes)
        failAt(path, 0, "template file larger than 1 MiB");
    return parseTemplate(readFileText(path), path);
}

LandmarkTemplate resolveTemplate(const std::string& name_or_file)
{
    const auto names = builtinTemplateNames();
    if (std::find(names.begin(), names.end(), name_or_file) != names.end())
        return builtinTemplate(name_or_file);
    if (!std::filesystem::exists(name_or_file))
        fail("--template: '" + name_or_file + "' is neither a built-in template (cootes58, ibug68) nor a file");
    return loadTemplateFile(name_or_file);
}

LandmarkTemplate templateForModel(const std::string& model_path, const std::string& name_or_file)
{
    const AamModel model = loadModel(model_path);
    LandmarkTemplate t = name_or_file.empty() ? builtinTemplate(model.pointCount() == 68 ? "ibug68" : "cootes58")
                                              : resolveTemplate(name_or_file);
    if (model.pointCount() != t.pointCount())
        failAt(model_path, 0, "the model has " + std::to_string(model.pointCount()) + " points, the template '" +
                                  t.name + "' " + std::to_string(t.pointCount()));
    t.mean_shape = toUnitBox(model.frame.mean_shape, model_path + " (mean shape)");
    return t;
}

json templateToJson(const LandmarkTemplate& t)
{
    json doc;
    doc["name"] = t.name;
    doc["points"] = t.point_names;
    doc["groups"] = json::array();
    for (const auto& g : t.groups)
        doc["groups"].push_back({{"name", g.name}, {"points", g.points}, {"closed", g.closed}});
    doc["lines"] = json::array();
    for (const auto& [a, b] : t.lines)
        doc["lines"].push_back({a, b});
    doc["triangles"] = json::array();
    for (const auto& tri : t.triangles)
        doc["triangles"].push_back({tri[0], tri[1], tri[2]});
    if (t.mean_shape.size() > 0) {
        doc["mean_shape"] = json::array();
        for (int i = 0; i < pointCount(t.mean_shape); ++i)
            doc["mean_shape"].push_back({t.mean_shape[2 * i], t.mean_shape[2 * i + 1]});
    } else {
        doc["mean_shape"] = nullptr;
    }
    return doc;
}

}  // namespace aam::annotate
