#include "track_outputs.h"

#include "error.h"
#include "image_io.h"
#include "projection.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <lo/lo.h>
#include <opencv2/imgproc.hpp>

namespace aam::track {

namespace {

void checked(bool ok, const output::OutputFile& file)
{
    if (!ok)
        fail(file.error());
}

}  // namespace

// ---- OSC

OscSender::OscSender(const std::string& host_port) : target_(host_port)
{
    const auto colon = host_port.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size())
        fail("--osc wants HOST:PORT, got '" + host_port + "'");
    const std::string host = host_port.substr(0, colon), port = host_port.substr(colon + 1);
    address_ = lo_address_new(host.c_str(), port.c_str());
    if (!address_)
        fail("--osc " + host_port + ": cannot make an address of it");
}

OscSender::~OscSender()
{
    if (address_)
        lo_address_free(address_);
}

void OscSender::send(const TrackedFrame& frame, int width, int height)
{
    if (!frame.fit.converged)
        return;
    lo_message c = lo_message_new();
    for (Eigen::Index i = 0; i < frame.params.c.size(); ++i)
        lo_message_add_float(c, float(frame.params.c[i]));
    lo_message pose = lo_message_new();
    lo_message_add_float(pose, float(frame.pose.scale));
    lo_message_add_float(pose, float(frame.pose.rotation));
    lo_message_add_float(pose, float(frame.pose.tx));
    lo_message_add_float(pose, float(frame.pose.ty));
    lo_message_add_int32(pose, width);
    lo_message_add_int32(pose, height);
    // UDP: a receiver that is not there yet is not an error; count what could not be sent.
    bool ok = lo_send_message(address_, "/aam/c", c) >= 0 && lo_send_message(address_, "/aam/pose", pose) >= 0;
    lo_message_free(c);
    lo_message_free(pose);
    if (frame.head) {
        // What was seen, not what to draw: c already holds the turn, so a player taking these
        // as its /aam/head would turn the face twice (aam-play ignores /aam/angles).
        lo_message angles = lo_message_new();
        lo_message_add_float(angles, float(frame.head->yaw));
        lo_message_add_float(angles, float(frame.head->pitch));
        lo_message_add_float(angles, float(frame.head->roll));
        ok = lo_send_message(address_, "/aam/angles", angles) >= 0 && ok;
        lo_message_free(angles);
    }
    ++(ok ? sent_ : failed_);
}

// ---- parameter file

ParamsWriter::ParamsWriter(const std::string& path, bool with_pose) : with_pose_(with_pose)
{
    checked(file_.open(path.c_str()), file_);
}

void ParamsWriter::write(const TrackedFrame& frame)
{
    if (frame.fit.converged) {
        last_.clear();
        char value[96];
        for (Eigen::Index i = 0; i < frame.params.c.size(); ++i) {
            std::snprintf(value, sizeof value, i ? " %.6g" : "%.6g", frame.params.c[i]);
            last_ += value;
        }
        if (with_pose_) {
            std::snprintf(value, sizeof value, " %.7g %.7g %.7g %.7g", frame.pose.scale, frame.pose.rotation,
                          frame.pose.tx, frame.pose.ty);
            last_ += value;
        }
        last_ += '\n';
    } else if (with_pose_) {
        return;
    }
    checked(file_.write(last_.data(), last_.size()), file_);
}

void ParamsWriter::finish()
{
    checked(file_.commit(), file_);
}

// ---- landmarks

LandmarksWriter::LandmarksWriter(const std::string& path, bool head_angles) : head_angles_(head_angles)
{
    checked(file_.open(path.c_str()), file_);
}

void LandmarksWriter::write(long frame, const TrackedFrame& tracked)
{
    const Shape& p = tracked.fit.points;
    if (!header_) {
        header_ = true;
        const std::string names = "# frame tracked residual x1 y1 ... x" + std::to_string(pointCount(p)) + " y" +
                                  std::to_string(pointCount(p)) + " (frame pixels)\n" +
                                  (head_angles_ ? "# #pose frame yaw pitch roll (degrees; after its frame's line)\n" : "");
        checked(file_.write(names.data(), names.size()), file_);
    }
    char value[96];
    std::snprintf(value, sizeof value, "%ld %d %.4f", frame, tracked.fit.converged ? 1 : 0, tracked.fit.residual);
    line_ = value;
    for (Eigen::Index i = 0; i < p.size(); ++i) {
        std::snprintf(value, sizeof value, " %.2f", p[i]);
        line_ += value;
    }
    line_ += '\n';
    if (head_angles_ && tracked.head) {
        std::snprintf(value, sizeof value, "#pose %ld %.3f %.3f %.3f\n", frame, tracked.head->yaw, tracked.head->pitch,
                      tracked.head->roll);
        line_ += value;
    }
    checked(file_.write(line_.data(), line_.size()), file_);
}

void LandmarksWriter::finish()
{
    checked(file_.commit(), file_);
}

// ---- residual plot

