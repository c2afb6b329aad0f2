#include "texture.h"

#include "error.h"
#include "mesh.h"
#include "sampling.h"

#include <cmath>

namespace aam {

Vec sampleTexture(const cv::Mat& image, const Shape& points, const ReferenceFrame& frame)
{
    const int channels = image.channels();
    Vec g(Eigen::Index(frame.samples.size()) * channels);
    double value[3];
    for (std::size_t i = 0; i < frame.samples.size(); ++i) {
        double x, y;
        samplePosition(frame.samples[i], frame.triangles, points, x, y);
        sampleBilinear(image, x, y, value);
        for (int c = 0; c < channels; ++c)
            g[Eigen::Index(i) * channels + c] = value[c];
    }
    return g;
}

Vec standardise(const Vec& g)
{
    Vec centred = g.array() - g.mean();
    double sd = std::sqrt(centred.squaredNorm() / double(g.size()));
    if (!(sd > 0))
        fail("the face's texture is flat (every sample the same level: a blank or tiny photo?); cannot normalise it");
    return centred / sd;
}

Photometric normaliseTexture(const Vec& raw, const Vec& mean, Vec& normalised)
{
    Photometric p;
    p.beta = raw.mean();
    p.alpha = (raw.array() - p.beta).matrix().dot(mean) / double(raw.size());
    if (!(std::fabs(p.alpha) > 1e-12))
        fail("the face's texture is uncorrelated with the mean texture (a blank or tiny photo?); cannot normalise it");
    normalised = (raw.array() - p.beta) / p.alpha;
    return p;
}

namespace {

// Runs `step` on the texture of photo `column`; its aam::Error then names the photo.
template <class Step>
auto forPhoto(Eigen::Index column, const std::vector<std::string>& names, Step&& step)
{
    try {
        return step();
    } catch (const Error& e) {
        if (std::size_t(column) < names.size())
            failAt(names[std::size_t(column)], 0, e.what());
        throw;
    }
}

}  // namespace

NormalisationResult normaliseTextures(const Mat& raw, double tolerance, int max_iterations,
                                      const std::vector<std::string>& names)
{
    NormalisationResult r;
    const Eigen::Index n = raw.rows(), m = raw.cols();
    r.textures.resize(n, m);
    r.photometric.resize(std::size_t(m));
    r.mean = forPhoto(0, names, [&] { return standardise(raw.col(0)); });
    for (r.iterations = 1; r.iterations <= max_iterations; ++r.iterations) {
        for (Eigen::Index i = 0; i < m; ++i) {
            Vec g;
            r.photometric[std::size_t(i)] = forPhoto(i, names, [&] { return normaliseTexture(raw.col(i), r.mean, g); });
            r.textures.col(i) = g;
        }
        Vec next = standardise(r.textures.rowwise().mean());
        r.change = std::sqrt((next - r.mean).squaredNorm() / double(n));
        r.mean = next;
        if (r.change < tolerance) {
            r.converged = true;
            break;
        }
    }
    r.iterations = std::min(r.iterations, max_iterations);
    // Normalise once more against the final mean so textures and mean agree exactly.
    for (Eigen::Index i = 0; i < m; ++i) {
        Vec g;
        r.photometric[std::size_t(i)] = forPhoto(i, names, [&] { return normaliseTexture(raw.col(i), r.mean, g); });
        r.textures.col(i) = g;
    }
    return r;
}

}  // namespace aam
