// A training set: image files with a landmark file of the same name beside each.
#pragma once

#include "landmarks.h"

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace aam {

struct AnnotatedImage {
    std::string name;           // file stem, e.g. "107_0764"
    std::string image_path;
    std::string landmark_path;  // .pts or .asf
    int width = 0, height = 0;
    Shape points;               // image pixels
};

// Image file extensions the trainer reads.
bool isImageFile(const std::string& path);

// Reads a photo as 8-bit grey (channels 1) or RGB (channels 3; OpenCV's BGR is swapped).
cv::Mat loadImage(const std::string& path, int channels);

// A photo as loadImage gives it (grey or RGB) in grey: the photo itself when it is grey.
cv::Mat greyOf(const cv::Mat& photo);

// Reads one annotated photo and checks its points lie inside the image. The photo is decoded
// for its size; a caller that needs its pixels passes `photo` (filled as `channels`: 1 grey,
// 3 RGB) instead of decoding the file a second time.
AnnotatedImage readAnnotatedImage(const std::string& image_path, const std::string& landmark_path,
                                  cv::Mat* photo = nullptr, int channels = 1);

// Finds every image in the folders that has a .pts or .asf beside it, sorted by name. Images
// without landmarks are skipped with a note on stderr (not yet annotated); a landmark file
// without its image, differing point counts, or an empty set are errors naming the file.
std::vector<AnnotatedImage> readDataset(const std::vector<std::string>& folders, bool quiet = false);

}  // namespace aam
