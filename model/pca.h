// Principal component analysis that scales to many long vectors.
#pragma once

#include "aam_model.h"

namespace aam {

// PCA of the columns of `data` (d x m). When d > m it diagonalises the small m x m Gram matrix
// (Cootes and Taylor's trick) instead of the d x d covariance, so 1,000 textures of 40,000
// values cost a 1,000 x 1,000 eigenproblem. Variances use the m - 1 divisor. Modes with no
// variance beyond rounding are dropped (copies of one example give a PCA with 0 modes).
// Returns every mode (LinearModel.variances == all_variances).
LinearModel pcaOfColumns(const Mat& data);

// The smallest number of leading modes whose variance share reaches `share` (0 < share <= 1).
int modesForShare(const Vec& variances, double share);

// The leading `modes` modes of a PCA.
LinearModel keepModes(const LinearModel& full, int modes);

}  // namespace aam
