#include "fit_doubt.h"

#include <cmath>

namespace aam::track {

bool FitDoubt::doubtful(const TrackedFrame& t)
{
    const Pose& p = t.pose;
    bool jump = false;
    if (have_previous_) {
        const double width = face_width_ * std::max(p.scale, previous_.scale);
        const double moved = std::hypot(p.tx - previous_.tx, p.ty - previous_.ty);
        const double rescaled = std::fabs(std::log(p.scale / previous_.scale));
        const double turned = std::fabs(std::remainder(p.rotation - previous_.rotation, 2 * M_PI));
        jump = moved > limits_.move_share * width || rescaled > std::log1p(limits_.scale_share) || turned > limits_.turn;
    }
    // The next frame is compared with this one, doubtful or not: a face that really moved
    // fast is held for one frame, then followed.
    previous_ = p;
    have_previous_ = true;
    const bool weak = t.fit.residual > limits_.residual_share * lost_residual_;
    residual_count_ += weak ? 1 : 0;
    jump_count_ += jump && !weak ? 1 : 0;
    return weak || jump;
}

}  // namespace aam::track
