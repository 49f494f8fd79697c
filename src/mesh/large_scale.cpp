#include "furrow/mesh/large_scale.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "furrow/error.hpp"

namespace furrow::mesh {

double diffusion_time(double sigma) {
  return sigma * sigma / 2.0;
}

struct LargeScaleFilter::Impl {
  std::size_t vertices = 0;
  double time = 0;
  int steps = 0;
  Eigen::VectorXd mass;  // lumped, per vertex
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
};

LargeScaleFilter::LargeScaleFilter(const Mesh& base, double time, int steps,
                                   const std::string& what)
    : m(std::make_unique<Impl>()) {
  if (!(time > 0) || !std::isfinite(time) || steps < 1)
    throw InputError("mesh::LargeScaleFilter: " + what + ": time " + std::to_string(time) +
                     " and steps " + std::to_string(steps) +
                     ", expected a finite time > 0 and steps >= 1");
  const std::size_t n = base.positions.size();
  m->vertices = n;
  m->time = time;
  m->steps = steps;
  m->mass = Eigen::VectorXd::Zero(Eigen::Index(n));
  std::vector<Eigen::Triplet<double>> k;
  k.reserve(base.triangles.size() * 12);
  double total_area = 0;
  for (const Tri& t : base.triangles) {
    const Vec3 &a = base.positions[t[0]], &b = base.positions[t[1]], &c = base.positions[t[2]];
    const double twice_area = length(cross(b - a, c - a));
    // Degenerate triangles have no cotangents; they carry no area and couple nothing.
    if (!(twice_area > 1e-14 * std::max(1.0, dot(b - a, b - a)))) continue;
    total_area += twice_area / 2;
    for (int corner = 0; corner < 3; ++corner) {
      const std::uint32_t o = t[std::size_t(corner)], i = t[std::size_t((corner + 1) % 3)],
                          j = t[std::size_t((corner + 2) % 3)];
      const Vec3 u = base.positions[i] - base.positions[o],
                 v = base.positions[j] - base.positions[o];
      // Half the cotangent of the angle at o, which weighs the opposite edge (i, j).
      const double w = 0.5 * dot(u, v) / twice_area;
      k.emplace_back(Eigen::Index(i), Eigen::Index(j), -w);
      k.emplace_back(Eigen::Index(j), Eigen::Index(i), -w);
      k.emplace_back(Eigen::Index(i), Eigen::Index(i), w);
      k.emplace_back(Eigen::Index(j), Eigen::Index(j), w);
      m->mass[Eigen::Index(o)] += twice_area / 6;
    }
  }
  if (!(total_area > 0))
    throw InputError("mesh::LargeScaleFilter: " + what +
                     " has no triangle with an area; expected a surface mesh");
  // Vertices in no triangle keep their place: a unit mass and no coupling.
  for (Eigen::Index v = 0; v < m->mass.size(); ++v)
    if (!(m->mass[v] > 0)) m->mass[v] = 1;
  const Eigen::Index size = Eigen::Index(n);
  Eigen::SparseMatrix<double> A(size, size);
  A.setFromTriplets(k.begin(), k.end());
  A *= time / steps;
  for (Eigen::Index v = 0; v < size; ++v) A.coeffRef(v, v) += m->mass[v];
  m->solver.compute(A);
  if (m->solver.info() != Eigen::Success)
    throw InputError("mesh::LargeScaleFilter: " + what +
                     ": the diffusion system could not be factored; expected a surface whose "
                     "triangles are not degenerate");
}

LargeScaleFilter::~LargeScaleFilter() = default;
LargeScaleFilter::LargeScaleFilter(LargeScaleFilter&&) noexcept = default;
LargeScaleFilter& LargeScaleFilter::operator=(LargeScaleFilter&&) noexcept = default;

double LargeScaleFilter::time() const {
  return m->time;
}
int LargeScaleFilter::steps() const {
  return m->steps;
}

std::vector<Vec3> LargeScaleFilter::apply(const std::vector<Vec3>& positions,
                                          const std::string& what) const {
  if (positions.size() != m->vertices)
    throw InputError("mesh::LargeScaleFilter: " + what + " has " +
                     std::to_string(positions.size()) + " vertices, expected " +
                     std::to_string(m->vertices) + " (the base shape's topology)");
  const Eigen::Index n = Eigen::Index(m->vertices);
  Eigen::MatrixXd x(n, 3);
  for (Eigen::Index v = 0; v < n; ++v)
    for (int c = 0; c < 3; ++c) x(v, c) = positions[std::size_t(v)][std::size_t(c)];
  for (int s = 0; s < m->steps; ++s) {
    const Eigen::MatrixXd rhs = m->mass.asDiagonal() * x;
    x = m->solver.solve(rhs);
  }
  std::vector<Vec3> out(m->vertices);
  for (Eigen::Index v = 0; v < n; ++v) out[std::size_t(v)] = {x(v, 0), x(v, 1), x(v, 2)};
  return out;
}

NormalChange normal_change(const Mesh& mesh, const std::vector<Vec3>& smoothed,
                           const std::vector<std::uint8_t>& include) {
  Mesh after = mesh;
  after.positions = smoothed;
  const auto n0 = vertex_normals(mesh), n1 = vertex_normals(after);
  // Vertex areas (a third of each triangle's) weigh the angles, so that dense and coarse
  // regions count by the skin they cover.
  std::vector<double> area(mesh.positions.size(), 0.0);
  for (const Tri& t : mesh.triangles) {
    const double a = length(cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                                  mesh.positions[t[2]] - mesh.positions[t[0]])) /
                     6;
    for (auto v : t) area[v] += a;
  }
  std::vector<std::pair<double, double>> angles;  // (degrees, area)
  double total = 0, sum = 0;
  for (std::size_t v = 0; v < n0.size(); ++v) {
    if ((!include.empty() && !include[v]) || !(area[v] > 0)) continue;
    const double c = std::clamp(dot(n0[v], n1[v]), -1.0, 1.0);
    const double deg = std::acos(c) * 180.0 / M_PI;
    angles.emplace_back(deg, area[v]);
    total += area[v];
    sum += deg * area[v];
  }
  NormalChange out;
  if (!(total > 0)) return out;
  out.mean_degrees = sum / total;
  std::sort(angles.begin(), angles.end());
  double acc = 0;
  for (const auto& [deg, a] : angles) {
    acc += a;
    out.p95_degrees = deg;
    if (acc >= 0.95 * total) break;
  }
  return out;
}

}  // namespace furrow::mesh
