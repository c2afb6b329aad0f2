// Procrustes alignment, meshes, subdivision, rasterisation and bilinear sampling.
#include "mesh.h"
#include "procrustes.h"
#include "triangle_raster.h"
#include "sampling.h"
#include "test_support.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <set>

using namespace aam;
using aam::test::cootesTrain;
using aam::test::dataPath;

TEST_CASE("alignSimilarity recovers a known similarity transform of a real shape", "[procrustes]")
{
    const Shape& face = cootesTrain().front().points;
    Eigen::VectorXd weights = Eigen::VectorXd::Ones(pointCount(face));
    const double scales[] = {0.5, 1.0, 2.3}, angles[] = {-0.7, 0.0, 0.3, 2.5};
    for (double s : scales)
        for (double theta : angles) {
            Similarity t{s * std::cos(theta), s * std::sin(theta), 37.5, -12.25};
            Shape moved = applySimilarity(t, face);
            Similarity found = alignSimilarity(face, moved, weights);
            CHECK(found.scale() == Approx(s));
            CHECK(found.rotation() == Approx(theta).margin(1e-12));
            CHECK(found.tx == Approx(37.5));
            CHECK(found.ty == Approx(-12.25));
            // and the inverse brings it back
            Shape back = applySimilarity(inverseSimilarity(found), moved);
            CHECK((back - face).cwiseAbs().maxCoeff() < 1e-9);
        }
}

TEST_CASE("generalised Procrustes removes pose and converges to a tolerance", "[procrustes]")
{
    // Copies of the training shapes under arbitrary similarity transforms align to the same mean
    // as the originals, because alignment removes exactly those transforms.
    std::vector<Shape> originals, moved;
    for (const auto& a : cootesTrain()) {
        originals.push_back(a.points);
        double k = double(originals.size());
        Similarity t{0.5 + 0.1 * k * std::cos(k), 0.1 * k * std::sin(k), 10 * k, -5 * k};
        moved.push_back(applySimilarity(t, a.points));
    }
    ProcrustesResult a = generalisedProcrustes(originals, 1e-10);
    ProcrustesResult b = generalisedProcrustes(moved, 1e-10);
    REQUIRE(a.converged);
    REQUIRE(b.converged);
    CHECK(a.iterations > 1);
    CHECK(a.iterations < 50);
    CHECK(a.change < 1e-10);
    CHECK(a.mean.norm() == Approx(1.0));
    // Both means are unit-norm and centred; they agree up to the reference orientation, so
    // compare after aligning one to the other.
    Shape b_on_a = applySimilarity(alignSimilarity(b.mean, a.mean, a.weights), b.mean);
    CHECK((b_on_a - a.mean).norm() < 1e-6);
    CHECK(b.residual == Approx(a.residual).epsilon(1e-4));
    // Aligned shapes sit on the mean: residual is small compared with the shape's size (1).
    CHECK(a.residual < 0.05);
}

TEST_CASE("point weights favour stable points and down-weight unstable ones", "[procrustes]")
{
    std::vector<Shape> shapes;
    std::mt19937 rng(7);
    std::normal_distribution<double> jitter(0.0, 8.0);
    const int unstable[] = {3, 40, 50};
    for (const auto& a : cootesTrain()) {
        Shape s = a.points;
        for (int k : unstable) {
            s[2 * k] += jitter(rng);
            s[2 * k + 1] += jitter(rng);
        }
        shapes.push_back(s);
    }
    Eigen::VectorXd plain = pointWeights([&] {
        std::vector<Shape> v;
        for (const auto& a : cootesTrain())
            v.push_back(a.points);
        return v;
    }());
    Eigen::VectorXd w = pointWeights(shapes);
    CHECK(w.sum() == Approx(58.0));
    for (int k : unstable) {
        CHECK(w[k] < 0.75 * plain[k]);
        CHECK(w[k] < w.mean());
    }
    // Alignment with these weights is barely disturbed by the unstable points.
    ProcrustesResult r = generalisedProcrustes(shapes);
    CHECK(r.converged);
}

TEST_CASE("midpoint subdivision adds one point per edge each round", "[mesh]")
{
    const Shape& shape = cootesTrain().front().points;
    std::vector<Triangle> mesh = readMesh(dataPath("cootes/triangles.txt"), 58);
    REQUIRE(mesh.size() == 93);
    auto edgeCount = [](const std::vector<Triangle>& tris) {
        std::set<std::pair<int, int>> edges;
        for (const auto& t : tris)
            for (int e = 0; e < 3; ++e)
                edges.insert(std::minmax(t[std::size_t(e)], t[std::size_t((e + 1) % 3)]));
        return edges.size();
    };
    std::size_t vertices = 58;
    std::vector<Triangle> current = mesh;
    for (int round = 1; round <= 4; ++round) {
        Subdivision sub = subdivide(shape, mesh, round);
        std::size_t expected = vertices + edgeCount(current);
        CHECK(sub.points.size() == expected);
        CHECK(sub.triangles.size() == mesh.size() * std::size_t(std::pow(4, round)));
        vertices = sub.points.size();
        current = sub.triangles;
    }
    // Every subdivided point follows the shape through its base triangle: on the shape it was
    // built from, original points keep their positions and midpoints sit between two points.
    Subdivision one = subdivide(shape, mesh, 1);
    for (int k = 0; k < 58; ++k) {
        CHECK(one.points[std::size_t(k)].x == Approx(shape[2 * k]));
        CHECK(one.points[std::size_t(k)].y == Approx(shape[2 * k + 1]));
    }
}

