#include "furrow/mesh/deformation_transfer.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <unordered_map>

#include "furrow/error.hpp"

namespace furrow::mesh {

namespace {

Eigen::Vector3d E(const Vec3& v) {
  return {v[0], v[1], v[2]};
}

// Sumner's frame of a triangle: two edges and the fourth vertex's offset along the normal,
// scaled by the square root of the edge cross product's length.
Eigen::Matrix3d frame(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Eigen::Vector3d e1 = E(b) - E(a), e2 = E(c) - E(a);
  const Eigen::Vector3d n = e1.cross(e2);
  const double l = n.norm();
  Eigen::Matrix3d V;
  V.col(0) = e1;
  V.col(1) = e2;
  V.col(2) = l > 0 ? Eigen::Vector3d(n / std::sqrt(l)) : Eigen::Vector3d::Zero();
  return V;
}

Mat3 to_mat3(const Eigen::Matrix3d& m) {
  Mat3 out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[std::size_t(r * 3 + c)] = m(r, c);
  return out;
}

Eigen::Matrix3d from_mat3(const Mat3& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m[std::size_t(r * 3 + c)];
  return out;
}

Eigen::Matrix3d rotation_of(const Similarity& s) {
  return from_mat3(s.rotation);
}

}  // namespace

std::vector<Mat3> deformation_gradients(const Mesh& e0, const Mesh& ei, const std::string& what) {
  if (e0.positions.size() != ei.positions.size() || e0.triangles != ei.triangles)
    throw InputError(
        "mesh::deformation_gradients(): " + what +
        ": the expression does not share the neutral's topology (vertex or triangle lists differ)");
  std::vector<Mat3> out(e0.triangles.size());
  for (std::size_t t = 0; t < e0.triangles.size(); ++t) {
    const Tri& x = e0.triangles[t];
    const Eigen::Matrix3d V = frame(e0.positions[x[0]], e0.positions[x[1]], e0.positions[x[2]]);
    const Eigen::Matrix3d W = frame(ei.positions[x[0]], ei.positions[x[1]], ei.positions[x[2]]);
    const double det = V.determinant();
    out[t] = to_mat3(std::abs(det) > 1e-300 ? Eigen::Matrix3d(W * V.inverse())
                                            : Eigen::Matrix3d::Identity());
  }
  return out;
}

struct DeformationTransfer::Impl {
  std::size_t n = 0;
  std::vector<std::uint32_t> anchors;
  Eigen::SparseMatrix<double> G;  // rows: 3 per triangle (gradient columns), weighted
  std::vector<double> weight;     // sqrt(area) per triangle
  std::vector<Eigen::Matrix<double, 3, 2>>
      pinv_rows;  // per triangle: the 2x3 pseudo-inverse, transposed
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  double anchor_weight = 1e6;
  const Mesh* target;
};

DeformationTransfer::DeformationTransfer(const Mesh& target) : m(std::make_unique<Impl>()) {
  m->target = &target;
  m->n = target.positions.size();
  const std::size_t T = target.triangles.size();
  // The gradient of the deformed target on triangle j: X [e1 e2] W+, W = [w2-w1, w3-w1] the rest
  // edges, W+ their pseudo-inverse (3 x 2 -> 2 x 3); a linear map of the vertex positions.
  std::vector<Eigen::Triplet<double>> g;
  g.reserve(T * 9);
  double total_area = 0;
  for (std::size_t t = 0; t < T; ++t) {
    const Tri& x = target.triangles[t];
    Eigen::Matrix<double, 3, 2> W;
    W.col(0) = E(target.positions[x[1]]) - E(target.positions[x[0]]);
    W.col(1) = E(target.positions[x[2]]) - E(target.positions[x[0]]);
    const double area = 0.5 * W.col(0).cross(W.col(1)).norm();
    total_area += area;
    const Eigen::Matrix2d WtW = W.transpose() * W;
    Eigen::Matrix<double, 2, 3> P = Eigen::Matrix<double, 2, 3>::Zero();
    if (std::abs(WtW.determinant()) > 1e-300) P = WtW.inverse() * W.transpose();
    const double w = std::sqrt(std::max(area, 1e-300));
    m->weight.push_back(w);
    // Row block t (3 rows, one per column k of the gradient): sum over edges of P(e, k) (x_e -
    // x_0).
    for (int k = 0; k < 3; ++k) {
      const std::size_t row = 3 * t + std::size_t(k);
      const double c1 = w * P(0, k), c2 = w * P(1, k);
      g.emplace_back(int(row), int(x[1]), c1);
      g.emplace_back(int(row), int(x[2]), c2);
      g.emplace_back(int(row), int(x[0]), -(c1 + c2));
    }
  }
  m->G.resize(int(3 * T), int(m->n));
  m->G.setFromTriplets(g.begin(), g.end());
  // One anchor per connected piece, weighted strongly against the mesh's own scale.
  const auto piece = connected_pieces(target);
  std::vector<std::uint8_t> seen(m->n, 0), used(m->n, 0);
  for (const Tri& x : target.triangles)
    for (auto v : x) used[v] = 1;
  for (std::uint32_t v = 0; v < m->n; ++v)
    if (used[v] && !seen[piece[v]]) seen[piece[v]] = 1, m->anchors.push_back(v);
  m->anchor_weight = 1e4 * std::max(total_area / double(std::max<std::size_t>(T, 1)), 1e-30);
  Eigen::SparseMatrix<double> A = m->G.transpose() * m->G;
  for (auto v : m->anchors) A.coeffRef(int(v), int(v)) += m->anchor_weight;
  // A faint graph Laplacian (1e-9 of the gradient terms, which are of order one): a vertex that
  // only zero-area triangles hold (a cut along a template edge through a mesh vertex makes
  // them) follows its neighbours instead of leaving the system singular; elsewhere it changes
  // the solution by about as little.
  {
    std::vector<Eigen::Triplet<double>> lap;
    lap.reserve(T * 12);
    const double eps = 1e-9;
    for (const Tri& x : target.triangles)
      for (int k = 0; k < 3; ++k) {
        const int a = int(x[std::size_t(k)]), b = int(x[std::size_t((k + 1) % 3)]);
        lap.emplace_back(a, a, eps);
        lap.emplace_back(b, b, eps);
        lap.emplace_back(a, b, -eps);
        lap.emplace_back(b, a, -eps);
      }
    Eigen::SparseMatrix<double> L(int(m->n), int(m->n));
    L.setFromTriplets(lap.begin(), lap.end());
    A += L;
  }
  // Vertices on no triangle: pinned where they are.
  for (std::uint32_t v = 0; v < m->n; ++v)
    if (!used[v]) A.coeffRef(int(v), int(v)) += 1.0;
  m->solver.compute(A);
  if (m->solver.info() != Eigen::Success)
    throw InputError(
        "mesh::DeformationTransfer: the target's system cannot be factored (degenerate mesh?)");
}

DeformationTransfer::~DeformationTransfer() = default;

const std::vector<std::uint32_t>& DeformationTransfer::anchors() const {
  return m->anchors;
}

std::vector<Vec3> DeformationTransfer::solve(const std::vector<Mat3>& gradients,
                                             const std::vector<Vec3>& anchor_positions) const {
  const std::size_t T = m->target->triangles.size();
  if (gradients.size() != T || anchor_positions.size() != m->anchors.size())
    throw InternalError("mesh::DeformationTransfer::solve(): " + std::to_string(gradients.size()) +
                        " gradients for " + std::to_string(T) + " triangles, " +
                        std::to_string(anchor_positions.size()) + " anchors for " +
                        std::to_string(m->anchors.size()));
  // Right-hand side per coordinate c: G^T (w S_j[c, k]) over rows (j, k), plus anchors.
  std::vector<Vec3> out(m->n);
  std::vector<std::uint8_t> used(m->n, 0);
  for (const Tri& x : m->target->triangles)
    for (auto v : x) used[v] = 1;
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd s(int(3 * T));
    for (std::size_t t = 0; t < T; ++t)
      for (int k = 0; k < 3; ++k)
        s(int(3 * t + std::size_t(k))) = m->weight[t] * gradients[t][std::size_t(c * 3 + k)];
    Eigen::VectorXd b = m->G.transpose() * s;
    for (std::size_t a = 0; a < m->anchors.size(); ++a)
      b(int(m->anchors[a])) += m->anchor_weight * anchor_positions[a][std::size_t(c)];
    for (std::uint32_t v = 0; v < m->n; ++v)
      if (!used[v]) b(int(v)) += m->target->positions[v][std::size_t(c)];
    const Eigen::VectorXd x = m->solver.solve(b);
    for (std::size_t v = 0; v < m->n; ++v) out[v][std::size_t(c)] = x(int(v));
  }
  return out;
}

