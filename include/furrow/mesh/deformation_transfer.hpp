// Large-scale deformation transfer (Sumner & Popovic 2004; docs/method.md 4.1): the deformation
// gradients of a source expression (E0 -> Ei) reproduced on a target face F. The least-squares
// system depends on the target alone, so it is factored once (sparse Cholesky, Eigen) and every
// expression is one back-substitution; the solve is linear in the gradients, so a frame's shape
// is the blend of the transferred expressions. Every connected piece of the target is anchored
// at one vertex, or the system would be singular.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "furrow/mesh/align.hpp"
#include "furrow/mesh/correspondence.hpp"

namespace furrow::mesh {

using Mat3 = std::array<double, 9>;  // row-major

// Per triangle of `e0`, the gradient taking its triangle (with Sumner's fourth vertex along the
// normal) to `ei`'s. The meshes share a topology.
std::vector<Mat3> deformation_gradients(const Mesh& e0, const Mesh& ei, const std::string& what);

class DeformationTransfer {
 public:
  // Factors the target's system: sum over triangles of area * |T_j - S_j|^2, T_j the gradient
  // of the deformed target (two edge vectors, the normal direction left to the gradient), plus
  // the anchors.
  explicit DeformationTransfer(const Mesh& target);
  ~DeformationTransfer();
  DeformationTransfer(const DeformationTransfer&) = delete;
  DeformationTransfer& operator=(const DeformationTransfer&) = delete;

  // One vertex per connected piece of the target.
  const std::vector<std::uint32_t>& anchors() const;
  // The deformed target for per-target-triangle gradients and the anchors' positions.
  std::vector<Vec3> solve(const std::vector<Mat3>& gradients,
                          const std::vector<Vec3>& anchor_positions) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
};

// The expression Ei carried onto `target`, which shares E0's topology: target aligned to E0
// by a similarity (its gradients turned into the target's frame), anchors moved as E0's same
// vertices move (scaled and turned likewise).
std::vector<Vec3> transfer_shared_topology(const Mesh& e0, const Mesh& ei, const Mesh& target,
                                           const DeformationTransfer& dt);

// The same through the atlas: each target triangle takes the gradient of the source triangle
// where its centre lies in the atlas (the identity outside the atlas), anchors move as the
// source moves at their atlas place (not at all outside it). `source` is E0's correspondence,
// `target_c` the target's; both faces' input meshes are given.
std::vector<Vec3> transfer_through_atlas(const Correspondence& source, const Mesh& e0,
                                         const Mesh& ei, const Correspondence& target_c,
                                         const Mesh& target, const DeformationTransfer& dt);

}  // namespace furrow::mesh