void ResidualPlot::add(const TrackedFrame& tracked)
{
    residual_.push_back(float(tracked.fit.residual));
    tracked_.push_back(tracked.fit.converged ? 1 : 0);
    reinitialised_.push_back(tracked.reinitialised ? 1 : 0);
}

void ResidualPlot::write(const std::string& title) const
{
    const int width = 1000, height = 360, left = 60, right = 20, top = 36, bottom = 40;
    cv::Mat plot(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    const int w = width - left - right, h = height - top - bottom;
    const double top_value = std::max(1.0, 1.25 * lost_);
    const std::size_t n = std::max<std::size_t>(residual_.size(), 2);
    auto xAt = [&](std::size_t i) { return left + int(double(i) * (w - 1) / double(n - 1)); };
    auto yAt = [&](double v) { return top + h - int(std::min(v, top_value) / top_value * h); };
    cv::rectangle(plot, {left, top}, {left + w, top + h}, {0, 0, 0});
    for (double v = 0; v <= top_value + 1e-9; v += 0.25) {
        char label[16];
        std::snprintf(label, sizeof label, "%.2f", v);
        cv::putText(plot, label, {8, yAt(v) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
        cv::line(plot, {left - 4, yAt(v)}, {left, yAt(v)}, {0, 0, 0});
    }
    for (int x = left; x < left + w; x += 12)  // the lost threshold, dashed
        cv::line(plot, {x, yAt(lost_)}, {std::min(x + 6, left + w), yAt(lost_)}, {220, 60, 40});
    for (std::size_t i = 0; i < residual_.size(); ++i) {
        if (reinitialised_[i])
            cv::line(plot, {xAt(i), top + h}, {xAt(i), top + h - 8}, {140, 140, 140});
        const cv::Scalar colour = tracked_[i] ? cv::Scalar(30, 160, 60) : cv::Scalar(220, 40, 40);
        cv::circle(plot, {xAt(i), yAt(residual_[i])}, 1, colour, cv::FILLED);
    }
    std::size_t lost = 0, reinit = 0;
    for (std::size_t i = 0; i < residual_.size(); ++i)
        lost += tracked_[i] ? 0 : 1, reinit += reinitialised_[i];
    char caption[256];
    std::snprintf(caption, sizeof caption, "%s: fit residual of %zu frames (%zu lost, red; %zu re-initialisations, ticks)",
                  title.c_str(), residual_.size(), lost, reinit);
    cv::putText(plot, caption, {left, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
    cv::putText(plot, "frame", {left + w / 2 - 20, height - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0});
    cv::putText(plot, std::to_string(residual_.size() ? residual_.size() - 1 : 0), {left + w - 30, top + h + 16},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    cv::putText(plot, "0", {left, top + h + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0});
    writePng(path_, plot);
}

// ---- overlay

OverlayWriter::OverlayWriter(const std::string& path, double fps) : fps_(fps > 0 ? fps : 25)
{
    checked(file_.open(path.c_str()), file_);
}

void OverlayWriter::write(const AamModel& model, const cv::Mat& frame, const TrackedFrame& tracked)
{
    cv::Mat rgb;
    if (tracked.fit.converged) {
        // The texture was sampled for c already when an output sends it.
        const bool measured = tracked.params.c.size() > 0;
        rgb = fit::fitOverlay(model, frame, tracked.fit.points, measured ? &tracked.params : nullptr);
    } else {
        // No fit to rebuild: the frame as it is, marked, beside black (the same width as a fit's).
        rgb = cv::Mat(frame.rows, 2 * frame.cols, CV_8UC3, cv::Scalar(0, 0, 0));
        cv::Mat left = rgb.colRange(0, frame.cols);
        if (frame.channels() == 1)
            cv::cvtColor(frame, left, cv::COLOR_GRAY2RGB);
        else
            frame.copyTo(left);
        cv::putText(left, "lost", {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {255, 60, 40}, 2);
    }
    if (width_ == 0) {
        width_ = (rgb.cols + 1) & ~1, height_ = (rgb.rows + 1) & ~1;
        const long rate = std::lround(fps_ * 1000);
        char header[96];
        const int n = std::snprintf(header, sizeof header, "YUV4MPEG2 W%d H%d F%ld:1000 Ip A1:1 C420jpeg\n", width_,
                                    height_, rate);
        checked(file_.write(header, std::size_t(n)), file_);
    }
    if (rgb.cols != width_ || rgb.rows != height_)
        cv::copyMakeBorder(rgb, rgb, 0, height_ - rgb.rows, 0, width_ - rgb.cols, cv::BORDER_REPLICATE);
    // OpenCV's RGB -> I420 is BT.601 studio range, what the Y4M reader and players expect.
    cv::cvtColor(rgb, yuv_, cv::COLOR_RGB2YUV_I420);
    checked(file_.write("FRAME\n", 6), file_);
    checked(file_.write(yuv_.data, yuv_.total() * yuv_.elemSize()), file_);
}

void OverlayWriter::finish()
{
    checked(file_.commit(), file_);
}

}  // namespace aam::track
