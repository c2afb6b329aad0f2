// Where aam-track sends what it tracked, besides the avatar stream: OSC messages, aam-play's
// parameter-file format and a Y4M overlay for checking by eye. Each throws aam::Error naming its
// target when it cannot be opened or written.
#pragma once

#include "face_tracker.h"
#include "output_file.h"

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam::track {

// `/aam/c` with one float a mode and `/aam/pose` (scale, rotation in radians counter-clockwise,
// tx, ty in frame pixels, then the frame's width and height as int32: type tags ",ffffii"), per
// tracked frame; nothing while the face is lost (the receiver holds its last face). For a model
// with a 3D shape also `/aam/pose` with the head's yaw, pitch and roll (degrees; type tags ",fff":
// what aam-play takes as a head pose), after the placement. UDP through liblo.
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
// With the pose (--sequence-out, what the stream benchmark reads): the c values, then scale,
// rotation, tx, ty, for tracked frames only (what the avatar stream sends).
class ParamsWriter {
public:
    explicit ParamsWriter(const std::string& path, bool with_pose = false);
    void write(const TrackedFrame& frame);
    void finish();

private:
    output::OutputFile file_;
    bool with_pose_;
    std::string line_;
    std::string last_ = "0\n";
};

// One line a frame: "FRAME TRACKED RESIDUAL x1 y1 ... xn yn" (TRACKED 1 or 0; the points are the
// fit's also when it was judged lost), after a '#' line naming the columns. For measuring the
// tracking against marked frames and for plots. With `head_angles` (a model with a 3D shape),
// each frame's line is followed by "#pose FRAME YAW PITCH ROLL" (degrees): a comment to readers
// older than it, which skip '#' lines (parseTrackedLandmarks reads it).
class LandmarksWriter {
public:
    LandmarksWriter(const std::string& path, bool head_angles);
    void write(long frame, const TrackedFrame& tracked);
    void finish();

private:
    output::OutputFile file_;
    std::string line_;
    bool header_ = false;
    bool head_angles_;
};

// The residual of every frame over time as a PNG: tracked frames in green, lost ones in red at
// their residual, re-initialisations as grey ticks, the lost threshold as a dashed line.
class ResidualPlot {
public:
    ResidualPlot(std::string path, double lost_residual) : path_(std::move(path)), lost_(lost_residual) {}
    void add(const TrackedFrame& tracked);
    void write(const std::string& title) const;

private:
    std::string path_;
    double lost_;
    std::vector<float> residual_;
    std::vector<std::uint8_t> tracked_, reinitialised_;
};

// Each frame with the fitted mesh drawn on it, beside the model's rebuild of the fit (a lost
// frame: marked "lost", beside black), as a Y4M 4:2:0 stream (`-` for stdout); sides padded to
// even.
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
