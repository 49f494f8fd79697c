#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/mesh/smooth.hpp"
#include "mesh_fixtures.hpp"

using namespace furrow;
using mesh::Vec3;

namespace {

// Each vertex's neighbours along the triangles' edges.
std::vector<std::set<std::uint32_t>> neighbours(const mesh::Mesh& m) {
  std::vector<std::set<std::uint32_t>> out(m.positions.size());
  for (const auto& t : m.triangles)
    for (int c = 0; c < 3; ++c) {
      out[t[std::size_t(c)]].insert(t[std::size_t((c + 1) % 3)]);
      out[t[std::size_t(c)]].insert(t[std::size_t((c + 2) % 3)]);
    }
  return out;
}

// The grid's border vertices: those with x or y at +-1.
std::vector<bool> on_border(const mesh::Mesh& plane) {
  std::vector<bool> out;
  for (const auto& p : plane.positions)
    out.push_back(std::fabs(std::fabs(p[0]) - 1) < 1e-12 || std::fabs(std::fabs(p[1]) - 1) < 1e-12);
  return out;
}

// Roughness: the RMS of the umbrella Laplacian (a vertex minus its neighbours' mean) over the
// interior vertices; zero on a plane, and on a sphere about (spacing^2 / radius), far below
// what noise of a tenth of the spacing gives.
double roughness(const std::vector<Vec3>& p, const std::vector<std::set<std::uint32_t>>& nb,
                 const std::vector<bool>& border) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (border[i]) continue;
    Vec3 mean{0, 0, 0};
    for (auto j : nb[i])
      for (int c = 0; c < 3; ++c)
        mean[std::size_t(c)] += p[j][std::size_t(c)] / double(nb[i].size());
    for (int c = 0; c < 3; ++c) sum += std::pow(p[i][std::size_t(c)] - mean[std::size_t(c)], 2);
    ++n;
  }
  return std::sqrt(sum / double(n));
}

double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2));
}

}  // namespace

TEST_CASE("smoothing a noisy plane removes most of its roughness and holds its border") {
  mesh::Mesh plane = test::plane_grid(20);  // spacing 0.1
  const auto nb = neighbours(plane);
  const auto border = on_border(plane);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> noise(-0.01, 0.01);
  for (auto& p : plane.positions) p[2] += noise(rng);  // border vertices too: they must stay
  const std::vector<Vec3> before = plane.positions;

  const std::vector<Vec3> after = mesh::smooth_shape(plane, 1e-3, 10, "the noisy plane");
  REQUIRE(after.size() == before.size());
  const double r0 = roughness(before, nb, border), r1 = roughness(after, nb, border);
  CAPTURE(r0);
  CAPTURE(r1);
  CHECK(r1 < 0.25 * r0);
  double border_moved = 0, interior_z = 0;
  for (std::size_t i = 0; i < after.size(); ++i) {
    if (border[i])
      border_moved = std::max(border_moved, distance(after[i], before[i]));
    else
      interior_z = std::max(interior_z, std::fabs(after[i][2]));
  }
  CHECK(border_moved == 0.0);  // border vertices are held exactly
  CHECK(interior_z < 0.01);    // no vertex left the noise's band: smoothing, not drift
}

TEST_CASE("a flat plane is a fixed point of the flow") {
  const mesh::Mesh plane = test::plane_grid(12);
  const std::vector<Vec3> after = mesh::smooth_shape(plane, 1e-2, 20, "the plane");
  double moved = 0;
  for (std::size_t i = 0; i < after.size(); ++i)
    moved = std::max(moved, distance(after[i], plane.positions[i]));
  CHECK(moved < 1e-9);
}

TEST_CASE("smoothing a noisy sphere cap removes the noise and keeps the sphere") {
  Vec3 centre;
  const double radius = 2.0;
  mesh::Mesh cap = test::sphere_cap(24, radius, centre);  // spacing about 0.08
  const auto nb = neighbours(cap);
  const auto border = on_border(test::plane_grid(24));  // the same vertices, before bending
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-0.005, 0.005);
  for (std::size_t i = 0; i < cap.positions.size(); ++i) {
    if (border[i]) continue;
    auto& p = cap.positions[i];
    const double d = distance(p, centre), k = (d + noise(rng)) / d;  // along the radius
    for (std::size_t c = 0; c < 3; ++c) p[c] = centre[c] + k * (p[c] - centre[c]);
  }
  // The noise: the RMS of the umbrella Laplacian of the distance to the centre, which the
  // sphere itself does not have. The shape: how far the surface is from the sphere.
  const auto radial_roughness = [&](const std::vector<Vec3>& p) {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (border[i]) continue;
      double mean = 0;
      for (auto j : nb[i]) mean += distance(p[j], centre) / double(nb[i].size());
      sum += std::pow(distance(p[i], centre) - mean, 2);
      ++n;
    }
    return std::sqrt(sum / double(n));
  };
  const auto off_sphere = [&](const std::vector<Vec3>& p) {
    double worst = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!border[i]) worst = std::max(worst, std::fabs(distance(p[i], centre) - radius));
    return worst;
  };
  const std::vector<Vec3> after = mesh::smooth_shape(cap, 1e-4, 10, "the noisy cap");
  const double r0 = radial_roughness(cap.positions), r1 = radial_roughness(after);
  CAPTURE(r0);
  CAPTURE(r1);
  CHECK(r1 < 0.5 * r0);
  // The large shape stays: every vertex within twice the noise's amplitude of the sphere (the
  // flow shrinks a sphere a little, and run much longer would flatten the cap towards the
  // minimal surface of its border).
  CHECK(off_sphere(after) < 0.01);
  for (std::size_t i = 0; i < after.size(); ++i)
    if (border[i]) CHECK(distance(after[i], cap.positions[i]) == 0.0);
}

TEST_CASE("smooth_shape refuses a non-positive time or no iterations, and non-manifold meshes") {
  const mesh::Mesh plane = test::plane_grid(4);
  CHECK_THROWS_AS(mesh::smooth_shape(plane, 0.0, 10, "p"), InputError);
  CHECK_THROWS_AS(mesh::smooth_shape(plane, -1e-3, 10, "p"), InputError);
  CHECK_THROWS_AS(mesh::smooth_shape(plane, std::nan(""), 10, "p"), InputError);
  CHECK_THROWS_AS(mesh::smooth_shape(plane, 1e-3, 0, "p"), InputError);
  // Ten triangles on one edge: a fan no surface has.
  mesh::Mesh fan;
  fan.positions = {{0, 0, 0}, {1, 0, 0}};
  for (int i = 0; i < 10; ++i) {
    const double a = 0.6 * i;
    fan.positions.push_back({0.5, std::cos(a), std::sin(a)});
    fan.triangles.push_back({0, 1, std::uint32_t(2 + i)});
  }
  CHECK_THROWS_WITH_AS(mesh::smooth_shape(fan, 1e-3, 10, "the fan"), doctest::Contains("the fan"),
                       InputError);
}
