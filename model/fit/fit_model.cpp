#include "fit_model.h"

#include "error.h"
#include "triangle_raster.h"
#include "float_renderer.h"

#include <Eigen/Cholesky>
#include <opencv2/imgproc.hpp>
#include <cmath>

namespace aam::fit {

namespace {

// Reference images are padded so that the pyramid's filter and the gradients near the mesh see
// extended texture, never the image border. A multiple of 4 keeps every level's pad whole.
constexpr int kPad = 8;

int fitChannelCount(const AamModel& model, FitChannels channels)
{
    return model.channels == 3 && channels == FitChannels::All ? 3 : 1;
}

// A model texture (samples x model channels) as the values fitting compares: luminance of a
// colour texture (the same weights cv::cvtColor uses for the photo), or the texture itself.
Vec toFitChannels(const AamModel& model, int fit_channels, const Vec& texture)
{
    if (model.channels == fit_channels)
        return texture;
    const Eigen::Index n = model.sampleCount();
    Vec out(n);
    for (Eigen::Index i = 0; i < n; ++i)
        out[i] = 0.299 * texture[3 * i] + 0.587 * texture[3 * i + 1] + 0.114 * texture[3 * i + 2];
    return out;
}

// For every padded reference pixel outside the rasterised texture, the nearest pixel inside it:
// textures are extended by copying along it, so that blurring and gradients at the mesh border
// see face, not black.
struct Extension {
    cv::Mat known;                 // CV_8UC1, 255 where the raster puts texture
    std::vector<int> source;       // per pixel (row-major): the pixel it copies
};

Extension buildExtension(const std::vector<ReferencePixel>& raster, int width, int height)
{
    Extension e;
    e.known = cv::Mat(height, width, CV_8UC1, cv::Scalar(0));
    for (const ReferencePixel& p : raster)
        e.known.at<std::uint8_t>(p.y + kPad, p.x + kPad) = 255;
    cv::Mat unknown = 255 - e.known, distance, labels;
    cv::distanceTransform(unknown, distance, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    std::vector<int> label_pixel(std::size_t(width) * height + 1, 0);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            if (e.known.at<std::uint8_t>(y, x))
                label_pixel[std::size_t(labels.at<int>(y, x))] = y * width + x;
    e.source.resize(std::size_t(width) * height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            e.source[std::size_t(y) * width + x] = label_pixel[std::size_t(labels.at<int>(y, x))];
    return e;
}

// A texture (samples x channels, fit channels) laid out as a padded, extended reference image.
cv::Mat textureImage(const std::vector<ReferencePixel>& raster, const Extension& ext, int channels, const Vec& texture)
{
    const int width = ext.known.cols, height = ext.known.rows;
    cv::Mat image(height, width, CV_32FC(channels), cv::Scalar::all(0));
    for (const ReferencePixel& p : raster) {
        float* px = image.ptr<float>(p.y + kPad) + (p.x + kPad) * channels;
        for (int c = 0; c < channels; ++c) {
            double g = 0;
            for (int k = 0; k < 3; ++k)
                if (p.weight[std::size_t(k)] != 0)
                    g += p.weight[std::size_t(k)] * texture[Eigen::Index(p.sample[std::size_t(k)]) * channels + c];
            px[c] = float(g);
        }
    }
    float* data = image.ptr<float>();
    for (int i = 0; i < width * height; ++i)
        if (!ext.known.data[i])
            for (int c = 0; c < channels; ++c)
                data[i * channels + c] = data[ext.source[std::size_t(i)] * channels + c];
    return image;
}

cv::Mat downTo(const cv::Mat& image, int halvings)
{
    cv::Mat out = image;
    for (int i = 0; i < halvings; ++i) {
        cv::Mat next;
        cv::pyrDown(out, next);
        out = next;
    }
    return out;
}

// Values and central-difference gradients of an image at the level's pixels.
void sampleAt(const cv::Mat& image, const std::vector<LevelPixel>& pixels, int channels, Eigen::Ref<Vec> value,
              Eigen::Ref<Vec> gx, Eigen::Ref<Vec> gy)
{
    for (std::size_t n = 0; n < pixels.size(); ++n) {
        const int x = pixels[n].x, y = pixels[n].y;
        const int xl = std::max(x - 1, 0), xr = std::min(x + 1, image.cols - 1);
        const int yu = std::max(y - 1, 0), yd = std::min(y + 1, image.rows - 1);
        for (int c = 0; c < channels; ++c) {
            const Eigen::Index r = Eigen::Index(n) * channels + c;
            value[r] = image.ptr<float>(y)[x * channels + c];
            gx[r] = (image.ptr<float>(y)[xr * channels + c] - image.ptr<float>(y)[xl * channels + c]) / (xr - xl);
            gy[r] = (image.ptr<float>(yd)[x * channels + c] - image.ptr<float>(yu)[x * channels + c]) / (yd - yu);
        }
    }
}

void rasterLevel(FitLevel& level, const std::vector<Triangle>& triangles)
{
    level.triangle_pixels.resize(triangles.size());
    level.edge_inverse.resize(triangles.size());
    const Shape& m = level.mesh;
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        const Triangle& tri = triangles[t];
        level.triangle_pixels[t].first = int(level.pixels.size());
        rasterTriangle(m[2 * tri[0]], m[2 * tri[0] + 1], m[2 * tri[1]], m[2 * tri[1] + 1], m[2 * tri[2]],
                       m[2 * tri[2] + 1], level.width, level.height,
                       [&](int x, int y, double w0, double w1, double w2) {
                           level.pixels.push_back({x, y, int(t), float(w0), float(w1), float(w2)});
                       });
        level.triangle_pixels[t].count = int(level.pixels.size()) - level.triangle_pixels[t].first;
        const double e00 = m[2 * tri[1]] - m[2 * tri[0]], e01 = m[2 * tri[2]] - m[2 * tri[0]];
        const double e10 = m[2 * tri[1] + 1] - m[2 * tri[0] + 1], e11 = m[2 * tri[2] + 1] - m[2 * tri[0] + 1];
        const double det = e00 * e11 - e01 * e10;
        level.edge_inverse[t] = {e11 / det, -e01 / det, -e10 / det, e00 / det};
    }
}

// The similarity (4 vectors about the mesh's centroid) and the shape modes, orthonormalised
// together (Gram-Schmidt in that order, so the similarity stays first and exact). `source`
// receives, per column, the mode it came from (-1 for the similarity).
Eigen::MatrixXd shapeBasis(const Shape& mesh, const Mat& modes, double scale, std::vector<int>& source)
{
    const int points = pointCount(mesh);
    double cx = 0, cy = 0;
    for (int k = 0; k < points; ++k) {
        cx += mesh[2 * k] / points;
        cy += mesh[2 * k + 1] / points;
    }
    Eigen::MatrixXd basis(2 * points, 4 + modes.cols());
    for (int k = 0; k < points; ++k) {
        const double x = mesh[2 * k] - cx, y = mesh[2 * k + 1] - cy;
        basis.row(2 * k).head<4>() << x, -y, 1, 0;
        basis.row(2 * k + 1).head<4>() << y, x, 0, 1;
    }
    basis.rightCols(modes.cols()) = modes * scale;
    int kept = 0;
    for (Eigen::Index j = 0; j < basis.cols(); ++j) {
        Eigen::VectorXd v = basis.col(j);
        const double before = v.norm();
        for (int i = 0; i < kept; ++i)
            v -= basis.col(i).dot(v) * basis.col(i);
        if (v.norm() < 1e-6 * before)
            continue;  // a mode the similarity already spans
        basis.col(kept++) = v / v.norm();
        source.push_back(int(j) - 4);
    }
    return basis.leftCols(kept);
}

// dW/dp at every value (a pixel's channels share it): a pixel moves with the vertices of its
// triangle by its barycentric weights.
void buildJacobian(FitLevel& level, const std::vector<Triangle>& triangles)
{
    const int k = level.channels;
    const Eigen::Index values = Eigen::Index(level.pixels.size()) * k, p = level.shape_basis.cols();
    level.jacobian_x.resize(values, p);
    level.jacobian_y.resize(values, p);
    for (Eigen::Index r = 0; r < values; ++r) {
        const LevelPixel& px = level.pixels[std::size_t(r / k)];
        const Triangle& t = triangles[std::size_t(px.triangle)];
        const auto& b = level.shape_basis;
        level.jacobian_x.row(r) =
            (px.w0 * b.row(2 * t[0]) + px.w1 * b.row(2 * t[1]) + px.w2 * b.row(2 * t[2])).cast<float>();
        level.jacobian_y.row(r) =
            (px.w0 * b.row(2 * t[0] + 1) + px.w1 * b.row(2 * t[1] + 1) + px.w2 * b.row(2 * t[2] + 1)).cast<float>();
    }
}

// Steepest-descent images of a template with gradient (gx, gy): one row per value.
Eigen::MatrixXd steepestDescent(const FitLevel& level, const Vec& gx, const Vec& gy)
{
    return gx.asDiagonal() * level.jacobian_x.cast<double>() + gy.asDiagonal() * level.jacobian_y.cast<double>();
}

FitLevel buildLevel(const AamModel& model, int fit_channels, int halvings, const std::vector<ReferencePixel>& raster,
                    const Extension& ext)
{
    FitLevel level;
    level.scale = std::ldexp(1.0, -halvings);
    level.channels = fit_channels;
    const cv::Mat mean_image = downTo(textureImage(raster, ext, fit_channels,
                                                   toFitChannels(model, fit_channels, model.texture.mean)),
                                      halvings);
    level.width = mean_image.cols;
    level.height = mean_image.rows;
    level.mesh = (model.frame.mean_shape.array() + kPad) * level.scale;
    rasterLevel(level, model.frame.triangles);
    if (level.pixels.size() < 16)
        fail("the model's reference frame is too small to fit at 1/" + std::to_string(1 << halvings) + " size");

    const Eigen::Index values = Eigen::Index(level.pixels.size()) * fit_channels;
    Vec mean(values), gx(values), gy(values);
    sampleAt(mean_image, level.pixels, fit_channels, mean, gx, gy);
    // The template is the mean texture as the photo's own normalisation will see it.
    const double offset = mean.mean();
    const double sd = std::sqrt((mean.array() - offset).square().mean());
    mean = (mean.array() - offset) / sd;
    gx /= sd;
    gy /= sd;

    // Appearance modes at this level, made orthogonal to the constant and the template (what
    // normalisation removes) and to each other; gradients follow the same linear combinations.
    const Eigen::Index m = model.texture.modes();
    Eigen::MatrixXd modes(values, m), mgx(values, m), mgy(values, m);
    for (Eigen::Index j = 0; j < m; ++j) {
        const cv::Mat image = downTo(
            textureImage(raster, ext, fit_channels, toFitChannels(model, fit_channels, model.texture.basis.col(j))),
            halvings);
        Vec v(values), vx(values), vy(values);
        sampleAt(image, level.pixels, fit_channels, v, vx, vy);
        modes.col(j) = v;
        mgx.col(j) = vx;
        mgy.col(j) = vy;
    }
    const double root = std::sqrt(double(values));
    const Vec unit_mean = mean / root;
    Eigen::MatrixXd kept(values, m), kept_x(values, m), kept_y(values, m);
    int count = 0;
    for (Eigen::Index j = 0; j < m; ++j) {
        Vec v = modes.col(j), vx = mgx.col(j), vy = mgy.col(j);
        const double before = v.norm();
        v.array() -= v.mean();  // the constant has no gradient
        const double along_mean = unit_mean.dot(v);
        v -= along_mean * unit_mean;
        vx -= along_mean * gx / root;
        vy -= along_mean * gy / root;
        for (int i = 0; i < count; ++i) {
            const double d = kept.col(i).dot(v);
            v -= d * kept.col(i);
            vx -= d * kept_x.col(i);
            vy -= d * kept_y.col(i);
        }
        const double norm = v.norm();
        if (norm < 1e-6 * before)
            continue;
        kept.col(count) = v / norm;
        kept_x.col(count) = vx / norm;
        kept_y.col(count) = vy / norm;
        ++count;
    }
    level.mean = mean.cast<float>();
    level.mean_gradient_x = gx.cast<float>();
    level.mean_gradient_y = gy.cast<float>();
    level.modes = kept.leftCols(count).cast<float>();
    level.modes_gradient_x = kept_x.leftCols(count).cast<float>();
    level.modes_gradient_y = kept_y.leftCols(count).cast<float>();
    Eigen::MatrixXd projected(values, count + 2);
    projected.col(0).setConstant(1.0 / root);
    projected.col(1) = unit_mean;
    projected.rightCols(count) = kept.leftCols(count);
    level.projected = projected.cast<float>();

    std::vector<int> source;
    level.shape_basis = shapeBasis(level.mesh, model.shape.basis, level.scale, source);
    level.parameter_precision = Eigen::VectorXd::Zero(level.parameters());
    for (std::size_t j = 0; j < source.size(); ++j)
        if (source[j] >= 0)
            level.parameter_precision[Eigen::Index(j)] =
                1.0 / (model.shape.variances[source[j]] * level.scale * level.scale);
    buildJacobian(level, model.frame.triangles);

    // Project-out: the steepest-descent images with the appearance and the photometric
    // normalisation taken out, and their Hessian, once.
    Eigen::MatrixXd sd_images = steepestDescent(level, gx, gy);
    sd_images -= projected * (projected.transpose() * sd_images);
    level.project_out_hessian = sd_images.transpose() * sd_images;
    level.project_out_sd_t = sd_images.transpose().cast<float>();
    return level;
}

// The mean texture de-normalised to grey levels, cropped to the mean shape's bounding box.
cv::Mat meanFace(const AamModel& model, const std::vector<ReferencePixel>& raster, const Extension& ext)
{
    const Vec grey = toFitChannels(model, 1, model.texture.mean) * model.alpha;
    const cv::Mat image = textureImage(raster, ext, 1, grey.array() + model.beta);
    const cv::Rect2d m = boundingBox(model.frame.mean_shape);
    const cv::Rect box(int(std::lround(m.x)) + kPad, int(std::lround(m.y)) + kPad, int(std::lround(m.width)) + 1,
                       int(std::lround(m.height)) + 1);
    return image(box & cv::Rect(0, 0, image.cols, image.rows)).clone();
}

}  // namespace

cv::Rect2d boundingBox(const Shape& s)
{
    double minx = s[0], maxx = s[0], miny = s[1], maxy = s[1];
    for (int k = 1; k < pointCount(s); ++k) {
        minx = std::min(minx, s[2 * k]);
        maxx = std::max(maxx, s[2 * k]);
        miny = std::min(miny, s[2 * k + 1]);
        maxy = std::max(maxy, s[2 * k + 1]);
    }
    return {minx, miny, maxx - minx, maxy - miny};
}

FitModel buildFitModel(const AamModel& model, const FitModelOptions& options)
{
    if (model.shape.modes() < 1)
        fail("the model has no shape modes; fitting needs at least one");
    if (model.texture.modes() < 1)
        fail("the model has no texture modes; fitting needs at least one");
    if (model.appearanceModes() < 1)
        fail("the model has no appearance modes; fitting needs at least one");
    if (options.levels < 1 || options.levels > 4)
        fail("fitting uses 1 to 4 pyramid levels, not " + std::to_string(options.levels));
    FitModel fm;
    fm.model = &model;
    fm.fit_channels = model.channels == 3 ? options.channels : FitChannels::Luminance;
    const int fit_channels = fitChannelCount(model, fm.fit_channels);
    const std::vector<ReferencePixel> raster = referenceRaster(model);
    const Extension ext = buildExtension(raster, model.frame.width + 2 * kPad, model.frame.height + 2 * kPad);
    for (int halvings = options.levels - 1; halvings >= 0; --halvings)
        fm.levels.push_back(buildLevel(model, fit_channels, halvings, raster, ext));

    fm.vertex_triangles.resize(std::size_t(model.pointCount()));
    for (std::size_t t = 0; t < model.frame.triangles.size(); ++t)
        for (int v : model.frame.triangles[t])
            fm.vertex_triangles[std::size_t(v)].push_back(int(t));
    fm.shape_sd = model.shape.variances.array().sqrt();

    fm.mean_face = meanFace(model, raster, ext);

    return fm;
}

}  // namespace aam::fit
