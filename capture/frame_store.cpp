#include "frame_store.h"

#include "file_write.h"

#include <cerrno>
#include <cstdio>
#include <sys/stat.h>
#include <unistd.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace aam::capture {

std::string frameFileName(std::uint32_t sequence, const char* extension)
{
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06u.%s", sequence, extension);
    return name;
}

Status encodePng(const cv::Mat& image, std::vector<unsigned char>& png)
{
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3) || image.empty())
        return Status::error("PNG encoder takes 8-bit grey or RGB images");
    png.clear();
    auto append = [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<unsigned char>*>(context);
        const auto* bytes = static_cast<const unsigned char*>(data);
        out->insert(out->end(), bytes, bytes + size);
    };
    if (!stbi_write_png_to_func(append, &png, image.cols, image.rows, image.channels(), image.data, int(image.step)))
        return Status::error("PNG encoding failed");
    return Status::ok();
}

Status FrameStore::open(const std::string& dir)
{
    dir_ = dir;
    while (dir_.size() > 1 && dir_.back() == '/')
        dir_.pop_back();
    if (::mkdir(dir_.c_str(), 0755) != 0 && errno != EEXIST)
        return Status::error(withErrno(dir_ + ": cannot create output folder", errno), errno);
    struct stat st {};
    if (::stat(dir_.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        return Status::error(dir_ + ": is not a folder", ENOTDIR);
    // Write a manifest with no frames yet: proves the folder writable before any camera time
    // is spent, and replaces a stale manifest from an earlier run.
    if (Status s = writeManifest(); !s.isOk())
        return Status::error(dir_ + ": output folder is not writable (" + s.message() + ")", s.errnoValue());
    return Status::ok();
}

Status FrameStore::save(const FrameFormat& format, const Frame& frame, ImageKind kind)
{
    std::string name;
    int channels = 0;
    const void* bytes = nullptr;
    std::size_t size = 0;
    if (isCompressed(format.fourcc)) {
        name = frameFileName(frame.sequence, "jpg");
        channels = 3;
        bytes = frame.payload.data();
        size = frame.payload.size();
    } else {
        if (Status s = convertFrame(format, frame, kind, image_); !s.isOk())
            return s;
        if (Status s = encodePng(image_, encoded_); !s.isOk())
            return s;
        name = frameFileName(frame.sequence, "png");
        channels = image_.channels();
        bytes = encoded_.data();
        size = encoded_.size();
    }
    const std::string path = dir_ + "/" + name;
    if (Status s = writeFileAtomically(path, bytes, size); !s.isOk())
        return s;  // the message names the file
    rows_.push_back(name + "," + std::to_string(frame.sequence) + "," + std::to_string(frame.timestampNs) + "," +
                    fourccName(format.fourcc) + "," + std::to_string(format.width) + "," +
                    std::to_string(format.height) + "," + std::to_string(channels));
    if (Status s = writeManifest(); !s.isOk()) {
        // The image is complete but unlisted; remove it so the folder and manifest agree.
        rows_.pop_back();
        ::unlink(path.c_str());
        return s;
    }
    return Status::ok();
}

Status FrameStore::writeManifest()
{
    std::string text = std::string(kManifestHeader) + "\n";
    for (const std::string& row : rows_)
        text += row + "\n";
    const std::string path = dir_ + "/" + kManifestName;
    return writeFileAtomically(path, text.data(), text.size());  // the message names the file
}

}  // namespace aam::capture
