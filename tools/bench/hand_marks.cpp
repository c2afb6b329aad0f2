// aam-hand-marks: how close a built model's fits and the generic landmarker's own points come
// to independent hand marks, at the points both schemes share (docs/build.md).
//
//   aam-hand-marks MODEL.aam FOLDER [--refine MARKS_DIR] [--pairs 36:10,39:14,...]
//                  [--landmarks-model FILE]
//
// FOLDER holds photos with hand marks beside them in another scheme (the bundled cootes58
// photos); MODEL is an iBUG 68-point model, e.g. `aam build FOLDER`'s. For each photo: the
// landmarker's points on the surest face it detects, and the model's fit from the automatic
// start (as `aam fit` does). Both are compared with the hand marks at each pair (iBUG point :
// hand-mark point, 0-based), over the photos where the landmarker found a face. A scheme's
// convention (where it puts an eye corner) shows as a mean offset of a point over the photos,
// the same for every photo; the error with that offset
// taken out is what is left of each photo's own miss, so both are printed. With --refine, the
// fits are also measured after the point regressor trained on MARKS_DIR (as `aam fit --refine`;
// e.g. the marks `aam build --marks-out` wrote).
// A benchmark tool, not installed; scripts/hand-marks-bench.sh runs it.
#include "dataset.h"
#include "detect.h"
#include "error.h"
#include "fit_setup.h"
#include "generic_landmarker.h"
#include "ibug68.h"
#include "point_regressor.h"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

using aam::Shape;

struct PointPair {
    int generic;  // iBUG 68 index
    int hand;     // the hand marks' index
};

// The eye corners and mouth corners: the points cootes58 and iBUG 68 both place (docs/build.md).
const char* const kCootesPairs = "36:10,39:14,42:18,45:22,48:37,54:41";

std::vector<PointPair> parsePairs(const std::string& text)
{
    std::vector<PointPair> pairs;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        PointPair p{};
        char colon = 0;
        std::stringstream one(item);
        if (!(one >> p.generic >> colon >> p.hand) || colon != ':' || p.generic < 0 ||
            p.generic >= aam::build::kIbug68Points || p.hand < 0)
            aam::fail("--pairs: '" + item + "' is not GENERIC:HAND (two 0-based point numbers)");
        pairs.push_back(p);
    }
    if (pairs.empty())
        aam::fail("--pairs: no pair given");
    return pairs;
}

// Each pair's misses (found point minus hand mark, pixels) over the photos measured.
class Misses {
public:
    explicit Misses(std::size_t pairs) : dx_(pairs), dy_(pairs) {}
    void add(const Shape& found, const Shape& hand, const std::vector<PointPair>& pairs)
    {
        for (std::size_t j = 0; j < pairs.size(); ++j) {
            dx_[j].push_back(found[2 * pairs[j].generic] - hand[2 * pairs[j].hand]);
            dy_[j].push_back(found[2 * pairs[j].generic + 1] - hand[2 * pairs[j].hand + 1]);
        }
    }
    std::size_t photos() const { return dx_.front().size(); }
    double meanX(std::size_t j) const { return mean(dx_[j]); }
    double meanY(std::size_t j) const { return mean(dy_[j]); }
    // Mean distance of pair j's points from their marks, with its mean offset taken out or not.
    double error(std::size_t j, bool offset_removed) const
    {
        const double ox = offset_removed ? meanX(j) : 0, oy = offset_removed ? meanY(j) : 0;
        double sum = 0;
        for (std::size_t k = 0; k < dx_[j].size(); ++k)
            sum += std::hypot(dx_[j][k] - ox, dy_[j][k] - oy);
        return sum / double(dx_[j].size());
    }
    double error(bool offset_removed) const
    {
        double sum = 0;
        for (std::size_t j = 0; j < dx_.size(); ++j)
            sum += error(j, offset_removed);
        return sum / double(dx_.size());
    }

private:
    static double mean(const std::vector<double>& v)
    {
        double sum = 0;
        for (double x : v)
            sum += x;
        return sum / double(v.size());
    }
    std::vector<std::vector<double>> dx_, dy_;
};

void printRow(const char* what, const Misses& m, std::size_t pairs)
{
    std::printf("%-16s %3zu  ", what, m.photos());
    for (std::size_t j = 0; j < pairs; ++j)
        std::printf(" %5.2f", m.error(j, false));
    std::printf("   %5.2f px   %5.2f px\n", m.error(false), m.error(true));
}

void printOffsets(const char* what, const Misses& m, std::size_t pairs)
{
    std::printf("%-16s      ", what);
    for (std::size_t j = 0; j < pairs; ++j)
        std::printf(" %+4.1f,%+4.1f", m.meanX(j), m.meanY(j));
    std::printf("\n");
}

struct Args {
    std::string model, folder, pairs = kCootesPairs, landmarks_model, refine;
};

