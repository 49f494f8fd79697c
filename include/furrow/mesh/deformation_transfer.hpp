// Large-scale deformation transfer (Sumner & Popovic 2004; docs/method.md 4.1): the deformation
// gradients of a source expression (E0 -> Ei) reproduced on a target face F. The least-squares
// system depends on the target alone, so it is factored once (sparse Cholesky, Eigen) and every
// expression is one back-substitution; the solve is linear in the gradients, so a frame's shape
// is the blend of the transferred expressions. Every connected piece of the target is anchored
// at one vertex, or the system would be singular (AtlasTransfer then moves each piece rigidly
// to where the source's motion takes it).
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

// The same through the atlas, for a target of another topology (docs/method.md 4.1). Set up
// once per source and target (which source triangle each target triangle follows, which source
// point each target vertex follows), then one solve per expression:
// - a target triangle in the atlas takes the gradient of the source triangle at its centre's
//   atlas place; one off the atlas (neck, mouth inside, teeth, eyes) that of the nearest
//   compatible source triangle (facing the same way, within 5% of the source's size) once the
//   target is aligned to E0; a triangle with neither is interpolated smoothly from its
//   neighbours' gradients (harmonic over the triangles, the identity where no neighbour has
//   one);
// - the solve fixes each connected piece's shape; its six rigid degrees of freedom are then
//   fitted, least squares, to the source's own motion at corresponding points (the atlas points
//   where the piece has them, else the nearest compatible ones): no point is pinned, so no
//   anchor or identity-held triangle fights the motion.
struct AtlasTransferReport {
  std::size_t atlas_triangles = 0;                   // gradient from the atlas
  std::size_t nearest_triangles = 0;                 // from the nearest compatible source triangle
  std::size_t smoothed_triangles = 0;                // interpolated from their neighbours
  std::size_t atlas_points = 0, nearest_points = 0;  // vertices the rigid fit sees
};

class AtlasTransfer {
 public:
  // `source` is E0's correspondence, `target_c` the target's; both faces' input meshes are
  // given. The meshes must outlive this object.
  AtlasTransfer(const Correspondence& source, const Mesh& e0, const Correspondence& target_c,
                const Mesh& target, const DeformationTransfer& dt);
  ~AtlasTransfer();
  AtlasTransfer(const AtlasTransfer&) = delete;
  AtlasTransfer& operator=(const AtlasTransfer&) = delete;

  // Expression `ei` (E0's topology) carried onto the target.
  std::vector<Vec3> transfer(const Mesh& ei) const;
  const AtlasTransferReport& report() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
};

// One expression through the atlas (an AtlasTransfer set up for it alone).
std::vector<Vec3> transfer_through_atlas(const Correspondence& source, const Mesh& e0,
                                         const Mesh& ei, const Correspondence& target_c,
                                         const Mesh& target, const DeformationTransfer& dt);

}  // namespace furrow::mesh
