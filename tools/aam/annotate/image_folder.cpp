#include "image_folder.h"

#include "error.h"
#include "file_io.h"
#include "image_header.h"
#include "shape_check.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

namespace aam::annotate {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kDraftFolder = ".aam-annotate";

std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

[[noreturn]] void refuse(int status, const std::string& message) { throw RequestError{status, message}; }

// Whether `s` is well-formed UTF-8 (no overlong forms, surrogates or values past U+10FFFF): the
// only names the page can receive in JSON and send back in a URL.
bool isUtf8(const std::string& s)
{
    for (std::size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        const int extra = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;
        if (extra < 0 || s.size() - i <= std::size_t(extra))
            return false;
        std::uint32_t code = extra == 0 ? c : c & (0x3F >> extra);
        for (int k = 1; k <= extra; ++k) {
            const unsigned char next = static_cast<unsigned char>(s[i + std::size_t(k)]);
            if ((next >> 6) != 0x2)
                return false;
            code = code << 6 | (next & 0x3F);
        }
        static const std::uint32_t kSmallest[4] = {0, 0x80, 0x800, 0x10000};
        if (code < kSmallest[extra] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF))
            return false;
        i += std::size_t(extra) + 1;
    }
    return true;
}

// A name as it can be printed: bytes that are not UTF-8 shown as \xNN.
std::string printable(const std::string& name)
{
    std::string out;
    char hex[8];
    for (unsigned char c : name) {
        if (c < 0x80 && c >= 0x20) {
            out += char(c);
        } else {
            std::snprintf(hex, sizeof hex, "\\x%02X", c);
            out += hex;
        }
    }
    return out;
}

// A plain file name: no separators, no "." or "..", not hidden, no control characters, UTF-8.
bool isPlainName(const std::string& name)
{
    if (name.empty() || name.size() > 255 || name[0] == '.' || !isUtf8(name))
        return false;
    return std::none_of(name.begin(), name.end(), [](unsigned char c) { return c == '/' || c == '\\' || c < 0x20; });
}

bool isInside(const fs::path& real, const fs::path& root)
{
    auto r = real.begin();
    for (auto it = root.begin(); it != root.end(); ++it, ++r)
        if (r == real.end() || *r != *it)
            return false;
    return true;
}

int countOf(const EditPoints& points)
{
    return int(std::count_if(points.begin(), points.end(), [](const auto& p) { return p.has_value(); }));
}

EditPoints fromShape(const Shape& s)
{
    EditPoints out;
    for (int i = 0; i < pointCount(s); ++i)
        out.push_back(PointXY{s[2 * i], s[2 * i + 1]});
    return out;
}

json draftJson(const EditPoints& points)
{
    json list = json::array();
    for (const auto& p : points)
        list.push_back(p ? json::array({p->x, p->y}) : json(nullptr));
    return {{"points", list}};
}

EditPoints parseDraft(const std::string& text, int count)
{
    json doc = json::parse(text);  // parse errors are caught by the caller
    const json& list = doc.at("points");
    if (!list.is_array() || int(list.size()) != count)
        throw std::runtime_error("wrong point count");
    EditPoints out;
    for (const auto& p : list) {
        if (p.is_null())
            out.emplace_back();
        else
            out.push_back(PointXY{p.at(0).get<double>(), p.at(1).get<double>()});
    }
    return out;
}

}  // namespace

const char* markStateName(MarkState s)
{
    switch (s) {
    case MarkState::None: return "none";
    case MarkState::Partial: return "partial";
    case MarkState::Done: return "done";
    case MarkState::Implausible: return "implausible";
    }
    return "none";
}

