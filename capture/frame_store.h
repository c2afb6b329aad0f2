// The output folder of aam-capture: one image per saved frame, named by its sequence number
// (frame_000042.png, or .jpg for MJPEG frames, which are kept as the camera's own JPEG), and
// manifest.csv listing them. Every file is written to a temporary and renamed, and the
// manifest is rewritten after each frame, so whatever stops the capture (a full disk, a
// vanished camera, Ctrl-C) leaves complete images and a manifest that lists exactly them.
#pragma once

#include "frame.h"
#include "pixel_format.h"
#include "capture_status.h"
#include "convert.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace aam::capture {

constexpr const char* kManifestName = "manifest.csv";
constexpr const char* kManifestHeader = "file,sequence,timestamp_ns,source_format,width,height,channels";

class FrameStore {
public:
    // Creates `dir` if it is missing (its parent must exist) and proves it writable.
    Status open(const std::string& dir);
    Status save(const FrameFormat& format, const Frame& frame, ImageKind kind);
    std::size_t saved() const { return rows_.size(); }
    const std::string& dir() const { return dir_; }

private:
    Status writeManifest();

    std::string dir_;
    std::vector<std::string> rows_;
    cv::Mat image_;
    std::vector<unsigned char> encoded_;
};

// frame_000042.png
std::string frameFileName(std::uint32_t sequence, const char* extension);
// PNG bytes of an 8-bit, 1- or 3-channel continuous image (stb_image_write: no imgcodecs on the board).
Status encodePng(const cv::Mat& image, std::vector<unsigned char>& png);

}  // namespace aam::capture
