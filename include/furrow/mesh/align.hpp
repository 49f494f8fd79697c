// Rigid and similarity alignment of one face onto another: from picked point pairs (Umeyama
// 1991) or by iterative closest points, and landmark placement on a new face by aligning a
// reference face that has them.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/surface_point.hpp"

namespace furrow::mesh {

// x -> scale * R x + t.
struct Similarity {
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
  double scale = 1;
  Vec3 translation{0, 0, 0};
  Vec3 apply(const Vec3& x) const;
  Vec3 rotate(const Vec3& n) const;               // a direction: rotation only
  Similarity then(const Similarity& next) const;  // next(this(x))
};

// The least-squares similarity taking `from` to `to` (at least 3 pairs, not all on one line);
// throws InputError naming `what` otherwise.
Similarity fit_similarity(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                          bool with_scale, const std::string& what);

// The default start when no points are picked: the face is taken to look the same way as the
// reference, in units `scale` times the reference's, and the frontmost points of both along
// the reference's forward direction (the nose tip on a face) are brought together.
Similarity frontmost_start(const std::vector<SurfacePoint>& reference_landmarks,
                           const SurfaceLocator& reference_locator, const Mesh& face,
                           double scale = 1.0);

struct IcpOptions {
  int iterations = 50;
  bool with_scale = true;
  double reject_factor = 3.0;  // pairs farther than this times the median distance are dropped
};

struct IcpResult {
  Similarity transform;
  double rms = 0;  // of the kept pairs, in target units
  int iterations = 0;
  std::size_t pairs = 0;
};

// Aligns `points` (with their unit normals) onto the surface of `target`, starting from `start`.
IcpResult icp(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
              const SurfaceLocator& target, const Similarity& start,
              const IcpOptions& options = {});

struct LandmarkTransferReport {
  IcpResult icp;
  std::size_t samples = 0;
  // The face's size for judging the fit: the mean distance of the placed points from their
  // centre (the same units as rms).
  double face_size = 0;
  // The fit against the face's size, rms / face_size (0 where the size is unknown): two people's
  // faces fit to a few percent.
  double relative_rms() const { return face_size > 0 ? icp.rms / face_size : 0; }
  // Lip and lid points moved onto the opening's edge after placement (template vertex, how
  // far), farthest first.
  std::vector<std::pair<std::size_t, double>> snapped;
};

// Places template `t`'s vertices on `face` from `reference` (a face with its landmarks placed):
// `start` brings the reference near the face (identity, picked pairs, ...), ICP over the
// reference's face region refines it, and each reference landmark is carried over and put onto
// the face along its carried normal; points of the inner lips and the lids are then moved onto
// the opening's edge (its border loop where the mesh has one, else the rim where the surface
// turns away into the mouth or socket) so that no patch can reach inside. Returns the template's
// placed (not derived) vertices as points on `face`; place_on_surface derives the rest.
LandmarkSet transfer_landmarks(const Mesh& reference,
                               const std::vector<SurfacePoint>& reference_landmarks,
                               const FaceTemplate& t, const Mesh& face,
                               const SurfaceLocator& face_locator, const Similarity& start,
                               const IcpOptions& options, LandmarkTransferReport& report);

}  // namespace furrow::mesh