int run(const Args& a)
{
    const std::vector<PointPair> pairs = parsePairs(a.pairs);
    const aam::AamModel model = aam::loadModel(a.model);
    if (model.pointCount() != aam::build::kIbug68Points)
        aam::fail(a.model + ": a model of " + std::to_string(model.pointCount()) +
                  " points; the generic landmarker's scheme has 68");
    const std::vector<aam::AnnotatedImage> photos = aam::readDataset({a.folder}, true);
    const std::unique_ptr<aam::build::GenericLandmarker> landmarker =
        aam::build::openDlibLandmarker(a.landmarks_model.empty() ? aam::build::defaultLandmarkerModel() : a.landmarks_model);
    const aam::fit::Fitting fitting = aam::fit::makeFitting(model, "project-out", "luminance");
    std::optional<aam::fit::PointRegressor> refiner;
    if (!a.refine.empty())
        refiner = aam::fit::trainRefiner(aam::readDataset({a.refine}, true), model);
    Misses generic(pairs.size()), fits(pairs.size()), refined(pairs.size());
    int undetected = 0, lost = 0;
    for (const aam::AnnotatedImage& photo : photos) {
        for (const PointPair& p : pairs)
            if (p.hand >= aam::pointCount(photo.points))
                aam::failAt(photo.landmark_path, 0, "has " + std::to_string(aam::pointCount(photo.points)) +
                                                        " points; --pairs names point " + std::to_string(p.hand));
        const cv::Mat image = aam::loadImage(photo.image_path, model.channels);
        const cv::Mat grey = aam::greyOf(image);  // what the landmarker and the regressor read
        const std::vector<aam::build::GenericFace> faces = landmarker->findFaces(grey);
        const aam::fit::ImagePyramid pyramid = aam::fit::buildPyramid(fitting.fm, image, photo.image_path);
        const aam::fit::FitResult fit = aam::fit::fitAutomatic(fitting.fm, pyramid, fitting.options);
        if (fit.points.size() == 0)
            aam::failAt(photo.image_path, 0, fit.reason);
        lost += !fit.converged;
        if (faces.empty()) {  // nothing to compare the fit with either: both left out
            ++undetected;
            std::fprintf(stderr, "%s: no face detected\n", photo.image_path.c_str());
            continue;
        }
        generic.add(faces.front().points, photo.points, pairs);
        fits.add(fit.points, photo.points, pairs);
        if (refiner)
            refined.add(aam::fit::applyPointRegressor(*refiner, grey, fit.points), photo.points, pairs);
    }
    if (generic.photos() == 0)
        aam::fail(a.folder + ": the landmarker found no face in any photo");
    std::printf("%zu photos of %s: the landmarker (%s) found a face in %zu; the model's fits: %d lost\n",
                photos.size(), a.folder.c_str(), landmarker->name().c_str(), generic.photos(), lost);
    std::printf("mean distance from the hand marks, pixels, at each pair (iBUG:hand) and over all, then with each point's\n"
                "mean offset (the schemes' convention) taken out:\n");
    std::printf("%-16s %3s  ", "", "n");
    for (const PointPair& p : pairs)
        std::printf(" %5s", (std::to_string(p.generic) + ":" + std::to_string(p.hand)).c_str());
    std::printf("   %8s   %8s\n", "all", "de-meaned");
    printRow("landmarker", generic, pairs.size());
    printRow("model's fits", fits, pairs.size());
    if (refiner)
        printRow("fits, refined", refined, pairs.size());
    std::printf("mean offset from the hand marks (x,y pixels; y down):\n");
    printOffsets("landmarker", generic, pairs.size());
    printOffsets("model's fits", fits, pairs.size());
    if (refiner)
        printOffsets("fits, refined", refined, pairs.size());
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    Args a;
    CLI::App app{"how close a model's fits and the generic landmarker come to independent hand marks"};
    app.add_option("model", a.model, "an iBUG 68-point model (aam build)")->required();
    app.add_option("folder", a.folder, "photos with hand marks (.pts or .asf) beside them")->required()->check(CLI::ExistingDirectory);
    app.add_option("--pairs", a.pairs, "GENERIC:HAND point pairs, 0-based, comma-separated (default: cootes58's eye and mouth corners)")
        ->capture_default_str();
    app.add_option("--refine", a.refine, "also measure the fits refined by a point regressor trained on the marked photos here")
        ->check(CLI::ExistingDirectory);
    app.add_option("--landmarks-model", a.landmarks_model, "dlib shape predictor file (default: $AAM_LANDMARKS_MODEL or Debian's libdlib-data file)");
    CLI11_PARSE(app, argc, argv);
    try {
        return run(a);
    } catch (const aam::Error& e) {
        std::fprintf(stderr, "aam-hand-marks: %s\n", e.what());
        return 1;
    }
}
