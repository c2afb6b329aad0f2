#include "aam_model.h"

#include "aamrt/crc32.h"
#include "aamrt/format.h"
#include "error.h"
#include "file_io.h"
#include "frame_limits.h"

#include <Eigen/LU>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

namespace aam {

// ---- synthesis ----

Mat AamModel::shapeFromC() const
{
    const Eigen::Index ts = shape.modes();
    return shape.basis * appearance.basis.topRows(ts) / shape_weight;
}

Mat AamModel::textureFromC() const
{
    const Eigen::Index ts = shape.modes(), tg = texture.modes();
    return texture.basis * appearance.basis.middleRows(ts, tg);
}

Vec AamModel::shapeFor(const Vec& c) const
{
    const Eigen::Index ts = shape.modes();
    return shape.mean + shape.basis * (appearance.basis.topRows(ts) * c) / shape_weight;
}

Vec AamModel::textureFor(const Vec& c) const
{
    const Eigen::Index ts = shape.modes(), tg = texture.modes();
    return texture.mean + texture.basis * (appearance.basis.middleRows(ts, tg) * c);
}

Vec AamModel::appearanceSd() const
{
    return appearance.variances.array().sqrt();
}

// ---- file format ----
//
// "AAMMODEL", u32 format version, u32 record count, records, u32 CRC-32 of all bytes before it.
// A record: u32 name length, name, u32 kind (1 f64 matrix, 2 i32 matrix, 3 text), u64 rows,
// u64 cols, then rows*cols values row-major (text: rows bytes). Little-endian throughout.

namespace {

constexpr char kMagic[8] = {'A', 'A', 'M', 'M', 'O', 'D', 'E', 'L'};
enum Kind : std::uint32_t { kF64 = 1, kI32 = 2, kText = 3 };

static_assert(std::endian::native == std::endian::little, "model files are little-endian; add byte swapping");

class Writer {
public:
    void raw(const void* p, std::size_t n)
    {
        const auto* b = static_cast<const std::uint8_t*>(p);
        bytes.insert(bytes.end(), b, b + n);
    }
    template <class T>
    void value(T v) { raw(&v, sizeof v); }

    void header(const std::string& name, Kind kind, std::uint64_t rows, std::uint64_t cols)
    {
        value(std::uint32_t(name.size()));
        raw(name.data(), name.size());
        value(std::uint32_t(kind));
        value(rows);
        value(cols);
        ++records;
    }
    void matrix(const std::string& name, const Mat& m)
    {
        header(name, kF64, std::uint64_t(m.rows()), std::uint64_t(m.cols()));
        for (Eigen::Index r = 0; r < m.rows(); ++r)
            for (Eigen::Index c = 0; c < m.cols(); ++c)
                value(m(r, c));
    }
    void vector(const std::string& name, const Vec& v) { matrix(name, Mat(v)); }
    void scalar(const std::string& name, double v) { matrix(name, Mat::Constant(1, 1, v)); }
    void triangles(const std::string& name, const std::vector<Triangle>& t)
    {
        header(name, kI32, t.size(), 3);
        for (const auto& tri : t)
            for (int v : tri)
                value(std::int32_t(v));
    }
    void pairs(const std::string& name, const std::vector<std::pair<int, int>>& p)
    {
        header(name, kI32, p.size(), 2);
        for (const auto& [a, b] : p)
            value(std::int32_t(a)), value(std::int32_t(b));
    }
    void text(const std::string& name, const std::string& s)
    {
        header(name, kText, s.size(), 1);
        raw(s.data(), s.size());
    }

    std::vector<std::uint8_t> bytes;
    std::uint32_t records = 0;
};

struct Record {
    Kind kind;
    std::uint64_t rows, cols;
    const std::uint8_t* data;
};

// What a model file's first bytes say against it, or nothing: an exported device model gets
// told apart from a file that is no model at all, since the two are easy to mix up.
void checkModelMagic(const std::string& path, const std::uint8_t* head, std::size_t size)
{
    namespace q = aamrt::format;
    if (size >= sizeof q::kMagic && std::memcmp(head, q::kMagic, sizeof q::kMagic) == 0)
        failAt(path, 0, "this is an exported device model (.aamq); give the trainer's .aam");
    if (size < sizeof kMagic || std::memcmp(head, kMagic, sizeof kMagic) != 0)
        failAt(path, 0, "not an aam model file (no AAMMODEL header)");
}

class Reader {
public:
    Reader(std::string path, const std::vector<std::uint8_t>& bytes) : path_(std::move(path)), bytes_(bytes) {}

