// The iBUG 68-point scheme's mesh and point groups (docs/build.md).
#include "ibug68.h"

namespace aam::build {

// The 109-triangle mesh of data/video/*/triangles.txt (0-based): the jaw closed around the face,
// the inner lips their own triangles so that an open mouth stretches them, not the cheeks.
const std::vector<Triangle>& ibug68Mesh()
{
    static const std::vector<Triangle> mesh = {
    {36, 0, 17}, {0, 36, 1}, {61, 62, 67}, {62, 61, 51}, {67, 58, 59}, {58, 67, 66}, {2, 1, 31},
    {55, 65, 64}, {65, 55, 56}, {3, 2, 48}, {9, 56, 10}, {56, 9, 57}, {4, 3, 48}, {66, 62, 65},
    {62, 66, 67}, {5, 4, 48}, {35, 53, 34}, {53, 35, 14}, {6, 5, 59}, {2, 31, 49}, {7, 6, 58},
    {1, 36, 41}, {8, 7, 58}, {9, 8, 57}, {35, 30, 29}, {30, 35, 34}, {11, 10, 55}, {31, 29, 30},
    {29, 31, 39}, {12, 11, 55}, {46, 15, 35}, {15, 46, 45}, {13, 12, 54}, {27, 39, 21}, {39, 27, 28},
    {14, 13, 54}, {39, 31, 40}, {15, 14, 35}, {37, 19, 38}, {19, 37, 18}, {16, 15, 45}, {29, 42, 47},
    {42, 29, 28}, {18, 36, 17}, {36, 18, 37}, {27, 22, 42}, {22, 27, 21}, {23, 21, 20}, {21, 23, 22},
    {19, 20, 38}, {44, 46, 47}, {46, 44, 45}, {20, 21, 38}, {42, 22, 43}, {27, 42, 28}, {22, 23, 43},
    {43, 23, 44}, {23, 24, 44}, {44, 24, 25}, {26, 16, 45}, {25, 26, 45}, {29, 47, 35}, {1, 41, 31},
    {28, 29, 39}, {52, 63, 62}, {63, 52, 53}, {49, 31, 50}, {6, 59, 58}, {31, 30, 32}, {48, 2, 49},
    {33, 51, 50}, {51, 33, 52}, {31, 32, 50}, {32, 30, 33}, {34, 52, 33}, {52, 34, 53}, {32, 33, 50},
    {33, 30, 34}, {53, 14, 54}, {37, 40, 41}, {40, 37, 38}, {40, 38, 39}, {36, 37, 41}, {38, 21, 39},
    {40, 31, 41}, {44, 47, 43}, {44, 25, 45}, {42, 43, 47}, {46, 35, 47}, {5, 48, 59}, {48, 49, 60},
    {49, 50, 61}, {10, 56, 55}, {50, 51, 61}, {64, 63, 53}, {63, 64, 65}, {51, 52, 62}, {53, 54, 64},
    {54, 12, 55}, {54, 55, 64}, {57, 8, 58}, {56, 57, 66}, {49, 61, 60}, {57, 58, 66}, {60, 61, 67},
    {59, 48, 60}, {59, 60, 67}, {56, 66, 65}, {62, 63, 65}
    };
    return mesh;
}

}  // namespace aam::build

#include <cmath>
#include <utility>

namespace aam::build {

namespace {

Eigen::Vector2d point(const Shape& s, int i) { return {s[2 * i], s[2 * i + 1]}; }

Eigen::Vector2d centre(const Shape& s, int first, int last)
{
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int i = first; i <= last; ++i)
        sum += point(s, i);
    return sum / double(last - first + 1);
}

// Soukupova and Cech's eye aspect ratio over the six points of one eye.
double eyeAspect(const Shape& s, int first)
{
    const double width = (point(s, first) - point(s, first + 3)).norm();
    const double gap = (point(s, first + 1) - point(s, first + 5)).norm() + (point(s, first + 2) - point(s, first + 4)).norm();
    return width > 0 ? gap / (2 * width) : 0;
}

double signedArea(const Shape& s, const Triangle& t)
{
    const Eigen::Vector2d a = point(s, t[0]), b = point(s, t[1]), c = point(s, t[2]);
    return (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
}

}  // namespace

FaceMeasures measureFace(const Shape& s)
{
    FaceMeasures m;
    const Eigen::Vector2d left_eye = centre(s, 36, 41), right_eye = centre(s, 42, 47);
    m.eye_distance = (right_eye - left_eye).norm();
    if (m.eye_distance <= 0)
        return m;
    m.eye_opening = (eyeAspect(s, 36) + eyeAspect(s, 42)) / 2;
    m.mouth_opening = (point(s, 62) - point(s, 66)).norm() / m.eye_distance;
    // Distance from the eye line, so that a rolled head does not read as raised brows.
    const Eigen::Vector2d along = (right_eye - left_eye) / m.eye_distance, up(along.y(), -along.x());
    const Eigen::Vector2d eyes = (left_eye + right_eye) / 2;
    m.brow_raise = (centre(s, 17, 26) - eyes).dot(up) / m.eye_distance;
    const double jaw_left = point(s, 0).dot(along), jaw_right = point(s, 16).dot(along);
    if (jaw_right != jaw_left)
        m.turn = (point(s, 30).dot(along) - jaw_left) / (jaw_right - jaw_left) - 0.5;
    const double mouth_down = (centre(s, 48, 59) - eyes).dot(-up);
    if (mouth_down > 0)
        m.nod = (point(s, 30) - eyes).dot(-up) / mouth_down;
    m.roll_deg = std::atan2(along.y(), along.x()) * 180 / M_PI;
    return m;
}

int mergeCrossedLips(Shape& s)
{
    const Eigen::Vector2d corners = point(s, 54) - point(s, 48);
    if (corners.norm() <= 0)
        return 0;
    const Eigen::Vector2d down = Eigen::Vector2d(-corners.y(), corners.x()) / corners.norm();
    int crossed = 0;
    for (auto [upper, lower] : {std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}}) {
        if ((point(s, lower) - point(s, upper)).dot(down) >= 0)
            continue;
        const Eigen::Vector2d middle = (point(s, upper) + point(s, lower)) / 2;
        for (int i : {upper, lower}) {
            s[2 * i] = middle.x();
            s[2 * i + 1] = middle.y();
        }
        ++crossed;
    }
    return crossed;
}

bool foldsOver(const Shape& points, const Shape& reference, const std::vector<Triangle>& mesh)
{
    for (const Triangle& t : mesh) {
        const double ref = signedArea(reference, t);
        // A triangle the reference itself nearly collapses (a closed mouth's inner lips) may
        // turn either way without the face folding.
        if (std::abs(ref) < 1e-9)
            continue;
        if (signedArea(points, t) * ref < 0)
            return true;
    }
    return false;
}

}  // namespace aam::build
