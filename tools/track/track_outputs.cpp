#include "track_outputs.h"

#include "error.h"
#include "projection.h"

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
    const bool ok = lo_send_message(address_, "/aam/c", c) >= 0 && lo_send_message(address_, "/aam/pose", pose) >= 0;
    ++(ok ? sent_ : failed_);
    lo_message_free(c);
    lo_message_free(pose);
}

// ---- parameter file

ParamsWriter::ParamsWriter(const std::string& path)
{
    checked(file_.open(path.c_str()), file_);
}

void ParamsWriter::write(const TrackedFrame& frame)
{
    if (frame.fit.converged) {
        last_.clear();
        char value[32];
        for (Eigen::Index i = 0; i < frame.params.c.size(); ++i) {
            std::snprintf(value, sizeof value, i ? " %.6g" : "%.6g", frame.params.c[i]);
            last_ += value;
        }
        last_ += '\n';
    }
    checked(file_.write(last_.data(), last_.size()), file_);
}

void ParamsWriter::finish()
{
    checked(file_.commit(), file_);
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
        rgb = cli::fitOverlay(model, frame, tracked.fit.points);
    } else {
        cv::Mat left = frame.channels() == 1 ? cv::Mat() : frame.clone();
        if (frame.channels() == 1)
            cv::cvtColor(frame, left, cv::COLOR_GRAY2RGB);
        cv::putText(left, "lost", {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, {255, 60, 40}, 2);
        rgb = cv::Mat(left.rows, 2 * left.cols, CV_8UC3, cv::Scalar(0, 0, 0));
        left.copyTo(rgb.colRange(0, left.cols));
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
