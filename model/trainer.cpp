#include "trainer.h"

#include "error.h"
#include "frame_limits.h"
#include "mesh.h"
#include "pca.h"
#include "procrustes.h"
#include "triangle_raster.h"
#include "float_renderer.h"
#include "texture.h"

#include <chrono>
#include <cmath>

namespace aam {

namespace {

class StageClock {
public:
    explicit StageClock(TrainReport& report) : report_(report), start_(std::chrono::steady_clock::now()) {}
    void lap(const std::string& stage)
    {
        auto now = std::chrono::steady_clock::now();
        report_.timings.push_back({stage, std::chrono::duration<double>(now - start_).count()});
        start_ = now;
    }

private:
    TrainReport& report_;
    std::chrono::steady_clock::time_point start_;
};

int chooseModes(const LinearModel& pca, const ModeChoice& choice)
{
    if (choice.count > 0)
        return std::min(choice.count, pca.modes());
    if (!(choice.share > 0 && choice.share <= 1))
        fail("a variance share must be in (0, 1], got " + std::to_string(choice.share));
    return modesForShare(pca.variances, choice.share);
}

// The photos named in a message about the whole set: the first few of them.
std::string photoList(const std::vector<AnnotatedImage>& images)
{
    std::string list;
    for (std::size_t i = 0; i < images.size() && i < 3; ++i)
        list += (i ? ", " : "") + images[i].image_path;
    return list + (images.size() > 3 ? ", ..." : "");
}

// A set whose shapes or textures do not vary has no modes to learn (copies of one photo); that
// is refused here, before anything is written, instead of dividing by a zero variance later.
void requireVariation(const LinearModel& pca, const char* what, const std::vector<AnnotatedImage>& images)
{
    if (pca.modes() > 0)
        return;
    fail("the " + std::to_string(images.size()) + " training photos (" + photoList(images) + ") have " + what +
         " that do not vary: are they copies of one photo? A model needs photos of different poses or expressions");
}

Shape toFrame(const Shape& aligned, const FrameMapping& m)
{
    Shape out = aligned * m.scale;
    for (int k = 0; k < pointCount(out); ++k) {
        out[2 * k] += m.dx;
        out[2 * k + 1] += m.dy;
    }
    return out;
}

}  // namespace

FrameMapping buildReferenceFrame(const Shape& unit_mean, const TrainOptions& options, ReferenceFrame& frame)
{
    if (!(options.face_width >= 8 && options.face_width <= 4096))
        fail("face width must be between 8 and 4096 pixels, got " + std::to_string(options.face_width));
    double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
    for (int k = 0; k < pointCount(unit_mean); ++k) {
        minx = std::min(minx, unit_mean[2 * k]);
        maxx = std::max(maxx, unit_mean[2 * k]);
        miny = std::min(miny, unit_mean[2 * k + 1]);
        maxy = std::max(maxy, unit_mean[2 * k + 1]);
    }
    FrameMapping m;
    m.scale = options.face_width / (maxx - minx);
    // A border of a few pixels keeps the border fill and bilinear neighbours inside the frame.
    const double border = kBorderFill + 1;
    m.dx = border - minx * m.scale;
    m.dy = border - miny * m.scale;
    frame.width = int(std::ceil((maxx - minx) * m.scale + 2 * border)) + 1;
    frame.height = int(std::ceil((maxy - miny) * m.scale + 2 * border)) + 1;
    frame.mean_shape = toFrame(unit_mean, m);
    frame.sampling = options.sampling;
    frame.subdivisions = options.sampling == Sampling::Subdivide ? options.subdivisions : 0;
    return m;
}

AamModel train(const std::vector<AnnotatedImage>& images, const TrainOptions& options, TrainReport& report,
               const Progress& progress, const ImageSource& source)
{
    auto tell = [&](const std::string& stage, int done, int total) {
        if (progress)
            progress(stage, done, total);
    };
    if (images.size() < 2)
        fail("training needs at least two annotated photos, got " + std::to_string(images.size()));
    StageClock clock(report);
    AamModel model;
    model.channels = options.color ? 3 : 1;
    report.images = int(images.size());
    report.points = pointCount(images.front().points);

    // 1-2. Weighted generalised Procrustes alignment.
    tell("aligning shapes", 0, 0);
    std::vector<Shape> shapes;
    for (const auto& a : images)
        shapes.push_back(a.points);
    ProcrustesResult gpa = generalisedProcrustes(shapes, options.procrustes_tolerance);
    model.point_weights = gpa.weights;

    // Reference frame, mesh and sample points.
    ReferenceFrame& frame = model.frame;
    FrameMapping mapping = buildReferenceFrame(gpa.mean, options, frame);
    report.procrustes_iterations = gpa.iterations;
    report.procrustes_residual = gpa.residual * mapping.scale;
    report.procrustes_converged = gpa.converged;
    std::string mesh_name = "Delaunay mesh";
    if (!options.mesh.empty()) {
        frame.triangles = options.mesh;
        mesh_name = "the given mesh";
    } else if (!options.mesh_path.empty()) {
        frame.triangles = readMesh(options.mesh_path, report.points);
        mesh_name = options.mesh_path;
    } else {
        frame.triangles = delaunay(frame.mean_shape);
    }
    checkMesh(mesh_name, frame.triangles, frame.mean_shape);
    if (frame.sampling == Sampling::Dense) {
        frame.samples = densePixels(frame.mean_shape, frame.triangles, frame.width, frame.height);
    } else {
        if (options.subdivisions < 0 || options.subdivisions > 8)
            fail("subdivision rounds must be 0..8, got " + std::to_string(options.subdivisions));
        Subdivision sub = subdivide(frame.mean_shape, frame.triangles, options.subdivisions);
        frame.samples = std::move(sub.points);
        frame.sample_triangles = std::move(sub.triangles);
    }
    if (const std::string problem = frameSizeProblem(frame); !problem.empty())
        fail("cannot use this reference frame: " + problem);
    report.samples = model.sampleCount();
    report.triangles = int(frame.triangles.size());
    clock.lap("alignment and reference frame");

    // 6. Shape model, in reference-frame pixels.
    const Eigen::Index m = Eigen::Index(images.size());
    Mat shape_data(2 * report.points, m);
    for (Eigen::Index i = 0; i < m; ++i)
        shape_data.col(i) = toFrame(gpa.aligned[std::size_t(i)], mapping);
    LinearModel shape_pca = pcaOfColumns(shape_data);
    requireVariation(shape_pca, "aligned shapes", images);
    model.shape = keepModes(shape_pca, chooseModes(shape_pca, options.shape_modes));
    clock.lap("shape PCA");

    // 4. Texture sampling through the mesh.
    Mat raw(Eigen::Index(frame.samples.size()) * model.channels, m);
    for (Eigen::Index i = 0; i < m; ++i) {
        const auto& a = images[std::size_t(i)];
        tell("sampling textures", int(i), int(m));
        cv::Mat img = source ? source(a, model.channels) : loadImage(a.image_path, model.channels);
        raw.col(i) = sampleTexture(img, a.points, frame);
    }
    tell("sampling textures", int(m), int(m));
    clock.lap("texture sampling");

    // 5. Photometric normalisation, iterated until the mean is stable.
    tell("normalising textures", 0, 0);
    std::vector<std::string> photo_paths;
    for (const auto& a : images)
        photo_paths.push_back(a.image_path);
    NormalisationResult norm = normaliseTextures(raw, options.photometric_tolerance, 100, photo_paths);
    report.photometric_iterations = norm.iterations;
    report.photometric_change = norm.change;
    report.photometric_converged = norm.converged;
    model.alpha = model.beta = 0;
    for (const auto& p : norm.photometric) {
        model.alpha += p.alpha / double(m);
        model.beta += p.beta / double(m);
    }
    raw.resize(0, 0);
    clock.lap("photometric normalisation");

    // 7. Texture model.
    tell("texture PCA", 0, 0);
    LinearModel texture_pca = pcaOfColumns(norm.textures);
    requireVariation(texture_pca, "normalised textures", images);
    model.texture = keepModes(texture_pca, chooseModes(texture_pca, options.texture_modes));
    clock.lap("texture PCA");

    // 8. Combined appearance model: b = [r b_s ; b_g], r^2 = total texture / total shape variance.
    tell("appearance PCA", 0, 0);
    model.shape_weight = std::sqrt(texture_pca.variances.sum() / shape_pca.variances.sum());
    const Eigen::Index ts = model.shape.modes(), tg = model.texture.modes();
    Mat b(ts + tg, m);
    b.topRows(ts) = model.shape_weight * (model.shape.basis.transpose() * (shape_data.colwise() - model.shape.mean));
    b.bottomRows(tg) = model.texture.basis.transpose() * (norm.textures.colwise() - model.texture.mean);
    LinearModel appearance_pca = pcaOfColumns(b);
    requireVariation(appearance_pca, "appearances", images);
    model.appearance = keepModes(appearance_pca, chooseModes(appearance_pca, options.appearance_modes));
    // b has zero mean by construction (projections of centred data); keep it exactly zero.
    model.appearance.mean = Vec::Zero(ts + tg);
    for (Eigen::Index i = 0; i < m; ++i)
        model.training_params.push_back(
            {images[std::size_t(i)].name, model.appearance.basis.transpose() * b.col(i)});
    clock.lap("appearance PCA");
    return model;
}

}  // namespace aam