std::vector<Vec3> transfer_shared_topology(const Mesh& e0, const Mesh& ei, const Mesh& target,
                                           const DeformationTransfer& dt) {
  if (target.positions.size() != e0.positions.size() || target.triangles != e0.triangles)
    throw InputError(
        "mesh::transfer_shared_topology(): the target does not share the neutral's topology");
  const auto S = deformation_gradients(e0, ei, "expression");
  // The target aligned to E0: x -> s R x + t. A gradient in E0's frame is R^T S R in the target's.
  const Similarity a = fit_similarity(target.positions, e0.positions, true, "target to neutral");
  const Eigen::Matrix3d R = rotation_of(a);
  std::vector<Mat3> G(S.size());
  for (std::size_t t = 0; t < S.size(); ++t) G[t] = to_mat3(R.transpose() * from_mat3(S[t]) * R);
  std::vector<Vec3> anchors;
  for (auto v : dt.anchors()) {
    const Eigen::Vector3d d = R.transpose() * (E(ei.positions[v]) - E(e0.positions[v])) / a.scale;
    anchors.push_back({target.positions[v][0] + d.x(), target.positions[v][1] + d.y(),
                       target.positions[v][2] + d.z()});
  }
  return dt.solve(G, anchors);
}

namespace {

// A point of E0 as a blend of its input vertices.
using SourcePoint = std::vector<std::pair<std::uint32_t, double>>;

Eigen::Vector3d at(const SourcePoint& p, const Mesh& m) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (const auto& [v, w] : p) x += w * E(m.positions[v]);
  return x;
}