bool isImageName(const std::string& name)
{
    static const char* const kExtensions[] = {".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".pgm", ".tif", ".tiff", ".webp"};
    const std::string ext = lower(fs::path(name).extension().string());
    return std::any_of(std::begin(kExtensions), std::end(kExtensions), [&](const char* e) { return ext == e; });
}

ImageFolder::ImageFolder(const fs::path& dir, int template_points, Shape template_mean)
    : template_points_(template_points), template_mean_(std::move(template_mean))
{
    if (template_mean_.size() != 2 * template_points_)
        template_mean_.resize(0);
    std::error_code ec;
    root_ = fs::canonical(dir, ec);
    if (ec || !fs::is_directory(root_))
        failAt(dir.string(), 0, "not a folder of photos" + (ec ? ": " + ec.message() : std::string()));
}

std::optional<fs::path> ImageFolder::existingInside(const fs::path& p) const
{
    std::error_code ec;
    fs::path real = fs::canonical(p, ec);
    if (ec)
        return std::nullopt;
    if (!isInside(real, root_))
        refuse(403, p.filename().string() + " leads out of the folder");
    return real;
}

fs::path ImageFolder::imagePath(const std::string& name) const
{
    if (!isPlainName(name) || !isImageName(name))
        refuse(400, "not an image name inside the folder: '" + name + "'");
    auto real = existingInside(root_ / name);
    if (!real || !fs::is_regular_file(*real))
        refuse(404, "no image '" + name + "' in the folder");
    return *real;
}

fs::path ImageFolder::siblingPath(const std::string& name, const char* extension) const
{
    return root_ / fs::path(name).replace_extension(extension);
}

fs::path ImageFolder::draftPath(const std::string& name) const { return root_ / kDraftFolder / (name + ".json"); }

bool ImageFolder::draftFolderIsLink() const
{
    std::error_code ec;
    return fs::is_symlink(fs::symlink_status(root_ / kDraftFolder, ec));
}

void ImageFolder::requireOwnDraftFolder() const
{
    // A link could lead anywhere: saving removes NAME.json from the draft folder, which through
    // a link would delete a file outside DIR.
    if (draftFolderIsLink())
        refuse(403, std::string(kDraftFolder) + " in the folder is a symbolic link; drafts are only kept in a real "
                    "folder there (remove the link)");
}

std::vector<ImageInfo> ImageFolder::list() const
{
    std::vector<ImageInfo> out;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(root_, ec)) {
        const std::string name = entry.path().filename().string();
        if (!isUtf8(name) && isImageName(name))
            noteSkipped(name, "its name is not valid UTF-8 (rename it to list it)");
        if (!isPlainName(name) || !isImageName(name))
            continue;
        try {
            imagePath(name);  // regular file, inside the folder
        } catch (const RequestError&) {
            continue;
        }
        ImageInfo info{name, MarkState::None, ""};
        info.state = stateOf(name, info.source);
        out.push_back(std::move(info));
    }
    if (ec)
        failAt(root_.string(), 0, "cannot list the folder: " + ec.message());
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    return out;
}

void ImageFolder::noteSkipped(const std::string& name, const std::string& why) const
{
    std::lock_guard lock(mutex_);
    if (noted_.insert(name).second)
        std::cerr << "aam annotate: note: skipping " << printable(name) << ": " << why << "\n";
}

MarkState ImageFolder::stateOf(const std::string& name, std::string& source) const
{
    std::error_code ec;
    if (draftIsCurrent(name)) {
        source = "draft";
        return MarkState::Partial;
    }
    for (const char* ext : {".pts", ".asf"}) {
        fs::path p = siblingPath(name, ext);
        if (!fs::exists(p, ec))
            continue;
        source = ext + 1;
        try {
            auto real = existingInside(p);
            // .asf coordinates are relative: the shape is only scaled, which the check ignores.
            Shape s = readLandmarks(real->string(), 1000, 1000);
            return pointCount(s) == template_points_ ? judged(s) : MarkState::Partial;
        } catch (...) {
            return MarkState::Partial;  // unreadable or leading out: needs the user's attention
        }
    }
    return MarkState::None;
}

MarkState ImageFolder::judged(const Shape& shape) const
{
    if (template_mean_.size() == 0)
        return MarkState::Done;
    return procrustesDistance(shape, template_mean_) > kImplausibleDistance ? MarkState::Implausible : MarkState::Done;
}

bool ImageFolder::draftIsCurrent(const std::string& name) const
{
    std::error_code ec;
    if (draftFolderIsLink() || !fs::exists(draftPath(name), ec))
        return false;
    const auto draft_time = fs::last_write_time(draftPath(name), ec);
    for (const char* ext : {".pts", ".asf"}) {
        std::error_code missing;
        const auto saved_time = fs::last_write_time(siblingPath(name, ext), missing);
        if (!missing)
            return !ec && draft_time >= saved_time;
    }
    return true;
}

std::vector<MarkedPhoto> ImageFolder::markedPhotos() const
{
    std::vector<MarkedPhoto> out;
    for (const ImageInfo& info : list()) {
        std::string source;
        // The saved file's state, even while a draft is being edited over it.
        if (info.state == MarkState::Partial && info.source == "draft") {
            bool saved_done = false;
            for (const char* ext : {".pts", ".asf"}) {
                std::error_code ec;
                const fs::path p = siblingPath(info.name, ext);
                if (!fs::exists(p, ec))
                    continue;
                try {
                    Shape s = readLandmarks(existingInside(p)->string(), 1000, 1000);
                    saved_done = pointCount(s) == template_points_ && judged(s) == MarkState::Done;
                    source = ext + 1;
                } catch (...) {
                }
                break;
            }
            if (!saved_done)
                continue;
        } else if (info.state == MarkState::Done) {
            source = info.source;
        } else {
            continue;
        }
        out.push_back({info.name, imagePath(info.name), siblingPath(info.name, source == "asf" ? ".asf" : ".pts")});
    }
    return out;
}

