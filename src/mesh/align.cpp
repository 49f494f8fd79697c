#include "furrow/mesh/align.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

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
  // Of the vertices the surface uses: a stray vertex no triangle names (left in many OBJ files)
  // is no point of the face.
  if (face.triangles.empty())
    throw InputError("mesh::frontmost_start(): the face has no triangles");
  Vec3 front = face.positions[face.triangles.front()[0]];
  for (const Tri& t : face.triangles)
    for (std::uint32_t v : t)
      if (dot(face.positions[v], f) > dot(front, f)) front = face.positions[v];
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

namespace {

// The inner lips' and the lids' placed points onto the opening's edge where the mesh has one (a
// border loop: an open mouth, an eye hole). A point a few tenths of a millimetre inside the
// opening is enough to let a lip patch take in the hole; on its edge it cannot. Paired points
// (upper and lower lip or lid) that would meet are left as placed: a slit closed in the mesh.
void snap_to_openings(const Mesh& piece, const SurfaceLocator& locator, const FaceTemplate& t,
                      LandmarkSet& set, LandmarkTransferReport& report) {
  const auto index = [&](int ibug) {
    for (std::size_t i = 0; i < t.vertices.size(); ++i)
      if (t.vertices[i].ibug68 == ibug) return int(i);
    return -1;
  };
  std::vector<SurfacePoint> placed;
  for (const auto& p : set.points)
    if (p.given) placed.push_back(locator.closest(p.point));
  if (placed.size() < 3) return;
  const Vec3 forward = face_forward(placed, locator);
  const auto facing = [&](std::uint32_t ti) {
    const Tri& x = piece.triangles[ti];
    return dot(cross(piece.positions[x[1]] - piece.positions[x[0]],
                     piece.positions[x[2]] - piece.positions[x[0]]),
               forward) > 0;
  };
  // Edges keyed by their two vertices (smaller first), with the triangles on them.
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> by_edge;
  by_edge.reserve(2 * piece.triangles.size());
  for (std::uint32_t ti = 0; ti < piece.triangles.size(); ++ti)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = piece.triangles[ti][std::size_t(k)],
                          b = piece.triangles[ti][std::size_t((k + 1) % 3)];
      by_edge[(std::uint64_t(std::min(a, b)) << 32) | std::max(a, b)].push_back(ti);
    }
  // Border edges; and the rim seen from the front (between a triangle facing forward and one
  // facing away), for a point that landed on surface facing away: inside the mouth or socket.
  std::vector<std::array<std::uint32_t, 2>> border, rim;
  for (const auto& [key, ts] : by_edge) {
    const std::array<std::uint32_t, 2> e{std::uint32_t(key >> 32), std::uint32_t(key)};
    if (ts.size() == 1) border.push_back(e);
    if (ts.size() == 2 && facing(ts[0]) != facing(ts[1])) rim.push_back(e);
  }
  // Which points, the feature whose width bounds how far each may move, and the pairs across
  // the opening.
  struct Feature {
    int first, last, width_a, width_b;
    std::vector<std::array<int, 2>> pairs;
  };
  const Feature features[] = {{60, 67, 48, 54, {{61, 67}, {62, 66}, {63, 65}}},
                              {36, 41, 36, 39, {{37, 41}, {38, 40}}},
                              {42, 47, 42, 45, {{43, 47}, {44, 46}}}};
  for (const Feature& f : features) {
    const int wa = index(f.width_a), wb = index(f.width_b);
    if (wa < 0 || wb < 0 || !set.points[std::size_t(wa)].given ||
        !set.points[std::size_t(wb)].given)
      continue;
    const double width =
        length(set.points[std::size_t(wa)].point - set.points[std::size_t(wb)].point);
    std::map<int, std::pair<Vec3, double>> moved;  // ibug -> (where, how far)
    for (int ibug = f.first; ibug <= f.last; ++ibug) {
      const int i = index(ibug);
      if (i < 0 || !set.points[std::size_t(i)].given) continue;
      const Vec3 p = set.points[std::size_t(i)].point;
      double best = 0.25 * width;
      Vec3 to = p;
      const bool inside = dot(locator.triangle_normal(locator.closest(p).triangle), forward) < 0;
      for (const auto* edges : {&border, inside ? &rim : nullptr}) {
        if (!edges) continue;
        for (const auto& e : *edges) {
          const Vec3 q = closest_on_segment(p, piece.positions[e[0]], piece.positions[e[1]]);
          const double d = length(q - p);
          if (d < best) best = d, to = q;
        }
      }
      if (to != p) moved[ibug] = {to, best};
    }
    for (const auto& pr : f.pairs) {
      const auto a = moved.find(pr[0]), b = moved.find(pr[1]);
      const int ia = index(pr[0]), ib = index(pr[1]);
      if (ia < 0 || ib < 0) continue;
      const Vec3 pa = a != moved.end() ? a->second.first : set.points[std::size_t(ia)].point;
      const Vec3 pb = b != moved.end() ? b->second.first : set.points[std::size_t(ib)].point;
      if (length(pa - pb) < 0.05 * width) {
        if (a != moved.end()) moved.erase(a);
        if (b != moved.end()) moved.erase(b);
      }
    }
    for (const auto& [ibug, m] : moved) {
      set.points[std::size_t(index(ibug))].point = m.first;
      report.snapped.push_back({std::size_t(index(ibug)), m.second});
    }
  }
  std::sort(report.snapped.begin(), report.snapped.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
}

}  // namespace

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
  // The face's size, to judge the fit's residual by: the placed points' mean distance from
  // their centre.
  Vec3 centre{0, 0, 0};
  std::size_t n = 0;
  for (const auto& p : set.points)
    if (p.given) centre = centre + p.point, ++n;
  if (n) centre = (1.0 / double(n)) * centre;
  for (const auto& p : set.points)
    if (p.given) report.face_size += length(p.point - centre) / double(n);
  snap_to_openings(main_piece, piece_locator, t, set, report);
  return set;
}

}  // namespace furrow::mesh
