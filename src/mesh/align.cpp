#include "furrow/mesh/align.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "furrow/error.hpp"

namespace furrow::mesh {

namespace {

Eigen::Matrix4d to_matrix(const Similarity& s) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = s.scale * s.rotation[std::size_t(r * 3 + c)];
  for (int r = 0; r < 3; ++r) m(r, 3) = s.translation[std::size_t(r)];
  return m;
}

Similarity from_matrix(const Eigen::Matrix4d& m) {
  Similarity s;
  const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
  s.scale = std::cbrt(a.determinant());
  const Eigen::Matrix3d r = a / s.scale;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.rotation[std::size_t(i * 3 + j)] = r(i, j);
  s.translation = {m(0, 3), m(1, 3), m(2, 3)};
  return s;
}

}  // namespace

Similarity frontmost_start(const std::vector<SurfacePoint>& reference_landmarks,
                           const SurfaceLocator& reference_locator, const Mesh& face,
                           double scale) {
  const Vec3 f = face_forward(reference_landmarks, reference_locator);
  Vec3 front = face.positions.front();
  for (const auto& p : face.positions)
    if (dot(p, f) > dot(front, f)) front = p;
  Vec3 tip = reference_landmarks.front().position;
  for (const auto& p : reference_landmarks)
    if (dot(p.position, f) > dot(tip, f)) tip = p.position;
  Similarity s;
  s.scale = scale;
  s.translation = front - scale * tip;
  return s;
}

Vec3 Similarity::rotate(const Vec3& n) const {
  const auto& R = rotation;
  return {R[0] * n[0] + R[1] * n[1] + R[2] * n[2], R[3] * n[0] + R[4] * n[1] + R[5] * n[2],
          R[6] * n[0] + R[7] * n[1] + R[8] * n[2]};
}

Vec3 Similarity::apply(const Vec3& x) const {
  return scale * rotate(x) + translation;
}

Similarity Similarity::then(const Similarity& next) const {
  return from_matrix(to_matrix(next) * to_matrix(*this));
}

Similarity fit_similarity(const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                          bool with_scale, const std::string& what) {
  if (from.size() != to.size() || from.size() < 3)
    throw InputError("mesh::fit_similarity(): " + what + ": " + std::to_string(from.size()) +
                     " point pairs, expected at least 3");
  Eigen::Matrix3Xd a(3, from.size()), b(3, to.size());
  for (std::size_t i = 0; i < from.size(); ++i) {
    a.col(Eigen::Index(i)) = Eigen::Vector3d(from[i][0], from[i][1], from[i][2]);
    b.col(Eigen::Index(i)) = Eigen::Vector3d(to[i][0], to[i][1], to[i][2]);
  }
  // All on one line (or one point) leaves a rotation free.
  const Eigen::Matrix3Xd centred = a.colwise() - a.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
  if (svd.singularValues()(1) < 1e-9 * std::max(1.0, svd.singularValues()(0)))
    throw InputError("mesh::fit_similarity(): " + what +
                     ": the points lie on one line; expected at least 3 "
                     "points spread over the face");
  return from_matrix(Eigen::umeyama(a, b, with_scale));
}

IcpResult icp(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
              const SurfaceLocator& target, const Similarity& start, const IcpOptions& options) {
  IcpResult r;
  r.transform = start;
  std::vector<Vec3> from, to;
  std::vector<double> dist;
  for (int it = 0; it < options.iterations; ++it) {
    from.clear();
    to.clear();
    dist.clear();
    std::vector<std::pair<Vec3, Vec3>> pairs;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Vec3 p = r.transform.apply(points[i]);
      const SurfacePoint q = target.closest(p);
      // A pair whose surfaces face apart (a cheek matched to the inside of a lip) misleads.
      if (!normals.empty() &&
          dot(r.transform.rotate(normals[i]), target.triangle_normal(q.triangle)) < 0.3)
        continue;
      pairs.push_back({p, q.position});
      dist.push_back(length(q.position - p));
    }
    if (pairs.size() < 3) break;
    std::vector<double> sorted = dist;
    std::nth_element(sorted.begin(), sorted.begin() + long(sorted.size() / 2), sorted.end());
    const double limit = options.reject_factor * std::max(sorted[sorted.size() / 2], 1e-12);
    double sum2 = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i)
      if (dist[i] <= limit) {
        from.push_back(pairs[i].first);
        to.push_back(pairs[i].second);
        sum2 += dist[i] * dist[i];
      }
    if (from.size() < 3) break;
    r.rms = std::sqrt(sum2 / double(from.size()));
    r.pairs = from.size();
    r.iterations = it + 1;
    const Similarity step = fit_similarity(from, to, options.with_scale, "ICP");
    r.transform = r.transform.then(step);
    // Converged when the step moves points by a tiny fraction of the residual.
    double moved = 0;
    for (std::size_t i = 0; i < from.size(); ++i)
      moved = std::max(moved, length(step.apply(from[i]) - from[i]));
    if (moved < 1e-4 * std::max(r.rms, 1e-9)) break;
  }
  return r;
}