namespace {

// What the annotator takes: the browser, the pyramid and the fitter all hold the whole photo.
constexpr long long kMaxImageSide = 16384;
constexpr long long kMaxImagePixels = 50'000'000;

// Refuses (422) a photo whose header claims more pixels than the annotator takes, before
// anything decodes it (OpenCV's own limit is an assertion, a 500 quoting its source).
void refuseHuge(const fs::path& path, const std::string& name)
{
    // The header's size (model/image_header.h, as the trainer reads it), without decoding.
    const std::optional<cv::Size> size = imageSizeFromHeader(path.string());
    if (!size)
        return;
    const long long width = size->width, height = size->height;
    if (width > kMaxImageSide || height > kMaxImageSide || width * height > kMaxImagePixels)
        refuse(422, "the photo '" + name + "' is " + std::to_string(width) + "x" + std::to_string(height) +
                        " pixels: the annotator takes photos up to " + std::to_string(kMaxImageSide) +
                        " pixels a side and " + std::to_string(kMaxImagePixels / 1'000'000) +
                        " megapixels; scale it down to annotate it");
}

// OpenCV's decoders throw on what they refuse (sizes beyond their own limits among it).
cv::Mat decode(const fs::path& path, const std::string& name)
{
    cv::Mat image;
    try {
        image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
        image.release();
    }
    if (image.empty())
        refuse(422, "cannot decode the image '" + name + "' (a damaged file, or too many pixels)");
    return image;
}

std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h = 1469598103934665603ull)
{
    for (unsigned char c : bytes)
        h = (h ^ c) * 1099511628211ull;
    return h;
}

}  // namespace

std::string ImageFolder::version(const std::string& name) const
{
    std::uint64_t h = fnv1a("aam-annotate points version");
    std::vector<fs::path> files = {siblingPath(name, ".pts"), siblingPath(name, ".asf")};
    if (!draftFolderIsLink())  // its drafts are not read (load), nor hashed
        files.push_back(draftPath(name));
    for (const fs::path& p : files) {
        std::optional<fs::path> file;
        try {
            file = existingInside(p);
        } catch (const RequestError&) {  // a file leading out of the folder is not read
        }
        // (hashed in two steps: GCC 12 warns falsely on "|" + std::string, PR 105329)
        h = fnv1a(file ? "|" : "|none", h);
        if (file)
            h = fnv1a(readFileText(file->string()), h);
    }
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
    return text;
}

ImageFolder::BrowserImage ImageFolder::browserImage(const std::string& name) const
{
    const fs::path path = imagePath(name);
    refuseHuge(path, name);
    const std::string ext = lower(path.extension().string());
    static const std::map<std::string, std::string> kShown = {
        {".png", "image/png"}, {".jpg", "image/jpeg"}, {".jpeg", "image/jpeg"}, {".bmp", "image/bmp"},
        {".webp", "image/webp"}};
    if (auto it = kShown.find(ext); it != kShown.end()) {
        const auto bytes = readFileBytes(path.string());
        return {std::string(bytes.begin(), bytes.end()), it->second};
    }
    const cv::Mat image = decode(path, name);
    std::vector<std::uint8_t> png;
    if (!cv::imencode(".png", image, png))
        refuse(422, "cannot decode the image '" + name + "'");
    return {std::string(png.begin(), png.end()), "image/png"};
}

ImageSize ImageFolder::imageSize(const std::string& name)
{
    const fs::path path = imagePath(name);
    std::error_code ec;
    const auto mtime = fs::last_write_time(path, ec);
    {
        std::lock_guard lock(mutex_);
        auto it = sizes_.find(name);
        if (it != sizes_.end() && it->second.mtime == mtime)
            return it->second.size;
    }
    refuseHuge(path, name);
    const cv::Mat image = decode(path, name);
    ImageSize size{image.cols, image.rows};
    std::lock_guard lock(mutex_);
    sizes_[name] = {mtime, size};
    return size;
}

LoadedPoints ImageFolder::load(const std::string& name)
{
    LoadedPoints saved = loadSaved(name);
    if (draftFolderIsLink()) {
        saved.note = std::string(kDraftFolder) + " is a symbolic link; its drafts are not read; " + saved.note;
        return saved;
    }
    auto draft = existingInside(draftPath(name));
    if (!draft)
        return saved;
    if (!draftIsCurrent(name)) {
        saved.note = "an older unsaved draft is set aside: the saved file is newer; " + saved.note;
        return saved;
    }
    try {
        LoadedPoints out = saved;
        out.points = parseDraft(readFileText(draft->string()), template_points_);
        out.source = "draft";
        out.implausible = false;
        out.shape_distance = -1;
        out.note = saved.has_saved ? "an unsaved draft is shown, not the saved " + std::string(saved.source == "asf" ? ".asf" : ".pts") +
                                         " file (Revert to saved shows that); "
                                   : "";
        return out;
    } catch (const std::exception& e) {
        saved.note = "the unsaved draft could not be read (" + std::string(e.what()) + "); " + saved.note;
        return saved;
    }
}