Vec3 triangle_normal(const Mesh& m, const Tri& x) {
  return normalized(
      cross(m.positions[x[1]] - m.positions[x[0]], m.positions[x[2]] - m.positions[x[0]]));
}

}  // namespace

struct AtlasTransfer::Impl {
  const Mesh* e0 = nullptr;
  const Mesh* target = nullptr;
  const DeformationTransfer* dt = nullptr;
  Eigen::Matrix3d R;  // target -> E0's frame (rotation of the similarity)
  double scale = 1;
  // Per target triangle: the E0 triangle whose gradient it takes, or -1 (interpolated).
  std::vector<std::int64_t> source_triangle;
  // The interpolation of the others: unknowns' index, the factored Laplacian over them, and per
  // unknown its known neighbours (their count is folded into the matrix).
  std::vector<std::int64_t> unknown_index;
  std::vector<std::vector<std::uint32_t>> known_neighbours;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> smooth;
  double identity_pull = 0;
  // Per connected piece: its vertices, and the source points the rigid fit matches them to.
  struct Piece {
    std::vector<std::uint32_t> vertices;
    std::vector<std::uint32_t> fit_vertices;
    std::vector<SourcePoint> fit_points;
  };
  std::vector<Piece> pieces;
  AtlasTransferReport report;
};

