#include "furrow/mesh/deformation_transfer.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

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

std::vector<Vec3> transfer_through_atlas(const Correspondence& source, const Mesh& e0,
                                         const Mesh& ei, const Correspondence& target_c,
                                         const Mesh& target, const DeformationTransfer& dt) {
  const auto S = deformation_gradients(e0, ei, "expression");
  const AtlasLocator locator(source);
  const auto tuv = target_c.input_uv();
  const auto tin = target_c.input_in_atlas();
  // Where a target point lies on the source: a working triangle and its corners' input weights.
  const auto source_point = [&](const Vec2& uv, std::uint32_t& input_tri, Eigen::Vector3d& at0,
                                Eigen::Vector3d& at1) {
    std::uint32_t wt;
    std::array<double, 3> b;
    if (!locator.locate(uv, wt, b, 1e-4)) return false;
    const std::int64_t it = source.input_triangle[wt];
    if (it < 0) return false;
    input_tri = std::uint32_t(it);
    at0.setZero();
    at1.setZero();
    for (int k = 0; k < 3; ++k)
      for (const auto& [iv, w] : source.vertex_weights[source.mesh.triangles[wt][std::size_t(k)]]) {
        at0 += b[std::size_t(k)] * w * E(e0.positions[iv]);
        at1 += b[std::size_t(k)] * w * E(ei.positions[iv]);
      }
    return true;
  };
  // The similarity from the target to E0 over the atlas' common points.
  std::vector<Vec3> from, to;
  for (std::size_t v = 0; v < target.positions.size(); ++v) {
    if (!tin[v]) continue;
    std::uint32_t it;
    Eigen::Vector3d p0, p1;
    if (source_point(tuv[v], it, p0, p1))
      from.push_back(target.positions[v]), to.push_back({p0.x(), p0.y(), p0.z()});
  }
  const Similarity a = fit_similarity(from, to, true, "target to neutral through the atlas");
  const Eigen::Matrix3d R = rotation_of(a);
  std::vector<Mat3> G(target.triangles.size(), to_mat3(Eigen::Matrix3d::Identity()));
  for (std::size_t t = 0; t < target.triangles.size(); ++t) {
    const Tri& x = target.triangles[t];
    if (!tin[x[0]] || !tin[x[1]] || !tin[x[2]]) continue;
    const Vec2 c{(tuv[x[0]][0] + tuv[x[1]][0] + tuv[x[2]][0]) / 3,
                 (tuv[x[0]][1] + tuv[x[1]][1] + tuv[x[2]][1]) / 3};
    std::uint32_t it;
    Eigen::Vector3d p0, p1;
    if (source_point(c, it, p0, p1)) G[t] = to_mat3(R.transpose() * from_mat3(S[it]) * R);
  }
  std::vector<Vec3> anchors;
  for (auto v : dt.anchors()) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero(), p0, p1;
    std::uint32_t it;
    if (tin[v] && source_point(tuv[v], it, p0, p1)) d = R.transpose() * (p1 - p0) / a.scale;
    anchors.push_back({target.positions[v][0] + d.x(), target.positions[v][1] + d.y(),
                       target.positions[v][2] + d.z()});
  }
  return dt.solve(G, anchors);
}

}  // namespace furrow::mesh
