#include "frame_image.h"

#include "convert.h"
#include "pixel_format.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <string>

namespace aam::capture {

Status modelImage(const FrameSource& source, const Frame& frame, int channels, cv::Mat& out)
{
    const FrameFormat& format = source.format();
    if (isCompressed(format.fourcc)) {
        out = cv::imdecode(frame.payload, channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
        if (out.empty())
            return Status::error(source.name() + ": frame " + std::to_string(frame.sequence) + " is not a readable JPEG");
        if (channels == 3)
            cv::cvtColor(out, out, cv::COLOR_BGR2RGB);
        return Status::ok();
    }
    if (Status s = convertFrame(format, frame, channels == 1 ? ImageKind::Grey : ImageKind::Natural, out); !s.isOk())
        return s;
    if (channels == 3 && out.channels() == 1)
        cv::cvtColor(out, out, cv::COLOR_GRAY2RGB);  // a mono video fits a colour model's luminance
    return Status::ok();
}

}  // namespace aam::capture
