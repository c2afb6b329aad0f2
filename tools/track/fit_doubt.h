// Which tracked frames the avatar call should not send although the fit converged: a fit close
// to the lost threshold, or a jump of the face no head makes in one frame (the mesh slid onto a
// cheek or the background for a frame). The receiver shows the frame before again (a held
// frame), which costs less of the picture than a face drawn in the wrong place.
#pragma once

#include "face_tracker.h"

namespace aam::track {

struct DoubtLimits {
    // A residual beyond this share of the lost threshold is doubtful (1: never).
    double residual_share = 1.0;
    // From one tracked frame to the next: a move of the face's centre beyond this share of the
    // face's width, a change of its size beyond this share, a turn beyond this many radians.
    double move_share = 0.5, scale_share = 0.25, turn = 0.35;
};

class FitDoubt {
public:
    // `face_width`: the model's mean shape's width in reference pixels (pose.scale times it is
    // the face's width in the frame); `lost_residual`: the tracker's lost threshold.
    FitDoubt(DoubtLimits limits, double face_width, double lost_residual)
        : limits_(limits), face_width_(face_width), lost_residual_(lost_residual)
    {
    }
    // Judges a converged frame against the tracked frame before it (sent or not); a frame after
    // a lost one is judged by its residual only.
    bool doubtful(const TrackedFrame& t);
    // The face was lost: the next frame has no frame before it to be compared with.
    void forget() { have_previous_ = false; }
    long residualCount() const { return residual_count_; }
    long jumpCount() const { return jump_count_; }

private:
    DoubtLimits limits_;
    double face_width_, lost_residual_;
    bool have_previous_ = false;
    Pose previous_;
    long residual_count_ = 0, jump_count_ = 0;
};

}  // namespace aam::track
