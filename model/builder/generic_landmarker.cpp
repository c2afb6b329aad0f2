// dlib behind GenericLandmarker: the only file that includes dlib, which compiles slowly.
#include "generic_landmarker.h"

#include "error.h"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/revision.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

namespace aam::build {

namespace {

dlib::rectangle toDlib(const cv::Rect2d& box)
{
    return dlib::rectangle(long(std::lround(box.x)), long(std::lround(box.y)), long(std::lround(box.x + box.width)) - 1,
                           long(std::lround(box.y + box.height)) - 1);
}

cv::Rect2d fromDlib(const dlib::rectangle& r) { return {double(r.left()), double(r.top()), double(r.width()), double(r.height())}; }

Shape toShape(const dlib::full_object_detection& d)
{
    Shape s(2 * d.num_parts());
    for (unsigned long i = 0; i < d.num_parts(); ++i) {
        s[2 * i] = double(d.part(i).x());
        s[2 * i + 1] = double(d.part(i).y());
    }
    return s;
}

class DlibLandmarker final : public GenericLandmarker {
public:
    explicit DlibLandmarker(const std::string& path) : detector_(dlib::get_frontal_face_detector())
    {
        std::error_code error;
        if (!std::filesystem::is_regular_file(path, error))
            fail(path + ": the landmarker's model file is missing (Debian: apt-get install libdlib-data; or set "
                        "AAM_LANDMARKS_MODEL to a shape_predictor_68_face_landmarks.dat)");
        try {
            dlib::deserialize(path) >> predictor_;
        } catch (const std::exception& e) {
            fail(path + ": not a dlib shape predictor (" + e.what() + ")");
        }
        if (predictor_.num_parts() != 68)
            fail(path + ": a shape predictor of " + std::to_string(predictor_.num_parts()) + " points, not iBUG's 68");
        name_ = "dlib " + std::to_string(DLIB_MAJOR_VERSION) + "." + std::to_string(DLIB_MINOR_VERSION) + " frontal face detector + " + std::filesystem::path(path).filename().string();
    }

    const std::string& name() const override { return name_; }

    std::vector<GenericFace> findFaces(const cv::Mat& grey) override
    {
        const dlib::cv_image<unsigned char> image(grey);
        std::vector<dlib::rect_detection> found;
        detector_(image, found, 0.0);
        std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.detection_confidence > b.detection_confidence; });
        std::vector<GenericFace> faces;
        for (const auto& d : found)
            faces.push_back({fromDlib(d.rect), d.detection_confidence, toShape(predictor_(image, d.rect))});
        return faces;
    }

    Shape landmarksIn(const cv::Mat& grey, const cv::Rect2d& box) override
    {
        const dlib::cv_image<unsigned char> image(grey);
        return toShape(predictor_(image, toDlib(box)));
    }

private:
    dlib::frontal_face_detector detector_;
    dlib::shape_predictor predictor_;
    std::string name_;
};

}  // namespace

std::string defaultLandmarkerModel()
{
    if (const char* path = std::getenv("AAM_LANDMARKS_MODEL"); path && *path)
        return path;
    return "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

std::unique_ptr<GenericLandmarker> openDlibLandmarker(const std::string& predictor_path)
{
    return std::make_unique<DlibLandmarker>(predictor_path);
}

}  // namespace aam::build