LandmarkSet transfer_landmarks(const Mesh& reference,
                               const std::vector<SurfacePoint>& reference_landmarks,
                               const FaceTemplate& t, const Mesh& face,
                               const SurfaceLocator& face_locator, const Similarity& start,
                               const IcpOptions& options, LandmarkTransferReport& report) {
  // The reference's face region: its vertices near the landmarks (a patch spans a template
  // edge at most), every few taken so that a dense scan stays quick.
  double longest = 0;
  for (const auto& e : t.edges())
    longest = std::max(longest, length(reference_landmarks[std::size_t(e[0])].position -
                                       reference_landmarks[std::size_t(e[1])].position));
  const auto normals = vertex_normals(reference);
  std::vector<std::uint8_t> in_region(reference.positions.size(), 0);
  std::size_t count = 0;
  for (std::size_t v = 0; v < reference.positions.size(); ++v) {
    for (const auto& l : reference_landmarks) {
      const Vec3 d = reference.positions[v] - l.position;
      if (dot(d, d) < 0.25 * longest * longest) {
        in_region[v] = 1;
        ++count;
        break;
      }
    }
  }
  // Only vertices on triangles (isolated ones have no normal).
  const std::size_t stride = std::max<std::size_t>(1, count / 6000);
  std::vector<Vec3> points, point_normals;
  std::size_t k = 0;
  for (std::size_t v = 0; v < reference.positions.size(); ++v)
    if (in_region[v] && length(normals[v]) > 0 && (k++ % stride) == 0) {
      points.push_back(reference.positions[v]);
      point_normals.push_back(normals[v]);
    }
  report.samples = points.size();
  report.icp = icp(points, point_normals, face_locator, start, options);
  const Similarity& s = report.icp.transform;

  // Landmarks go onto the piece of the face that the reference landed on (most samples' nearest
  // points), not onto an eyeball or a tooth that lies closer to a lid or a lip.
  const auto piece_of = connected_pieces(face);
  const auto find = [&](std::uint32_t v) { return piece_of[v]; };
  std::map<std::uint32_t, std::size_t> votes;
  for (const Vec3& p : points)
    ++votes[find(face.triangles[face_locator.closest(s.apply(p)).triangle][0])];
  std::uint32_t piece = 0;
  std::size_t most = 0;
  for (const auto& [c, n] : votes)
    if (n > most) most = n, piece = c;
  Mesh main_piece;
  main_piece.positions = face.positions;
  for (const Tri& tri : face.triangles)
    if (find(tri[0]) == piece) main_piece.triangles.push_back(tri);
  const SurfaceLocator piece_locator(main_piece);

  LandmarkSet set;
  set.template_name = t.name;
  set.points.resize(t.vertices.size());
  for (std::size_t i = 0; i < t.vertices.size(); ++i) {
    // Derived vertices follow from the placed ones by the template's own rule (place_on_surface)
    // unless the user writes them in; carrying the reference's over would ignore where this face
    // ends (a forehead cut short).
    if (t.vertices[i].is_derived()) continue;
    const SurfacePoint& r = reference_landmarks[i];
    const Tri& tri = reference.triangles[r.triangle];
    const Vec3 n =
        r.bary[0] * normals[tri[0]] + r.bary[1] * normals[tri[1]] + r.bary[2] * normals[tri[2]];
    // The nearest surface point, unless it faces away from the carried normal (the inside of a
    // socket or of the other lip): then the surface met along that normal.
    const Vec3 at = s.apply(r.position), dir = s.rotate(normalized(n));
    SurfacePoint placed = piece_locator.closest(at);
    if (dot(piece_locator.triangle_normal(placed.triangle), dir) < 0.3) {
      // ... unless that lies much farther (a crease such as a mouth corner, where the normal
      // runs along the surface).
      const SurfacePoint along = piece_locator.project_along(at, dir);
      if (length(along.position - at) < 4 * length(placed.position - at) + 1e-9 * s.scale)
        placed = along;
    }
    set.points[i].given = true;
    set.points[i].point = placed.position;
  }
  return set;
}

}  // namespace furrow::mesh
