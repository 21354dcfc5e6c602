#pragma once
/// Exact segment–triangle intersection of the thesis (§2.2.1, eq. 2.2–2.4, Fig. 2.4).
/// Header-only so that the per-candidate test inlines into the contact query. Real-time safe.

#include <Eigen/Core>
#include <cmath>

namespace hvt::collision {

/// Parameters of a segment–triangle hit: the point is start + rho·(end − start) (eq. 2.4) and
/// p0 + mu1·(p1 − p0) + mu2·(p2 − p0) (eq. 2.3).
struct SegmentTriangleHit {
  double rho = 0.0;  ///< 0 at start, 1 at end
  double mu1 = 0.0;
  double mu2 = 0.0;
};

/// Intersects the segment start→end with triangle (p0, p1, p2). A hit needs, with
/// l = end − start, d1 = p1 − p0, d2 = p2 − p0, n_t = d1 × d2:
///   l·n_t ≠ 0 (a segment in the triangle's plane is ignored, as in the thesis),
///   μ1, μ2 ≥ 0, μ1 + μ2 ≤ 1 and 0 ≤ ρ ≤ 1.
/// The 3×3 system start + ρ·l = p0 + μ1·d1 + μ2·d2 is solved by Cramer's rule with scalar
/// triple products. Returns false (and leaves `hit` unchanged) when there is no hit, or when
/// |l·n_t| ≤ 1e-14·|l|·|n_t| (parallel to the plane, or a degenerate triangle). noexcept.
inline bool IntersectSegmentTriangle(const Eigen::Vector3d& start, const Eigen::Vector3d& end,
                                     const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                     const Eigen::Vector3d& p2, SegmentTriangleHit& hit) noexcept {
  const Eigen::Vector3d l = end - start;
  const Eigen::Vector3d d1 = p1 - p0;
  const Eigen::Vector3d d2 = p2 - p0;
  const Eigen::Vector3d n_t = d1.cross(d2);
  const double l_dot_n = l.dot(n_t);
  // l·n ≠ 0, with a relative threshold so that a nearly parallel segment cannot produce a huge
  // ρ from round-off.
  if (!(std::abs(l_dot_n) > 1e-14 * l.norm() * n_t.norm())) return false;
  const Eigen::Vector3d s = start - p0;
  // start + ρ l = p0 + μ1 d1 + μ2 d2  ⇔  [d1 d2 −l] [μ1 μ2 ρ]ᵀ = s.
  const double det = -l_dot_n;  // det[d1 d2 −l] = −l·(d1 × d2)
  const double inv_det = 1.0 / det;
  const double rho = s.dot(n_t) * inv_det;  // det[d1 d2 s] / det
  if (rho < 0.0 || rho > 1.0) return false;
  const Eigen::Vector3d s_x_l = s.cross(l);
  // μ1 = det[s d2 −l]/det = d2·(s × l)/det, μ2 = det[d1 s −l]/det = −d1·(s × l)/det.
  const double mu1 = d2.dot(s_x_l) * inv_det;
  if (mu1 < 0.0) return false;
  const double mu2 = -d1.dot(s_x_l) * inv_det;
  if (mu2 < 0.0 || mu1 + mu2 > 1.0) return false;
  hit.rho = rho;
  hit.mu1 = mu1;
  hit.mu2 = mu2;
  return true;
}

}  // namespace hvt::collision