LoadedPoints ImageFolder::loadSaved(const std::string& name)
{
    const ImageSize size = imageSize(name);
    LoadedPoints out{EditPoints(std::size_t(template_points_)), "", ""};
    for (const char* ext : {".pts", ".asf"}) {
        auto file = existingInside(siblingPath(name, ext));
        if (!file)
            continue;
        try {
            const Shape shape = readLandmarks(file->string(), size.width, size.height);
            EditPoints points = fromShape(shape);
            out.source = ext + 1;
            out.has_saved = true;
            if (int(points.size()) != template_points_)
                out.note += file->filename().string() + " has " + std::to_string(points.size()) +
                            " points, the template " + std::to_string(template_points_) + "; ";
            else if (template_mean_.size() > 0) {
                out.shape_distance = procrustesDistance(shape, template_mean_);
                out.implausible = out.shape_distance > kImplausibleDistance;
                if (out.implausible)
                    out.note += file->filename().string() + " does not look like a face of this template (its points may be "
                                "in another scheme's order): check it before training on it; ";
            }
            points.resize(std::size_t(template_points_));
            out.points = std::move(points);
        } catch (const aam::Error& e) {
            out.note += std::string(e.what()) + "; ";
        }
        return out;
    }
    return out;
}

void ImageFolder::check(const std::string& name, const EditPoints& points, bool need_all)
{
    if (int(points.size()) != template_points_)
        refuse(400, "expected " + std::to_string(template_points_) + " points, got " + std::to_string(points.size()));
    if (need_all && countOf(points) != template_points_)
        refuse(400, "only " + std::to_string(countOf(points)) + " of " + std::to_string(template_points_) +
                        " points are placed");
    const ImageSize size = imageSize(name);
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!points[i])
            continue;
        const auto [x, y] = *points[i];
        if (!std::isfinite(x) || !std::isfinite(y))
            refuse(400, "point " + std::to_string(i) + " is not a finite number");
        if (x < 0 || y < 0 || x > size.width || y > size.height)
            refuse(400, "point " + std::to_string(i) + " (" + std::to_string(x) + ", " + std::to_string(y) +
                            ") lies outside the " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                            " image");
    }
}

void ImageFolder::save(const std::string& name, const EditPoints& points)
{
    check(name, points, true);
    requireOwnDraftFolder();
    Shape shape(2 * template_points_);
    for (int i = 0; i < template_points_; ++i) {
        shape[2 * i] = points[std::size_t(i)]->x;
        shape[2 * i + 1] = points[std::size_t(i)]->y;
    }
    const fs::path pts = siblingPath(name, ".pts");
    existingInside(pts);  // an existing .pts that is a symlink leading out is refused
    writePts(pts.string(), shape);
    std::error_code ec;
    fs::remove(draftPath(name), ec);
}

MarkState ImageFolder::removeDraft(const std::string& name)
{
    imagePath(name);
    requireOwnDraftFolder();
    std::error_code ec;
    fs::remove(draftPath(name), ec);
    std::string source;
    return stateOf(name, source);
}

MarkState ImageFolder::saveDraft(const std::string& name, const EditPoints& points)
{
    check(name, points, false);
    requireOwnDraftFolder();
    const LoadedPoints saved = loadSaved(name);
    const bool same_as_saved = saved.has_saved && saved.points.size() == points.size() &&
                               std::equal(points.begin(), points.end(), saved.points.begin(), [](const auto& a, const auto& b) {
                                   return a.has_value() == b.has_value() && (!a || (std::abs(a->x - b->x) < 1e-9 &&
                                                                                    std::abs(a->y - b->y) < 1e-9));
                               });
    if ((countOf(points) == 0 && !saved.has_saved) || same_as_saved)
        return removeDraft(name);
    const fs::path folder = root_ / kDraftFolder;
    std::error_code ec;
    fs::create_directory(folder, ec);
    if (!existingInside(folder))
        refuse(500, "cannot create the draft folder " + folder.string() + ": " + ec.message());
    writeFileAtomic(draftPath(name).string(), draftJson(points).dump() + "\n");
    return MarkState::Partial;
}

}  // namespace aam::annotate
