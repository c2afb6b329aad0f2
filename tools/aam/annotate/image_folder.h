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

// Implausible: complete, but far from a face of the template (shape_check.h): not "done", and
// not trained on.
enum class MarkState { None, Partial, Done, Implausible };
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
    bool has_saved = false;       // a .pts or .asf exists (a draft may be shown instead of it)
    double shape_distance = -1;   // procrustesDistance to the template mean (-1: not complete)
    bool implausible = false;     // shape_distance beyond kImplausibleDistance
};

// A photo whose landmarks are done: what the trainer reads.
struct MarkedPhoto {
    std::string name;
    std::filesystem::path image, landmarks;
};

struct ImageSize {
    int width = 0, height = 0;
};

class ImageFolder {
public:
    // Throws aam::Error when `dir` is not a readable folder.
    // `template_mean` (any frame; empty: no shape check) judges complete shapes plausible.
    ImageFolder(const std::filesystem::path& dir, int template_points, Shape template_mean = {});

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
    // A draft older than the .pts (saved since, by another page or program) is set aside, with
    // a note; a draft shown over a saved file says so in the note.
    LoadedPoints load(const std::string& name);

    // The saved points only (.pts, else .asf), ignoring any draft; template-sized.
    LoadedPoints loadSaved(const std::string& name);

    // The photos whose saved landmarks are done (plausible, the template's count), by name.
    std::vector<MarkedPhoto> markedPhotos() const;

    // Saves complete points as NAME's .pts (atomic) and drops its draft. Checks count, finiteness
    // and that every point lies inside the image before touching the disk. Throws RequestError.
    void save(const std::string& name, const EditPoints& points);

    // Keeps unfinished points (same checks, unplaced points allowed) in the draft folder. A draft
    // with no point placed on a photo with no saved file, or equal to the saved file, is removed instead: it would only shadow
    // the saved state. Returns the photo's state afterwards.
    MarkState saveDraft(const std::string& name, const EditPoints& points);

    // Drops the photo's draft (revert to saved); its state afterwards.
    MarkState removeDraft(const std::string& name);

    // A version of the photo's points: it changes whenever its .pts, .asf or draft does (a
    // hash of their bytes). A page sends back the version it read, so that a write made from
    // points that another page or program has changed since is refused instead of overwriting.
    std::string version(const std::string& name) const;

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
    // Whether NAME's draft exists and is not older than its saved landmarks.
    bool draftIsCurrent(const std::string& name) const;
    // Done or Implausible for a complete shape.
    MarkState judged(const Shape& shape) const;

    std::filesystem::path root_;
    int template_points_;
    Shape template_mean_;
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
