#include "dataset.h"

#include "error.h"
#include "image_header.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace fs = std::filesystem;

namespace aam {

namespace {

std::string lowerExtension(const fs::path& p)
{
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

// A shape whose points all sit on one spot cannot be aligned (it has no size); said here, where
// the file is known, rather than by the alignment.
void checkPointsSpread(const std::string& path, const Shape& points)
{
    for (int k = 1; k < pointCount(points); ++k)
        if (points[2 * k] != points[0] || points[2 * k + 1] != points[1])
            return;
    failAt(path, 0, "all " + std::to_string(pointCount(points)) + " points are at (" + std::to_string(points[0]) +
                        ", " + std::to_string(points[1]) + "); a shape needs points in different places");
}

// A regular file (symlinks followed); false with a note for an entry that cannot be examined,
// such as a symlink loop or a dangling link, so that one bad entry does not stop training.
bool isReadableFile(const fs::directory_entry& entry, bool quiet)
{
    std::error_code error;
    const bool regular = entry.is_regular_file(error);
    if (error && !quiet)
        std::cerr << "note: " << entry.path().string() << ": " << error.message() << "; skipped\n";
    return regular && !error;
}

}  // namespace

bool isImageFile(const std::string& path)
{
    static const char* kExtensions[] = {".png", ".jpg", ".jpeg", ".bmp", ".ppm", ".pgm", ".pnm"};
    std::string ext = lowerExtension(path);
    return std::any_of(std::begin(kExtensions), std::end(kExtensions), [&](const char* e) { return ext == e; });
}

cv::Mat loadImage(const std::string& path, int channels)
{
    if (!fs::exists(path))
        failAt(path, 0, "image file not found");
    // Checked before decoding: the decoder would allocate whatever the header claims.
    if (const std::optional<cv::Size> size = imageSizeFromHeader(path);
        size && double(size->width) * double(size->height) > kMaxImagePixels)
        failAt(path, 0, "the image is " + std::to_string(size->width) + "x" + std::to_string(size->height) +
                            " pixels, more than the " + std::to_string(int(kMaxImagePixels / 1e6)) +
                            " megapixels a photo may have (shrink it first)");
    cv::Mat img = cv::imread(path, channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    if (img.empty())
        failAt(path, 0, "cannot decode the image (not a PNG, JPEG, BMP or PPM, or damaged)");
    if (channels == 3)
        cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
    return img;
}

cv::Mat greyOf(const cv::Mat& photo)
{
    if (photo.channels() == 1)
        return photo;
    cv::Mat grey;
    cv::cvtColor(photo, grey, cv::COLOR_RGB2GRAY);
    return grey;
}

AnnotatedImage readAnnotatedImage(const std::string& image_path, const std::string& landmark_path, cv::Mat* photo,
                                  int channels)
{
    AnnotatedImage a;
    a.name = fs::path(image_path).stem().string();
    a.image_path = image_path;
    a.landmark_path = landmark_path;
    cv::Mat img = loadImage(image_path, photo ? channels : 1);
    a.width = img.cols;
    a.height = img.rows;
    a.points = readLandmarks(landmark_path, a.width, a.height);
    checkInsideImage(landmark_path, a.points, a.width, a.height);
    checkPointsSpread(landmark_path, a.points);
    if (photo)
        *photo = img;
    return a;
}

std::vector<AnnotatedImage> readDataset(const std::vector<std::string>& folders, bool quiet)
{
    std::vector<AnnotatedImage> set;
    for (const auto& folder : folders) {
        if (!fs::is_directory(folder))
            failAt(folder, 0, "not a folder");
        // stem -> (image, landmarks)
        std::map<std::string, std::pair<std::string, std::string>> found;
        for (const auto& entry : fs::directory_iterator(folder)) {
            if (!isReadableFile(entry, quiet))
                continue;
            const fs::path& p = entry.path();
            std::string ext = lowerExtension(p);
            auto& slot = found[p.stem().string()];
            if (isImageFile(p.string())) {
                if (!slot.first.empty())
                    failAt(p.string(), 0, "two images share this name (also " + slot.first + ")");
                slot.first = p.string();
            } else if (ext == ".pts" || ext == ".asf") {
                if (!slot.second.empty())
                    failAt(p.string(), 0, "two landmark files share this name (also " + slot.second + ")");
                slot.second = p.string();
            }
        }
        for (const auto& [stem, files] : found) {
            const auto& [image, landmarks] = files;
            if (image.empty() && !landmarks.empty())
                failAt(landmarks, 0, "no image beside this landmark file (expected " + stem +
                                         ".png, .jpg, .bmp or .ppm)");
            if (landmarks.empty()) {
                if (!image.empty() && !quiet)
                    std::cerr << "note: " << image << " has no .pts or .asf beside it; skipped\n";
                continue;
            }
            set.push_back(readAnnotatedImage(image, landmarks));
        }
    }
    if (set.empty())
        fail("no annotated images (an image with a .pts or .asf of the same name) in the given folder(s)");
    std::sort(set.begin(), set.end(), [](const auto& a, const auto& b) { return a.image_path < b.image_path; });
    const int n = pointCount(set.front().points);
    for (const auto& a : set)
        if (pointCount(a.points) != n)
            failAt(a.landmark_path, 0, "has " + std::to_string(pointCount(a.points)) + " points but " +
                                           set.front().landmark_path + " has " + std::to_string(n) +
                                           "; every photo needs the same points");
    if (n < 3)
        failAt(set.front().landmark_path, 0, "needs at least 3 points");
    return set;
}

}  // namespace aam