AtlasTransfer::AtlasTransfer(const Correspondence& source, const Mesh& e0,
                             const Correspondence& target_c, const Mesh& target,
                             const DeformationTransfer& dt)
    : m(std::make_unique<Impl>()) {
  m->e0 = &e0;
  m->target = &target;
  m->dt = &dt;
  const AtlasLocator locator(source);
  const auto tuv = target_c.input_uv();
  const auto tin = target_c.input_in_atlas();
  // Where an atlas point lies on the source: its input triangle and its blend of E0's vertices.
  const auto atlas_point = [&](const Vec2& uv, std::uint32_t& input_tri, SourcePoint& p) {
    std::uint32_t wt;
    std::array<double, 3> b;
    if (!locator.locate(uv, wt, b, 1e-4)) return false;
    const std::int64_t it = source.input_triangle[wt];
    if (it < 0) return false;
    input_tri = std::uint32_t(it);
    p.clear();
    for (int k = 0; k < 3; ++k)
      for (const auto& [iv, w] : source.vertex_weights[source.mesh.triangles[wt][std::size_t(k)]])
        p.push_back({iv, b[std::size_t(k)] * w});
    return true;
  };
  const std::size_t V = target.positions.size(), T = target.triangles.size();
  std::vector<SourcePoint> vertex_point(V);
  std::vector<std::uint8_t> vertex_kind(V, 0);  // 1: atlas, 2: nearest
  {
    std::vector<Vec3> from, to;
    for (std::size_t v = 0; v < V; ++v) {
      std::uint32_t it;
      if (tin[v] && atlas_point(tuv[v], it, vertex_point[v])) {
        vertex_kind[v] = 1;
        from.push_back(target.positions[v]);
        const Eigen::Vector3d p0 = at(vertex_point[v], e0);
        to.push_back({p0.x(), p0.y(), p0.z()});
      }
    }
    const Similarity a = fit_similarity(from, to, true, "target to neutral through the atlas");
    m->R = rotation_of(a);
    m->scale = a.scale;
    // The nearest compatible point of E0 for what the atlas does not reach.
    const SurfaceLocator e0_surface(e0);
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& p : e0.positions)
      for (int k = 0; k < 3; ++k)
        lo[std::size_t(k)] = std::min(lo[std::size_t(k)], p[std::size_t(k)]),
        hi[std::size_t(k)] = std::max(hi[std::size_t(k)], p[std::size_t(k)]);
    const double reach = 0.05 * length(hi - lo);
    const auto nearest = [&](const Vec3& p, const Vec3& n, SurfacePoint& out) {
      const Vec3 q = a.apply(p), d = a.rotate(n);
      for (int attempt = 0; attempt < 2; ++attempt) {
        const SurfacePoint s =
            attempt == 0 ? e0_surface.closest(q) : e0_surface.project_along(q, d);
        if (length(s.position - q) <= reach &&
            dot(e0_surface.triangle_normal(s.triangle), d) > 0.5) {
          out = s;
          return true;
        }
      }
      return false;
    };
    const auto vn = vertex_normals(target);
    for (std::size_t v = 0; v < V; ++v) {
      if (vertex_kind[v]) continue;
      SurfacePoint s;
      if (length(vn[v]) > 0 && nearest(target.positions[v], vn[v], s)) {
        const Tri& x = e0.triangles[s.triangle];
        vertex_point[v] = {{x[0], s.bary[0]}, {x[1], s.bary[1]}, {x[2], s.bary[2]}};
        vertex_kind[v] = 2;
      }
    }
    m->source_triangle.assign(T, -1);
    for (std::size_t t = 0; t < T; ++t) {
      const Tri& x = target.triangles[t];
      std::uint32_t it;
      SourcePoint p;
      if (tin[x[0]] && tin[x[1]] && tin[x[2]]) {
        const Vec2 c{(tuv[x[0]][0] + tuv[x[1]][0] + tuv[x[2]][0]) / 3,
                     (tuv[x[0]][1] + tuv[x[1]][1] + tuv[x[2]][1]) / 3};
        if (atlas_point(c, it, p)) {
          m->source_triangle[t] = it;
          ++m->report.atlas_triangles;
          continue;
        }
      }
      const Vec3 n = triangle_normal(target, x);
      const Vec3 c =
          (1.0 / 3) * (target.positions[x[0]] + target.positions[x[1]] + target.positions[x[2]]);
      SurfacePoint s;
      if (length(n) > 0 && nearest(c, n, s)) {
        m->source_triangle[t] = s.triangle;
        ++m->report.nearest_triangles;
      }
    }
  }
  // The interpolation: per unknown triangle, sum over its edge neighbours of (G_t - G_u) = 0,
  // plus a faint pull to the identity so that a region with no known neighbour is well posed.
  {
    const auto key = [](std::uint32_t a, std::uint32_t b) {
      return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
    };
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> by_edge;
    m->unknown_index.assign(T, -1);
    std::size_t unknowns = 0;
    for (std::uint32_t t = 0; t < T; ++t) {
      if (m->source_triangle[t] < 0) m->unknown_index[t] = std::int64_t(unknowns++);
      for (int k = 0; k < 3; ++k)
        by_edge[key(target.triangles[t][std::size_t(k)],
                    target.triangles[t][std::size_t((k + 1) % 3)])]
            .push_back(t);
    }
    m->report.smoothed_triangles = unknowns;
    if (unknowns) {
      m->known_neighbours.resize(unknowns);
      m->identity_pull = 1e-6;
      std::vector<Eigen::Triplet<double>> l;
      for (std::uint32_t t = 0; t < T; ++t) {
        const std::int64_t i = m->unknown_index[t];
        if (i < 0) continue;
        double degree = m->identity_pull;
        for (int k = 0; k < 3; ++k)
          for (std::uint32_t u : by_edge[key(target.triangles[t][std::size_t(k)],
                                             target.triangles[t][std::size_t((k + 1) % 3)])]) {
            if (u == t) continue;
            degree += 1;
            if (m->unknown_index[u] >= 0)
              l.emplace_back(int(i), int(m->unknown_index[u]), -1.0);
            else
              m->known_neighbours[std::size_t(i)].push_back(u);
          }
        l.emplace_back(int(i), int(i), degree);
      }
      Eigen::SparseMatrix<double> L{Eigen::Index(unknowns), Eigen::Index(unknowns)};
      L.setFromTriplets(l.begin(), l.end());
      m->smooth.compute(L);
      if (m->smooth.info() != Eigen::Success)
        throw InternalError("mesh::AtlasTransfer: the gradient interpolation cannot be factored");
    }
  }
  // The pieces and the points their rigid fit matches.
  {
    const auto piece = connected_pieces(target);
    std::vector<std::uint8_t> used(V, 0);
    for (const Tri& x : target.triangles)
      for (auto v : x) used[v] = 1;
    std::unordered_map<std::uint32_t, std::size_t> index;
    for (std::uint32_t v = 0; v < V; ++v) {
      if (!used[v]) continue;
      const auto [it, fresh] = index.emplace(piece[v], m->pieces.size());
      if (fresh) m->pieces.emplace_back();
      m->pieces[it->second].vertices.push_back(v);
    }
    for (auto& p : m->pieces) {
      std::size_t atlas = 0;
      for (auto v : p.vertices) atlas += vertex_kind[v] == 1;
      const std::uint8_t kind = atlas >= 3 ? 1 : 2;
      for (auto v : p.vertices)
        if (vertex_kind[v] == kind) {
          p.fit_vertices.push_back(v);
          p.fit_points.push_back(vertex_point[v]);
          ++(kind == 1 ? m->report.atlas_points : m->report.nearest_points);
        }
    }
  }
}

