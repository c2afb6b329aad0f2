#include "image_io.h"

#include "error.h"
#include "file_io.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace aam {

void writePng(const std::string& path, const cv::Mat& image)
{
    cv::Mat bgr = image;
    if (image.channels() == 3)
        cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
    std::vector<std::uint8_t> bytes;
    if (!cv::imencode(".png", bgr, bytes))
        failAt(path, 0, "PNG encoding failed");
    writeFileAtomic(path, bytes);
}

}  // namespace aam
