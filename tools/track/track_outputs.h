// Where aam-track sends what it tracked, besides the avatar stream: OSC messages, aam-play's
// parameter-file format and a Y4M overlay for checking by eye. Each throws aam::Error naming its
// target when it cannot be opened or written.
#pragma once

#include "face_tracker.h"
#include "output_file.h"

#include <opencv2/core.hpp>
#include <string>

namespace aam::track {

// `/aam/c` with one float a mode and `/aam/pose` (scale, rotation in radians counter-clockwise,
// tx, ty in frame pixels, then the frame's width and height as int32), per tracked frame; nothing
// while the face is lost (the receiver holds its last face). UDP through liblo.
class OscSender {
public:
    explicit OscSender(const std::string& host_port);  // "HOST:PORT"
    ~OscSender();
    OscSender(const OscSender&) = delete;
    OscSender& operator=(const OscSender&) = delete;
    void send(const TrackedFrame& frame, int width, int height);
    long sent() const { return sent_; }
    long failed() const { return failed_; }

private:
    void* address_ = nullptr;  // liblo's lo_address (a void* typedef)
    std::string target_;
    long sent_ = 0, failed_ = 0;
};

// aam-play's --params-file: one line a frame, the c values separated by spaces. A lost frame
// repeats the last tracked c (the mean face, "0", before the first), so line n is frame n.
class ParamsWriter {
public:
    explicit ParamsWriter(const std::string& path);
    void write(const TrackedFrame& frame);
    void finish();

private:
    output::OutputFile file_;
    std::string line_;
    std::string last_ = "0\n";
};

// Each frame with the fitted mesh drawn on it, beside the model's rebuild of the fit (the mean
// face when lost), as a Y4M 4:2:0 stream (`-` for stdout); sides padded to even.
class OverlayWriter {
public:
    OverlayWriter(const std::string& path, double fps);
    void write(const AamModel& model, const cv::Mat& frame, const TrackedFrame& tracked);
    void finish();

private:
    output::OutputFile file_;
    double fps_;
    int width_ = 0, height_ = 0;
    cv::Mat yuv_;
};

}  // namespace aam::track