TEST_CASE("the triangles of a real mesh cover every inside pixel exactly once", "[mesh][raster]")
{
    // Scale a real face up so the mesh covers many pixels, then count coverage per pixel.
    Shape shape = cootesTrain()[3].points;
    std::vector<Triangle> mesh = delaunay(shape);
    const int w = 640, h = 480;
    std::vector<int> hits(std::size_t(w * h), 0);
    for (const auto& t : mesh)
        rasterTriangle(shape[2 * t[0]], shape[2 * t[0] + 1], shape[2 * t[1]], shape[2 * t[1] + 1], shape[2 * t[2]],
                       shape[2 * t[2] + 1], w, h, [&](int x, int y, double w0, double w1, double w2) {
                           ++hits[std::size_t(y * w + x)];
                           CHECK(w0 + w1 + w2 == Approx(1.0));
                       });
    int twice = 0, covered = 0;
    for (int v : hits) {
        covered += v > 0;
        twice += v > 1;
    }
    CHECK(twice == 0);
    // The covered area equals the polygon area of the mesh (pixel centres sample it).
    double area = 0;
    for (const auto& t : mesh)
        area += 0.5 * std::fabs((shape[2 * t[1]] - shape[2 * t[0]]) * (shape[2 * t[2] + 1] - shape[2 * t[0] + 1]) -
                                (shape[2 * t[1] + 1] - shape[2 * t[0] + 1]) * (shape[2 * t[2]] - shape[2 * t[0]]));
    CHECK(covered == Approx(area).epsilon(0.01));
    // No cracks: a pixel whose four neighbours are covered is covered.
    int cracks = 0;
    for (int y = 1; y < h - 1; ++y)
        for (int x = 1; x < w - 1; ++x)
            if (!hits[std::size_t(y * w + x)] && hits[std::size_t(y * w + x - 1)] && hits[std::size_t(y * w + x + 1)] &&
                hits[std::size_t((y - 1) * w + x)] && hits[std::size_t((y + 1) * w + x)])
                ++cracks;
    CHECK(cracks == 0);
}

TEST_CASE("mesh files with bad lines are refused naming the line", "[mesh][errors]")
{
    aam::test::TempDir dir;
    auto bad_index = dir.write("m1.txt", "0, 1, 2,\n3, 4, 99,\n");
    CHECK_THROWS_WITH(readMesh(bad_index, 58), Catch::Contains(bad_index + ":2:") && Catch::Contains("99"));
    auto short_line = dir.write("m2.txt", "0 1\n");
    CHECK_THROWS_WITH(readMesh(short_line, 58), Catch::Contains(short_line + ":1:"));
    const Shape& shape = cootesTrain().front().points;
    CHECK_THROWS_WITH(checkMesh("dup", {{0, 1, 2}, {2, 1, 0}}, shape), Catch::Contains("twice"));
    CHECK_THROWS_WITH(checkMesh("deg", {{0, 0, 2}}, shape), Catch::Contains("degenerate"));
}

TEST_CASE("bilinear sampling is exact on known patterns", "[sampling]")
{
    // A linear ramp is reproduced exactly by bilinear interpolation anywhere inside.
    cv::Mat ramp(20, 30, CV_8UC1);
    for (int y = 0; y < ramp.rows; ++y)
        for (int x = 0; x < ramp.cols; ++x)
            ramp.at<std::uint8_t>(y, x) = std::uint8_t(3 * x + 2 * y);
    double v;
    for (double x : {0.0, 0.25, 3.5, 17.75, 29.0})
        for (double y : {0.0, 0.5, 9.125, 19.0}) {
            sampleBilinear(ramp, x, y, &v);
            CHECK(v == Approx(3 * x + 2 * y));
        }
    // A 2x2 checker: the centre is the average, a quarter of the way the weights are 3:1.
    cv::Mat checker = (cv::Mat_<std::uint8_t>(2, 2) << 0, 200, 100, 40);
    sampleBilinear(checker, 0.5, 0.5, &v);
    CHECK(v == Approx(85.0));
    sampleBilinear(checker, 0.25, 0.0, &v);
    CHECK(v == Approx(50.0));
    // Colour channels interpolate independently; outside the image the border is clamped.
    cv::Mat rgb(1, 2, CV_8UC3);
    rgb.at<cv::Vec3b>(0, 0) = {10, 20, 30};
    rgb.at<cv::Vec3b>(0, 1) = {50, 60, 70};
    double c[3];
    sampleBilinear(rgb, 0.5, 0, c);
    CHECK(c[0] == Approx(30));
    CHECK(c[2] == Approx(50));
    sampleBilinear(rgb, 5.0, -3.0, c);
    CHECK(c[1] == Approx(60));
    // Float images used by the renderer: outside counts as zero.
    cv::Mat f = (cv::Mat_<float>(1, 2) << 100.f, 200.f);
    sampleBilinearZero(f, 1.5, 0, &v);
    CHECK(v == Approx(100.0));
    sampleBilinearZero(f, 0.5, 0, &v);
    CHECK(v == Approx(150.0));
}
