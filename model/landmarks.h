// Landmark files: iBUG .pts (pixel coordinates) and IMM .asf (coordinates relative to the
// image size). Shapes are stacked as (x1, y1, x2, y2, ...), pixels, origin top-left.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace aam {

using Shape = Eigen::VectorXd;  // 2n: x1, y1, ..., xn, yn

inline int pointCount(const Shape& s) { return static_cast<int>(s.size() / 2); }

// The shape moved so that its points' centroid is the origin.
Shape centred(const Shape& s);
// The RMS distance of the points from their centroid: the shape's size.
double rmsRadius(const Shape& s);

// Reads an iBUG .pts file. Errors (aam::Error) name the file and line.
Shape readPts(const std::string& path);

// Reads an IMM .asf file; relative coordinates are scaled by the image size.
Shape readAsf(const std::string& path, int image_width, int image_height);

// The same from text already in memory; `path` names it in errors.
Shape parsePts(const std::string& text, const std::string& path);
Shape parseAsf(const std::string& text, const std::string& path, int image_width, int image_height);

// The frames of an `aam-track --landmarks-out` file ("FRAME TRACKED RESIDUAL x1 y1 ... xn yn"
// lines after a '#' header): the tracked frames' points, with their frame numbers. For a model
// with a 3D shape a frame's line may be followed by "#pose FRAME YAW PITCH ROLL" (degrees): a
// comment to older readers, here the frame's head angles. A line that is not such (a "#pose"
// line naming another frame than the line before it, a second one, angles that are not numbers
// within +-180) is an aam::Error naming the file and the line.
struct TrackedLandmarks {
    std::vector<long> frame;
    std::vector<Shape> points;
    // yaw, pitch, roll (degrees) of each tracked frame, when its "#pose" line was there.
    std::vector<std::optional<Eigen::Vector3d>> angles;
};
TrackedLandmarks readTrackedLandmarks(const std::string& path);
TrackedLandmarks parseTrackedLandmarks(const std::string& text, const std::string& path);

// Reads either kind by extension (.pts or .asf). image size is needed for .asf only.
Shape readLandmarks(const std::string& path, int image_width, int image_height);

// The iBUG .pts text for a shape (the same numbers readPts gives back).
std::string ptsText(const Shape& shape);

// Writes a .pts file atomically (temporary file, then rename).
void writePts(const std::string& path, const Shape& shape);

// Throws naming `path` when a point is not finite or lies outside [0, w] x [0, h].
void checkInsideImage(const std::string& path, const Shape& shape, int width, int height);

}  // namespace aam
