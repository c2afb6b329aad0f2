#include "pca.h"

#include "error.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace aam {

LinearModel pcaOfColumns(const Mat& data)
{
    const Eigen::Index d = data.rows(), m = data.cols();
    if (m < 2)
        fail("PCA needs at least two training examples");
    LinearModel pca;
    pca.mean = data.rowwise().mean();
    Mat centred = data.colwise() - pca.mean;
    Vec values;
    Mat vectors;
    if (d > m) {
        Mat gram = (centred.transpose() * centred) / double(m - 1);
        Eigen::SelfAdjointEigenSolver<Mat> eig(gram);
        values = eig.eigenvalues().reverse();
        Mat small = eig.eigenvectors().rowwise().reverse();
        // Eigenvectors of the covariance: X v / sqrt((m - 1) lambda), unit length.
        vectors = centred * small;
        for (Eigen::Index k = 0; k < vectors.cols(); ++k) {
            double len = vectors.col(k).norm();
            if (len > 0)
                vectors.col(k) /= len;
        }
    } else {
        Mat cov = (centred * centred.transpose()) / double(m - 1);
        Eigen::SelfAdjointEigenSolver<Mat> eig(cov);
        values = eig.eigenvalues().reverse();
        vectors = eig.eigenvectors().rowwise().reverse();
    }
    // Keep modes with real variance; at most m - 1 modes carry any. The floor is relative to
    // the largest mode and also to the size of the values themselves: copies of one example
    // differ only by rounding, and those modes must go too, not be kept as noise.
    const double rounding = 1e-20 * (data.squaredNorm() / double(m));
    const double floor = std::max({values.size() ? values[0] * 1e-12 : 0.0, rounding, 0.0});
    Eigen::Index keep = 0;
    while (keep < values.size() && keep < m - 1 && values[keep] > floor)
        ++keep;
    pca.variances = values.head(keep);
    pca.all_variances = pca.variances;
    pca.basis = vectors.leftCols(keep);
    // A sign convention makes models repeatable: the largest component of each mode is positive.
    for (Eigen::Index k = 0; k < keep; ++k) {
        Eigen::Index at;
        pca.basis.col(k).cwiseAbs().maxCoeff(&at);
        if (pca.basis(at, k) < 0)
            pca.basis.col(k) *= -1;
    }
    return pca;
}

int modesForShare(const Vec& variances, double share)
{
    const double total = variances.sum();
    if (!(total > 0))
        return 0;
    double sum = 0;
    for (Eigen::Index k = 0; k < variances.size(); ++k) {
        sum += variances[k];
        if (sum >= share * total - 1e-12 * total)
            return int(k + 1);
    }
    return int(variances.size());
}

LinearModel keepModes(const LinearModel& full, int modes)
{
    modes = std::clamp(modes, 0, full.modes());
    LinearModel out;
    out.mean = full.mean;
    out.basis = full.basis.leftCols(modes);
    out.variances = full.variances.head(modes);
    out.all_variances = full.all_variances;
    return out;
}

}  // namespace aam