AtlasTransfer::~AtlasTransfer() = default;

const AtlasTransferReport& AtlasTransfer::report() const {
  return m->report;
}

std::vector<Vec3> AtlasTransfer::transfer(const Mesh& ei) const {
  const Mesh& e0 = *m->e0;
  const Mesh& target = *m->target;
  const auto S = deformation_gradients(e0, ei, "expression");
  const Eigen::Matrix3d& R = m->R;
  const std::size_t T = target.triangles.size();
  std::vector<Mat3> G(T, to_mat3(Eigen::Matrix3d::Identity()));
  for (std::size_t t = 0; t < T; ++t)
    if (m->source_triangle[t] >= 0)
      G[t] = to_mat3(R.transpose() * from_mat3(S[std::size_t(m->source_triangle[t])]) * R);
  if (!m->known_neighbours.empty()) {
    const std::size_t U = m->known_neighbours.size();
    for (int e = 0; e < 9; ++e) {
      Eigen::VectorXd b{Eigen::Index(U)};
      for (std::size_t i = 0; i < U; ++i) {
        double s = m->identity_pull * ((e % 4) == 0 ? 1.0 : 0.0);
        for (auto u : m->known_neighbours[i]) s += G[u][std::size_t(e)];
        b(int(i)) = s;
      }
      const Eigen::VectorXd x = m->smooth.solve(b);
      for (std::size_t t = 0; t < T; ++t)
        if (m->unknown_index[t] >= 0) G[t][std::size_t(e)] = x(int(m->unknown_index[t]));
    }
  }
  // The shape of every piece (its anchor held where it is: the rigid fit moves it after).
  std::vector<Vec3> rest;
  for (auto v : m->dt->anchors()) rest.push_back(target.positions[v]);
  std::vector<Vec3> out = m->dt->solve(G, rest);
  // Each piece's rigid motion: fitted to where the source's motion takes its points.
  for (const auto& p : m->pieces) {
    if (p.fit_vertices.empty()) continue;
    std::vector<Vec3> from, to;
    for (std::size_t k = 0; k < p.fit_vertices.size(); ++k) {
      const std::uint32_t v = p.fit_vertices[k];
      const Eigen::Vector3d d =
          R.transpose() * (at(p.fit_points[k], ei) - at(p.fit_points[k], e0)) / m->scale;
      from.push_back(out[v]);
      to.push_back({target.positions[v][0] + d.x(), target.positions[v][1] + d.y(),
                    target.positions[v][2] + d.z()});
    }
    Similarity rigid;
    bool fitted = false;
    if (from.size() >= 3) {
      try {
        rigid = fit_similarity(from, to, false, "piece");
        fitted = true;
      } catch (const InputError&) {
        // On one line: no rotation to fit.
      }
    }
    if (!fitted) {
      Vec3 shift{0, 0, 0};
      for (std::size_t k = 0; k < from.size(); ++k)
        shift = shift + (1.0 / double(from.size())) * (to[k] - from[k]);
      rigid.translation = shift;
    }
    for (auto v : p.vertices) out[v] = rigid.apply(out[v]);
  }
  return out;
}

std::vector<Vec3> transfer_through_atlas(const Correspondence& source, const Mesh& e0,
                                         const Mesh& ei, const Correspondence& target_c,
                                         const Mesh& target, const DeformationTransfer& dt) {
  return AtlasTransfer(source, e0, target_c, target, dt).transfer(ei);
}

}  // namespace furrow::mesh
