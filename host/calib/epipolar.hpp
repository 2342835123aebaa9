// Epipolar geometry of two calibrated cameras (thesis §6.1.2): the fundamental matrix from
// the two projection matrices (6.1.9) and epipolar lines (6.1.8).
//
// Projection: s (u, v, 1)ᵀ = P (X, 1)ᵀ, P = K [R | t], pixels with (0, 0) the centre of the
// top-left pixel. Pure functions, thread-safe.
#pragma once

#include <Eigen/Core>

namespace bodybooth::calib {

using Mat34 = Eigen::Matrix<double, 3, 4>;

// The optical centre O of a camera: the null vector of P, as a homogeneous 4-vector with
// w = 1 (a finite camera).
Eigen::Vector4d opticalCentre(const Mat34& p);

// P⁺ = Pᵀ (P Pᵀ)⁻¹ (6.1.6), the back-projection X = P⁺ x of (6.1.5).
Eigen::Matrix<double, 4, 3> pseudoInverse(const Mat34& p);

// F = [P₂ O₁]× P₂ P₁⁺ (6.1.9), so that x₂ᵀ F x₁ = 0 for corresponding points; scaled to unit
// Frobenius norm.
Eigen::Matrix3d fundamentalMatrix(const Mat34& p1, const Mat34& p2);

// The epipole of camera 1 in image 2, P₂ O₁ (pixels).
Eigen::Vector2d epipole(const Mat34& p1, const Mat34& p2);

// The epipolar line l₂ = F x₁ in image 2 (6.1.8), scaled so that (a, b) is a unit vector:
// then l₂ · (x, y, 1) is the signed distance of (x, y) from the line in pixels.
Eigen::Vector3d epipolarLine(const Eigen::Matrix3d& f, const Eigen::Vector2d& x1);

// Distance (pixels) of x₂ from the epipolar line of x₁.
double epipolarDistance(const Eigen::Matrix3d& f, const Eigen::Vector2d& x1,
                        const Eigen::Vector2d& x2);

}  // namespace bodybooth::calib
