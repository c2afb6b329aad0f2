// Proposes 68 iBUG landmarks for face photos with dlib's frontal face detector and its 68-point
// shape predictor (iBUG 300-W order, as the annotator's ibug68 template): for each IMAGE.png it
// writes IMAGE.pts beside it. A tool around the product (the marks in data/video/ were proposed
// with it and then checked and corrected by eye), not part of the build.
//
//   propose [--model FILE.dat] IMAGE.png...
#include <dlib/image_io.h>
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

namespace {

std::string ptsPathFor(const std::string& image)
{
    const auto dot = image.find_last_of('.');
    return (dot == std::string::npos ? image : image.substr(0, dot)) + ".pts";
}

// The largest detection: each video shows one man, a smaller box is a false alarm.
bool largestFace(dlib::frontal_face_detector& detector, const dlib::array2d<unsigned char>& image,
                 dlib::rectangle& face)
{
    // Upsampling once finds the smaller faces of these 360x288 / 400x300 frames more reliably.
    for (int upsample = 0; upsample <= 1; ++upsample) {
        dlib::array2d<unsigned char> scaled;
        dlib::assign_image(scaled, image);
        for (int i = 0; i < upsample; ++i)
            dlib::pyramid_up(scaled);
        const std::vector<dlib::rectangle> found = detector(scaled);
        if (found.empty())
            continue;
        face = found.front();
        for (const auto& f : found)
            if (f.area() > face.area())
                face = f;
        const double s = 1 << upsample;
        face = dlib::rectangle(long(face.left() / s), long(face.top() / s), long(face.right() / s),
                               long(face.bottom() / s));
        return true;
    }
    return false;
}

bool writePts(const std::string& path, const dlib::full_object_detection& shape)
{
    const std::string temp = path + ".tmp";
    FILE* out = std::fopen(temp.c_str(), "w");
    if (!out)
        return false;
    std::fprintf(out, "version: 1\nn_points: %lu\n{\n", shape.num_parts());
    for (unsigned long i = 0; i < shape.num_parts(); ++i)
        std::fprintf(out, "%ld %ld\n", shape.part(i).x(), shape.part(i).y());
    std::fprintf(out, "}\n");
    const bool ok = std::fclose(out) == 0;
    return ok && std::rename(temp.c_str(), path.c_str()) == 0;
}

}  // namespace

int main(int argc, char** argv)
{
    std::string model = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
    std::vector<std::string> images;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--model" && i + 1 < argc)
            model = argv[++i];
        else
            images.push_back(arg);
    }
    if (images.empty()) {
        std::cerr << "usage: propose [--model FILE.dat] IMAGE.png...\n";
        return 2;
    }
    dlib::shape_predictor predictor;
    try {
        dlib::deserialize(model) >> predictor;
    } catch (const std::exception& e) {
        std::cerr << model << ": cannot load the shape predictor: " << e.what() << "\n";
        return 1;
    }
    dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
    int failures = 0;
    for (const auto& path : images) {
        dlib::array2d<unsigned char> image;
        try {
            dlib::load_image(image, path);
        } catch (const std::exception& e) {
            std::cerr << path << ": cannot read: " << e.what() << "\n";
            ++failures;
            continue;
        }
        dlib::rectangle face;
        if (!largestFace(detector, image, face)) {
            std::cerr << path << ": no face found\n";
            ++failures;
            continue;
        }
        if (!writePts(ptsPathFor(path), predictor(image, face))) {
            std::cerr << ptsPathFor(path) << ": cannot write\n";
            ++failures;
        }
    }
    return failures == 0 ? 0 : 1;
}
