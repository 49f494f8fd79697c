// The large scale of registered shapes (docs/method.md 4.1): one linear low-pass operator L,
// built once on a base shape (the neutral E0) and applied to every shape of its topology (the
// expressions Ei), so that shapes registered vertex to vertex stay registered and the large
// scale of a blend is the blend of the large scales. L is implicit diffusion of the vertex
// positions, x' = (M + dt K)^-1 M x, `steps` times, with K the cotangent Laplacian and M the
// lumped (barycentric) mass matrix of the base, free boundary (nothing held, so that detail at
// the eye and mouth openings is low-passed too). Diffusing for time t is a Gaussian of variance
// 2 t along the surface: t = sigma^2 / 2 removes what a blur of sigma removes from a map.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

// The diffusion time whose kernel has standard deviation `sigma` (mesh units): sigma^2 / 2.
double diffusion_time(double sigma);

class LargeScaleFilter {
 public:
  // Factored once (sparse Cholesky). Throws InputError naming `what` when the time or steps
  // are out of range or the base has no triangles with area.
  LargeScaleFilter(const Mesh& base, double time, int steps, const std::string& what);
  ~LargeScaleFilter();
  LargeScaleFilter(LargeScaleFilter&&) noexcept;
  LargeScaleFilter& operator=(LargeScaleFilter&&) noexcept;

  // L applied to positions of the base's topology (the same vertex count); InputError naming
  // `what` otherwise.
  std::vector<Vec3> apply(const std::vector<Vec3>& positions, const std::string& what) const;

  double time() const;
  int steps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m;
};

// How far smoothing turned a mesh's normals: the angle between the area-weighted vertex
// normals of `mesh` and of `mesh` at `smoothed`, in degrees, weighted by vertex area, over the
// vertices with `include[v]` set (all when empty).
struct NormalChange {
  double mean_degrees = 0;
  double p95_degrees = 0;
};
NormalChange normal_change(const Mesh& mesh, const std::vector<Vec3>& smoothed,
                           const std::vector<std::uint8_t>& include = {});

}  // namespace furrow::mesh