    void parse()
    {
        checkModelMagic(path_, bytes_.data(), bytes_.size());
        if (bytes_.size() < sizeof kMagic + 12)
            failAt(path_, 0, "truncated: shorter than a model file's header");
        std::uint32_t stored_crc;
        std::memcpy(&stored_crc, bytes_.data() + bytes_.size() - 4, 4);
        if (aamrt::crc32(bytes_.data(), bytes_.size() - 4) != stored_crc)
            failAt(path_, 0, "checksum mismatch: the file is damaged or truncated");
        pos_ = sizeof kMagic;
        std::uint32_t version = take<std::uint32_t>("format version");
        if (version != AamModel::kFormatVersion)
            failAt(path_, 0, "model format version " + std::to_string(version) + " is not supported (this build reads " +
                                 std::to_string(AamModel::kFormatVersion) + ")");
        std::uint32_t count = take<std::uint32_t>("record count");
        const std::size_t end = bytes_.size() - 4;
        for (std::uint32_t i = 0; i < count; ++i) {
            std::uint32_t name_len = take<std::uint32_t>("record name length");
            need(name_len, "record name");
            std::string name(reinterpret_cast<const char*>(bytes_.data() + pos_), name_len);
            pos_ += name_len;
            Record r;
            r.kind = Kind(take<std::uint32_t>("record kind"));
            r.rows = take<std::uint64_t>("record rows");
            r.cols = take<std::uint64_t>("record cols");
            r.data = bytes_.data() + pos_;
            pos_ += recordBytes(name, r, end - pos_);
            records_[name] = r;
        }
        if (pos_ != end)
            failAt(path_, 0, "trailing bytes after the last record");
    }

