#include "furrow/mesh/blend_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "furrow/error.hpp"

namespace furrow::mesh {

std::vector<double> nonnegative_least_squares(const std::vector<double>& gram,
                                              const std::vector<double>& rhs, int k) {
  if (k < 0 || gram.size() != std::size_t(k) * std::size_t(k) || rhs.size() != std::size_t(k))
    throw InternalError("mesh::nonnegative_least_squares(): sizes disagree");
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> G(
      gram.data(), k, k);
  const Eigen::Map<const Eigen::VectorXd> h(rhs.data(), k);
  double scale = 0;
  for (int i = 0; i < k; ++i) scale = std::max(scale, std::abs(G(i, i)));
  if (!(scale > 0)) return std::vector<double>(std::size_t(k), 0.0);
  // A tiny ridge keeps the passive-set systems solvable when two expressions move the same
  // vertices the same way (then either may take the weight; the ridge splits it evenly).
  const double ridge = 1e-10 * scale;
  const double tolerance = 1e-12 * scale * std::max(1.0, h.cwiseAbs().maxCoeff());
  Eigen::VectorXd w = Eigen::VectorXd::Zero(k);
  std::vector<bool> passive(std::size_t(k), false);
  const auto solve_passive = [&]() {
    std::vector<int> idx;
    for (int i = 0; i < k; ++i)
      if (passive[std::size_t(i)]) idx.push_back(i);
    const int p = int(idx.size());
    Eigen::MatrixXd Gp(p, p);
    Eigen::VectorXd hp(p);
    for (int a = 0; a < p; ++a) {
      hp(a) = h(idx[std::size_t(a)]);
      for (int b = 0; b < p; ++b) Gp(a, b) = G(idx[std::size_t(a)], idx[std::size_t(b)]);
      Gp(a, a) += ridge;
    }
    const Eigen::VectorXd sp = Gp.ldlt().solve(hp);
    Eigen::VectorXd s = Eigen::VectorXd::Zero(k);
    for (int a = 0; a < p; ++a) s(idx[std::size_t(a)]) = sp(a);
    return s;
  };
  for (int outer = 0; outer < 3 * k + 3; ++outer) {
    const Eigen::VectorXd grad = h - G * w;
    int best = -1;
    for (int i = 0; i < k; ++i)
      if (!passive[std::size_t(i)] && grad(i) > tolerance && (best < 0 || grad(i) > grad(best)))
        best = i;
    if (best < 0) break;
    passive[std::size_t(best)] = true;
    for (int inner = 0; inner <= k; ++inner) {
      const Eigen::VectorXd s = solve_passive();
      bool feasible = true;
      double alpha = 1;
      for (int i = 0; i < k; ++i)
        if (passive[std::size_t(i)] && s(i) <= 0) {
          feasible = false;
          alpha = std::min(alpha, w(i) / std::max(w(i) - s(i), 1e-300));
        }
      if (feasible) {
        w = s;
        break;
      }
      w += alpha * (s - w);
      for (int i = 0; i < k; ++i)
        if (passive[std::size_t(i)] && w(i) <= 1e-14) {
          passive[std::size_t(i)] = false;
          w(i) = 0;
        }
    }
  }
  std::vector<double> out(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) out[std::size_t(i)] = std::max(0.0, w(i));
  return out;
}

namespace {

// Normal equations of the blend over the vertices with `in(v)`.
template <class In>
std::vector<double> fit_over(const std::vector<std::vector<Vec3>>& deltas,
                             const std::vector<Vec3>& offset, const In& in, bool* moved) {
  const int k = int(deltas.size());
  std::vector<double> G(std::size_t(k) * std::size_t(k), 0.0), h(std::size_t(k), 0.0);
  for (std::size_t v = 0; v < offset.size(); ++v) {
    if (!in(v)) continue;
    for (int i = 0; i < k; ++i) {
      const Vec3& di = deltas[std::size_t(i)][v];
      h[std::size_t(i)] += dot(di, offset[v]);
      for (int j = i; j < k; ++j) {
        const double g = dot(di, deltas[std::size_t(j)][v]);
        G[std::size_t(i * k + j)] += g;
        if (j != i) G[std::size_t(j * k + i)] += g;
      }
    }
  }
  double diag = 0;
  for (int i = 0; i < k; ++i) diag = std::max(diag, G[std::size_t(i * k + i)]);
  *moved = diag > 0;
  return nonnegative_least_squares(G, h, k);
}

Eigen::Matrix3d rotation_of(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

}  // namespace

BlendFit fit_blend(const std::vector<Vec3>& neutral, const std::vector<std::vector<Vec3>>& shapes,
                   const std::vector<Vec3>& frame, const std::vector<int>& vertex_group, int groups,
                   const std::string& what, const BlendFitOptions& options) {
  const std::size_t n = neutral.size();
  if (frame.size() != n)
    throw InputError("mesh::fit_blend(): " + what + " has " + std::to_string(frame.size()) +
                     " vertices, expected " + std::to_string(n) + " (the target's)");
  if (vertex_group.size() != n)
    throw InternalError("mesh::fit_blend(): one group per vertex expected");
  for (const auto& s : shapes)
    if (s.size() != n) throw InternalError("mesh::fit_blend(): a shape has other vertices");
  const int k = int(shapes.size());
  std::vector<std::vector<Vec3>> deltas;
  for (const auto& s : shapes) {
    std::vector<Vec3> d(n);
    for (std::size_t v = 0; v < n; ++v) d[v] = s[v] - neutral[v];
    deltas.push_back(std::move(d));
  }
  BlendFit fit;
  fit.weights.assign(std::size_t(k), 0.0);
  fit.group_weights.assign(std::size_t(std::max(groups, 0)), std::vector<double>(std::size_t(k)));

  // The head motion and the whole-face weights together, by Gauss-Newton on the unposing
  // transform U(x) = R x + t (frame -> model): each step solves for a small turn w, a shift d and
  // the weights at once, |U(f) + w x U(f) + d - n - sum_i w_i D_i|^2 with the weights >= 0
  // (the pose unknowns eliminated by their Schur complement, the weights by NNLS). Solving
  // them together matters: an expression that moves the whole face a little looks like head
  // motion, and alternating the two fits converges very slowly.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  {
    // Start from the rigid fit of the neutral, so the first linearization is close.
    const Similarity start = fit_similarity(frame, neutral, false, what);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = start.rotation[std::size_t(r * 3 + c)];
    t = Eigen::Vector3d(start.translation[0], start.translation[1], start.translation[2]);
  }
  const int m = 6 + k;
  std::vector<Eigen::Vector3d> u(n);
  for (int round = 0; round < std::max(1, options.max_rounds); ++round) {
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m, m);
    Eigen::VectorXd h = Eigen::VectorXd::Zero(m);
    Eigen::MatrixXd A(3, m);
    for (std::size_t v = 0; v < n; ++v) {
      u[v] = R * Eigen::Vector3d(frame[v][0], frame[v][1], frame[v][2]) + t;
      const Eigen::Vector3d& x = u[v];
      // w x u = -[u]x w
      A << 0, x.z(), -x.y(), 1, 0, 0, Eigen::RowVectorXd::Zero(k),  //
          -x.z(), 0, x.x(), 0, 1, 0, Eigen::RowVectorXd::Zero(k),   //
          x.y(), -x.x(), 0, 0, 0, 1, Eigen::RowVectorXd::Zero(k);
      for (int i = 0; i < k; ++i)
        for (int c = 0; c < 3; ++c) A(c, 6 + i) = -deltas[std::size_t(i)][v][std::size_t(c)];
      const Eigen::Vector3d b(neutral[v][0] - x.x(), neutral[v][1] - x.y(), neutral[v][2] - x.z());
      G.noalias() += A.transpose() * A;
      h.noalias() += A.transpose() * b;
    }
    const Eigen::MatrixXd Gpp = G.topLeftCorner(6, 6), Gpw = G.topRightCorner(6, k);
    const Eigen::LDLT<Eigen::MatrixXd> pp(Gpp);
    const Eigen::MatrixXd reduced = G.bottomRightCorner(k, k) - Gpw.transpose() * pp.solve(Gpw);
    const Eigen::VectorXd hr = h.tail(k) - Gpw.transpose() * pp.solve(h.head(6));
    std::vector<double> gram(static_cast<std::size_t>(k * k)), rhs(static_cast<std::size_t>(k));
    for (int i = 0; i < k; ++i) {
      rhs[std::size_t(i)] = hr(i);
      for (int j = 0; j < k; ++j)
        gram[std::size_t(i * k + j)] = 0.5 * (reduced(i, j) + reduced(j, i));
    }
    const auto w = nonnegative_least_squares(gram, rhs, k);
    Eigen::VectorXd wv(k);
    for (int i = 0; i < k; ++i) wv(i) = w[std::size_t(i)];
    const Eigen::VectorXd pose = pp.solve(h.head(6) - Gpw * wv);
    const Eigen::Matrix3d turn = rotation_of(pose.head(3));
    R = turn * R;
    t = turn * t + pose.tail(3);
    double change = pose.head(3).norm();
    for (int i = 0; i < k; ++i)
      change = std::max(change, std::abs(w[std::size_t(i)] - fit.weights[std::size_t(i)]));
    fit.weights = w;
    fit.rounds = round + 1;
    if (change < options.tolerance) break;
  }
  std::vector<Vec3> offset(n);
  for (std::size_t v = 0; v < n; ++v) {
    const Eigen::Vector3d x = R * Eigen::Vector3d(frame[v][0], frame[v][1], frame[v][2]) + t;
    offset[v] = Vec3{x.x(), x.y(), x.z()} - neutral[v];
  }
  // Per region, under that head motion: the region's own weights.
  for (int g = 0; g < groups; ++g) {
    bool moved = false;
    auto w = fit_over(
        deltas, offset, [&](std::size_t v) { return vertex_group[v] == g; }, &moved);
    // A region no expression moves has no weights of its own: it follows the whole face.
    fit.group_weights[std::size_t(g)] = moved ? std::move(w) : fit.weights;
  }
  // The head: the inverse of U.
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d ht = -(Rt * t);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) fit.head.rotation[std::size_t(r * 3 + c)] = Rt(r, c);
  fit.head.translation = {ht.x(), ht.y(), ht.z()};
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const int g = vertex_group[v];
    if (g < 0) continue;
    const auto& w = g < groups ? fit.group_weights[std::size_t(g)] : fit.weights;
    Vec3 e = offset[v];
    for (int i = 0; i < k; ++i) e = e - w[std::size_t(i)] * deltas[std::size_t(i)][v];
    sum += dot(e, e);
    ++count;
  }
  fit.rms = count ? std::sqrt(sum / double(count)) : 0.0;
  return fit;
}

}  // namespace furrow::mesh
