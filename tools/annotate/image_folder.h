// The folder of photos the annotator works on. Every file name that comes from a request goes
// through here: only plain image names directly inside the folder are accepted (no '/', no
// "..", no hidden names), and a name whose real path (symlinks followed) leaves the folder is
// refused. Points are saved as iBUG .pts beside the image, atomically; unfinished work is kept
// as a draft in DIR/.aam-annotate/ until the points are saved complete.
#pragma once

#include "landmarks.h"

#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace aam::annotate {

// A request the folder refuses; `status` is the HTTP status to answer with.
struct RequestError {
    int status;
    std::string message;
};

enum class MarkState { None, Partial, Done };
const char* markStateName(MarkState s);

// Points as the page edits them: one entry per template point, empty while not placed yet.
struct PointXY {
    double x = 0, y = 0;
};
using EditPoints = std::vector<std::optional<PointXY>>;

struct ImageInfo {
    std::string name;
    MarkState state = MarkState::None;
    std::string source;  // where its points come from: "draft", "pts", "asf" or "" (none)
};

struct LoadedPoints {
    EditPoints points;  // template-sized
    std::string source; // "draft", "pts", "asf" or ""
    std::string note;   // e.g. a point-count mismatch, shown to the user
};

struct ImageSize {
    int width = 0, height = 0;
};

class ImageFolder {
public:
    // Throws aam::Error when `dir` is not a readable folder.
    ImageFolder(const std::filesystem::path& dir, int template_points);

    const std::filesystem::path& root() const { return root_; }

    // The images directly inside the folder, sorted by name, with their marking state.
    std::vector<ImageInfo> list() const;

    // The real path of an image named by a request; throws RequestError (400 for a refused
    // name, 404 when there is no such image).
    std::filesystem::path imagePath(const std::string& name) const;

    // The image as a browser can show it: the file's bytes for PNG, JPEG, BMP and WebP, a PNG
    // made from it for the rest (PPM, PGM, TIFF). Throws RequestError.
    struct BrowserImage {
        std::string bytes, content_type;
    };
    BrowserImage browserImage(const std::string& name) const;

    // The image's pixel size (decoded once, cached by modification time). Throws RequestError.
    ImageSize imageSize(const std::string& name);

    // The points to start editing from: the draft, else the .pts, else the .asf beside the image.
    LoadedPoints load(const std::string& name);

    // Saves complete points as NAME's .pts (atomic) and drops its draft. Checks count, finiteness
    // and that every point lies inside the image before touching the disk. Throws RequestError.
    void save(const std::string& name, const EditPoints& points);

    // Keeps unfinished points (same checks, unplaced points allowed) in the draft folder.
    void saveDraft(const std::string& name, const EditPoints& points);

private:
    std::filesystem::path siblingPath(const std::string& name, const char* extension) const;
    std::filesystem::path draftPath(const std::string& name) const;
    std::optional<std::filesystem::path> existingInside(const std::filesystem::path& p) const;
    bool draftFolderIsLink() const;
    // Throws RequestError 403 when the draft folder is a symbolic link.
    void requireOwnDraftFolder() const;
    // Says once on stderr that a photo is left out of the list, and why.
    void noteSkipped(const std::string& name, const std::string& why) const;
    void check(const std::string& name, const EditPoints& points, bool need_all);
    MarkState stateOf(const std::string& name, std::string& source) const;

    std::filesystem::path root_;
    int template_points_;
    struct CachedSize {
        std::filesystem::file_time_type mtime;
        ImageSize size;
    };
    mutable std::mutex mutex_;
    std::map<std::string, CachedSize> sizes_;
    mutable std::set<std::string> noted_;  // names noteSkipped has told about
};

// Whether a file name has one of the image extensions the folder lists (.png .jpg .jpeg .bmp
// .ppm .pgm .tif .tiff .webp), case-insensitive.
bool isImageName(const std::string& name);

}  // namespace aam::annotate