    const Record& get(const std::string& name, Kind kind) const
    {
        auto it = records_.find(name);
        if (it == records_.end())
            failAt(path_, 0, "missing record '" + name + "'");
        if (it->second.kind != kind)
            failAt(path_, 0, "record '" + name + "' has the wrong kind");
        return it->second;
    }
    Mat matrix(const std::string& name, Eigen::Index rows = -1, Eigen::Index cols = -1) const
    {
        const Record& r = get(name, kF64);
        if ((rows >= 0 && Eigen::Index(r.rows) != rows) || (cols >= 0 && Eigen::Index(r.cols) != cols))
            failAt(path_, 0, "record '" + name + "' is " + std::to_string(r.rows) + "x" + std::to_string(r.cols) +
                                 ", expected " + std::to_string(rows) + "x" + std::to_string(cols));
        Mat m(Eigen::Index(r.rows), Eigen::Index(r.cols));
        for (Eigen::Index i = 0; i < m.rows(); ++i)
            for (Eigen::Index j = 0; j < m.cols(); ++j) {
                double v;
                std::memcpy(&v, r.data + 8 * (std::size_t(i) * r.cols + std::size_t(j)), 8);
                if (!std::isfinite(v))
                    failAt(path_, 0, "record '" + name + "' holds a value that is not finite");
                m(i, j) = v;
            }
        return m;
    }
    Vec vector(const std::string& name, Eigen::Index size = -1) const { return matrix(name, size, 1).col(0); }
    double scalar(const std::string& name) const { return matrix(name, 1, 1)(0, 0); }
    // An i32 record of `cols` columns whose values index one of `count` things (`what`).
    std::vector<std::int32_t> indices(const std::string& name, std::uint64_t cols, int count, const char* what) const
    {
        const Record& r = get(name, kI32);
        if (r.cols != cols)
            failAt(path_, 0, "record '" + name + "' must have " + std::to_string(cols) + " columns");
        std::vector<std::int32_t> values(std::size_t(r.rows * r.cols));
        for (std::size_t i = 0; i < values.size(); ++i) {
            std::memcpy(&values[i], r.data + 4 * i, 4);
            if (values[i] < 0 || values[i] >= count)
                failAt(path_, 0, "record '" + name + "' refers to " + what + " " + std::to_string(values[i]) + " of " +
                                     std::to_string(count));
        }
        return values;
    }
    std::vector<Triangle> triangles(const std::string& name, int vertex_count) const
    {
        const std::vector<std::int32_t> v = indices(name, 3, vertex_count, "vertex");
        std::vector<Triangle> t(v.size() / 3);
        for (std::size_t i = 0; i < t.size(); ++i)
            t[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
        return t;
    }
    bool has(const std::string& name) const { return records_.count(name) > 0; }
    // Whether any record's name starts with `prefix` (a section of the file).
    bool hasSection(const std::string& prefix) const
    {
        auto it = records_.lower_bound(prefix);
        return it != records_.end() && it->first.rfind(prefix, 0) == 0;
    }
    std::string text(const std::string& name) const
    {
        const Record& r = get(name, kText);
        return std::string(reinterpret_cast<const char*>(r.data), r.rows);
    }
    [[noreturn]] void invalid(const std::string& what) const { failAt(path_, 0, what); }

private:
    // The bytes a record's values take, checked against the `left` bytes before the checksum.
    // An empty record (a zero side) holds no bytes, so its other side is bounded on its own: it
    // must not carry an absurd size into the readers (a text record is one column of bytes;
    // the text reader reads `rows` of them, so it may have no other shape).
    std::size_t recordBytes(const std::string& name, const Record& r, std::size_t left) const
    {
        const std::uint64_t element = r.kind == kF64 ? 8 : r.kind == kI32 ? 4 : r.kind == kText ? 1 : 0;
        if (element == 0)
            failAt(path_, 0, "record '" + name + "' has an unknown kind");
        if (r.kind == kText && r.cols != 1)
            failAt(path_, 0, "text record '" + name + "' has " + std::to_string(r.cols) + " columns (must be 1)");
        constexpr std::uint64_t kMaxEmptySide = std::uint64_t(1) << 31;
        const bool empty = r.rows == 0 || r.cols == 0;
        if (empty ? std::max(r.rows, r.cols) > kMaxEmptySide : r.rows > left / r.cols / element)
            failAt(path_, 0, "record '" + name + "' is larger than the file");
        return std::size_t(r.rows * r.cols * element);
    }
    void need(std::size_t n, const char* what)
    {
        if (n > bytes_.size() - 4 - pos_)
            failAt(path_, 0, std::string("truncated while reading the ") + what);
    }
    template <class T>
    T take(const char* what)
    {
        need(sizeof(T), what);
        T v;
        std::memcpy(&v, bytes_.data() + pos_, sizeof v);
        pos_ += sizeof v;
        return v;
    }

    std::string path_;
    const std::vector<std::uint8_t>& bytes_;
    std::size_t pos_ = 0;
    std::map<std::string, Record> records_;
};

std::string joinNames(const std::vector<NamedParams>& list)
{
    std::string s;
    for (const auto& p : list)
        s += p.name + "\n";
    return s;
}

Mat stackParams(const std::vector<NamedParams>& list, Eigen::Index modes)
{
    Mat m(Eigen::Index(list.size()), modes);
    for (std::size_t i = 0; i < list.size(); ++i)
        m.row(Eigen::Index(i)) = list[i].c.transpose();
    return m;
}

std::vector<NamedParams> unstackParams(const Reader& in, const std::string& prefix, Eigen::Index modes)
{
    std::istringstream names(in.text(prefix + ".names"));
    std::vector<NamedParams> list;
    for (std::string name; std::getline(names, name);)
        list.push_back({name, Vec()});
    Mat c = in.matrix(prefix + ".c", Eigen::Index(list.size()), modes);
    for (std::size_t i = 0; i < list.size(); ++i)
        list[i].c = c.row(Eigen::Index(i)).transpose();
    return list;
}

void writeLinear(Writer& w, const std::string& prefix, const LinearModel& m)
{
    w.vector(prefix + ".mean", m.mean);
    w.matrix(prefix + ".basis", m.basis);
    w.vector(prefix + ".variances", m.variances);
    w.vector(prefix + ".all_variances", m.all_variances);
}

LinearModel readLinear(const Reader& in, const std::string& prefix, Eigen::Index dimension)
{
    LinearModel m;
    m.mean = in.vector(prefix + ".mean", dimension);
    m.basis = in.matrix(prefix + ".basis", dimension);
    m.variances = in.vector(prefix + ".variances", m.basis.cols());
    m.all_variances = in.vector(prefix + ".all_variances");
    if ((m.variances.array() <= 0).any())
        in.invalid("record '" + prefix + ".variances' holds a variance that is not positive");
    return m;
}

// The 3D shape section (docs/model.md): written only when the model has one, after every 2D
// record, so that a 2D model's file is byte for byte what it was before 3D existed.
void writeShape3d(Writer& w, const Shape3dModel& s)
{
    w.scalar("shape3d.version", Shape3dModel::kVersion);
    w.matrix("shape3d.mean", s.mean);
    w.matrix("shape3d.modes", s.modes);
    w.vector("shape3d.mode_sd", s.mode_sd);
    w.pairs("shape3d.mirror", s.mirror);
    w.matrix("shape3d.reference_rotation", s.reference_rotation);
    w.vector("shape3d.reference_offset", s.reference_offset);
    Mat fit(1, 4);
    fit << s.rms_px, s.rigid_rms_px, s.depth_condition, s.symmetric ? 1 : 0;
    w.matrix("shape3d.fit", fit);
    w.scalar("shape3d.fit_weight", s.fit_weight);
    if (s.mirror_yaw_deg >= 0) {
        Mat mirror_check(1, 2);
        mirror_check << s.mirror_yaw_deg, s.mirror_roll_deg;
        w.matrix("shape3d.mirror_check", mirror_check);
    }
    if (s.c_per_degree.size() > 0)
        w.matrix("shape3d.c_per_degree", s.c_per_degree);
    std::string names;
    Mat sources(Eigen::Index(s.sources.size()), 2);
    for (std::size_t i = 0; i < s.sources.size(); ++i) {
        names += s.sources[i].name + "\n";
        sources.row(Eigen::Index(i)) << s.sources[i].views, s.sources[i].rms_px;
    }
    w.text("shape3d.sources.names", names);
    w.matrix("shape3d.sources.fit", sources);
}

std::string number(double v)
{
    std::ostringstream s;
    s << v;
    return s.str();
}

std::vector<std::pair<int, int>> readMirror(const Reader& in, int n)
{
    const std::vector<std::int32_t> v = in.indices("shape3d.mirror", 2, n, "point");
    if (v.size() != 2 * std::size_t(n))
        in.invalid("record 'shape3d.mirror' has " + std::to_string(v.size() / 2) + " pairs for " + std::to_string(n) +
                   " points");
    std::vector<std::pair<int, int>> pairs;
    for (int i = 0; i < n; ++i) {
        const int self = v[2 * std::size_t(i)], partner = v[2 * std::size_t(i) + 1];
        // Every point once, in order, and its partner's partner itself: a swap of the numbering.
        if (self != i || v[2 * std::size_t(partner) + 1] != i)
            in.invalid("record 'shape3d.mirror' is not a left-right swap of the points (at point " + std::to_string(i) +
                       ")");
        pairs.emplace_back(self, partner);
    }
    return pairs;
}

std::vector<Shape3dSource> readSources(const Reader& in)
{
    std::istringstream names(in.text("shape3d.sources.names"));
    std::vector<Shape3dSource> sources;
    for (std::string name; std::getline(names, name);)
        sources.push_back({name, 0, 0});
    if (sources.empty())
        in.invalid("the 3D shape section names no views it came from ('shape3d.sources.names')");
    const Mat fit = in.matrix("shape3d.sources.fit", Eigen::Index(sources.size()), 2);
    for (std::size_t i = 0; i < sources.size(); ++i) {
        const double views = fit(Eigen::Index(i), 0), rms = fit(Eigen::Index(i), 1);
        if (!(views >= 1 && views <= 1e9 && views == std::floor(views)) || !(rms >= 0))
            in.invalid("record 'shape3d.sources.fit' holds an implausible view count or error");
        sources[i].views = int(views);
        sources[i].rms_px = rms;
    }
    return sources;
}

// An empty Shape3dModel when the file has no 3D section; otherwise every record of it, checked.
Shape3dModel readShape3d(const Reader& in, int n, Eigen::Index appearance_modes)
{
    Shape3dModel s;
    if (!in.hasSection("shape3d."))
        return s;
    if (!in.has("shape3d.version"))
        in.invalid("the 3D shape section has no 'shape3d.version' record");
    const double version = in.scalar("shape3d.version");
    if (version != Shape3dModel::kVersion)
        in.invalid("the 3D shape section is version " + number(version) + "; this build reads version " +
                   std::to_string(Shape3dModel::kVersion));
    s.mean = in.matrix("shape3d.mean", 3, n);
    s.modes = in.matrix("shape3d.modes", 3 * Eigen::Index(n));
    s.mode_sd = in.vector("shape3d.mode_sd", s.modes.cols());
    if ((s.mode_sd.array() < 0).any())
        in.invalid("record 'shape3d.mode_sd' holds a negative sd");
    s.mirror = readMirror(in, n);
    s.reference_rotation = in.matrix("shape3d.reference_rotation", 3, 3);
    const Eigen::Matrix3d& r = s.reference_rotation;
    if (!((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 && r.determinant() > 0))
        in.invalid("record 'shape3d.reference_rotation' is not a rotation");
    s.reference_offset = in.vector("shape3d.reference_offset", 2);
    const Mat fit = in.matrix("shape3d.fit", 1, 4);
    if (!(fit(0, 0) >= 0 && fit(0, 1) >= 0 && fit(0, 2) >= 0 && fit(0, 2) <= 1 && (fit(0, 3) == 0 || fit(0, 3) == 1)))
        in.invalid("record 'shape3d.fit' holds an implausible error, condition or flag");
    s.rms_px = fit(0, 0);
    s.rigid_rms_px = fit(0, 1);
    s.depth_condition = fit(0, 2);
    s.symmetric = fit(0, 3) == 1;
    // Files written before the record existed: their fits had the constraint off.
    if (in.has("shape3d.fit_weight")) {
        s.fit_weight = in.scalar("shape3d.fit_weight");
        if (!(s.fit_weight >= 0 && s.fit_weight <= Shape3dModel::kMaxFitWeight))
            in.invalid("record 'shape3d.fit_weight' is not a weight from 0 to " + number(Shape3dModel::kMaxFitWeight));
    }
    if (in.has("shape3d.mirror_check")) {
        const Mat mirror_check = in.matrix("shape3d.mirror_check", 1, 2);
        if (!(mirror_check(0, 0) >= 0 && mirror_check(0, 0) <= 360 && mirror_check(0, 1) >= 0 &&
              mirror_check(0, 1) <= 360))
            in.invalid("record 'shape3d.mirror_check' holds angles outside 0-360 degrees");
        s.mirror_yaw_deg = mirror_check(0, 0);
        s.mirror_roll_deg = mirror_check(0, 1);
    }
    // Files written before it: the expression is not learnt apart (pose3d::hasCByAngles).
    if (in.has("shape3d.c_per_degree")) {
        s.c_per_degree = in.matrix("shape3d.c_per_degree", appearance_modes, 3);
        if (!(s.c_per_degree.array().abs() <= Shape3dModel::kMaxCPerDegree).all())
            in.invalid("record 'shape3d.c_per_degree' holds a slope beyond " +
                       number(Shape3dModel::kMaxCPerDegree));
    }
    s.sources = readSources(in);
    return s;
}

}  // namespace

double Shape3dModel::depthOverWidth() const
{
    if (empty())
        return 0;
    const double width = mean.row(0).maxCoeff() - mean.row(0).minCoeff();
    return width > 0 ? (mean.row(2).maxCoeff() - mean.row(2).minCoeff()) / width : 0;
}

int Shape3dModel::viewCount() const
{
    int views = 0;
    for (const Shape3dSource& s : sources)
        views += s.views;
    return views;
}

void saveModel(const std::string& path, const AamModel& model)
{
    Writer w;
    w.raw(kMagic, sizeof kMagic);
    w.value(std::uint32_t(AamModel::kFormatVersion));
    const std::size_t count_at = w.bytes.size();
    w.value(std::uint32_t(0));
    const ReferenceFrame& f = model.frame;
    Mat meta(1, 5);
    meta << model.channels, f.width, f.height, f.sampling == Sampling::Dense ? 0 : 1, f.subdivisions;
    w.matrix("meta", meta);
    w.vector("frame.mean_shape", f.mean_shape);
    w.triangles("frame.triangles", f.triangles);
    Mat samples(Eigen::Index(f.samples.size()), 6);
    for (std::size_t i = 0; i < f.samples.size(); ++i) {
        const auto& s = f.samples[i];
        samples.row(Eigen::Index(i)) << s.triangle, s.w0, s.w1, s.w2, s.x, s.y;
    }
    w.matrix("frame.samples", samples);
    w.triangles("frame.sample_triangles", f.sample_triangles);
    w.vector("point_weights", model.point_weights);
    writeLinear(w, "shape", model.shape);
    writeLinear(w, "texture", model.texture);
    writeLinear(w, "appearance", model.appearance);
    w.scalar("shape_weight", model.shape_weight);
    w.scalar("alpha", model.alpha);
    w.scalar("beta", model.beta);
    w.text("training.names", joinNames(model.training_params));
    w.matrix("training.c", stackParams(model.training_params, model.appearanceModes()));
    w.text("expressions.names", joinNames(model.expressions));
    w.matrix("expressions.c", stackParams(model.expressions, model.appearanceModes()));
    if (!model.shape3d.empty())
        writeShape3d(w, model.shape3d);
    std::memcpy(w.bytes.data() + count_at, &w.records, 4);
    std::uint32_t crc = aamrt::crc32(w.bytes.data(), w.bytes.size());
    w.value(crc);
    writeFileAtomic(path, w.bytes);
}

AamModel loadModel(const std::string& path)
{
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        failAt(path, 0, "is a folder, not a model file");
    // The header first: a large file that is no model (1 GB of zeros) is refused before it is read.
    const std::vector<std::uint8_t> head = readFileBytes(path, sizeof kMagic);
    checkModelMagic(path, head.data(), head.size());
    return parseModel(readFileBytes(path), path);
}

AamModel parseModel(const std::vector<std::uint8_t>& bytes, const std::string& path)
{
    Reader in(path, bytes);
    in.parse();
    AamModel m;
    Mat meta = in.matrix("meta", 1, 5);
    // Checked as doubles first: converting an out-of-range double to int is undefined.
    auto whole = [&](int k, double low, double high) {
        double v = meta(0, k);
        if (!(v >= low && v <= high && v == std::floor(v)))
            in.invalid("implausible model dimensions in 'meta'");
        return int(v);
    };
    m.channels = whole(0, 1, 3);
    ReferenceFrame& f = m.frame;
    f.width = whole(1, 1, 16384);
    f.height = whole(2, 1, 16384);
    f.sampling = whole(3, 0, 1) == 0 ? Sampling::Dense : Sampling::Subdivide;
    f.subdivisions = whole(4, 0, 12);
    if (m.channels == 2)
        in.invalid("implausible model dimensions in 'meta'");
    f.mean_shape = in.vector("frame.mean_shape");
    const int n = int(f.mean_shape.size() / 2);
    if (n < 3 || f.mean_shape.size() % 2)
        in.invalid("the mean shape must have at least 3 points");
    f.triangles = in.triangles("frame.triangles", n);
    Mat samples = in.matrix("frame.samples", -1, 6);
    f.samples.resize(std::size_t(samples.rows()));
    for (std::size_t i = 0; i < f.samples.size(); ++i) {
        auto r = samples.row(Eigen::Index(i));
        if (r(0) < 0 || r(0) >= double(f.triangles.size()))
            in.invalid("sample " + std::to_string(i) + " refers to a triangle that does not exist");
        f.samples[i] = SamplePoint{int(r(0)), r(1), r(2), r(3), r(4), r(5)};
    }
    f.sample_triangles = in.triangles("frame.sample_triangles", int(f.samples.size()));
    if (const std::string problem = frameSizeProblem(f); !problem.empty())
        in.invalid(problem);
    m.point_weights = in.vector("point_weights", n);
    m.shape = readLinear(in, "shape", 2 * n);
    m.texture = readLinear(in, "texture", Eigen::Index(f.samples.size()) * m.channels);
    m.appearance = readLinear(in, "appearance", m.shape.modes() + m.texture.modes());
    m.shape_weight = in.scalar("shape_weight");
    if (!(m.shape_weight > 0))
        in.invalid("shape_weight must be positive");
    m.alpha = in.scalar("alpha");
    m.beta = in.scalar("beta");
    m.training_params = unstackParams(in, "training", m.appearanceModes());
    m.expressions = unstackParams(in, "expressions", m.appearanceModes());
    m.shape3d = readShape3d(in, n, m.appearanceModes());
    return m;
}

}  // namespace aam
