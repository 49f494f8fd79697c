// The atlas map's bilinear taps for a texel of the face's own UVs, kept on the surface near it:
// shared by the resampling into the own UVs (bake.cpp's mesh::resample_to_own_uvs, per call)
// and its table (texel_binding.cpp's mesh::bind_resample, once per layout), which must decide
// alike. Internal to the mesh layer.
//
// Why: the atlas packs the charts of the face side by side, and a chart is slit open where it
// would not flatten; a bilinear sample near a chart's edge can take a tap from the chart next to
// it, which shows another place of the face (a normal from the other side of a lip, say). Such a
// tap is covered (its support is 1), so the blend passes for surface and its normal is short and
// turned (identity000 at 1024: 219 own texels shorter than 0.9). A tap is on the surface near the
// texel when its own surface point lies within the reach of the texel's triangle in the own UVs;
// one that does not is replaced by a tap of the same sample that does (as clamping at the chart's
// edge would), so the blend is of the surface around the texel only. Both UV layouts are fixed
// for a face, so the decision does not move with its animation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh::raster {

// A bilinear sample of a width x height map: its four texels (y * width + x) in the order
// (x0, y0), (x1, y0), (x0, y1), (x1, y1), and the fractions towards x1 and y1.
struct Taps {
  std::array<std::uint32_t, 4> tap;
  double fx = 0, fy = 0;
};

// raster::bilinear's taps and fractions at UV (u, v).
Taps bilinear_taps(double u, double v, int width, int height);

class AtlasSurface {
 public:
  // The patch triangles of c.mesh drawn in a width x height atlas (as mesh::bake draws them,
  // a later triangle winning a texel): per texel centre, the point of the face there in its
  // own UVs.
  AtlasSurface(const Correspondence& c, int width, int height);

  // How far in the own UVs a tap of a sample in triangle `triangle` may lie: three times the
  // farthest a tap can be (a texel's diagonal), carried into the own UVs by the triangle's
  // scale between the two layouts; infinite where the triangle has no area in the atlas.
  double reach(std::size_t triangle) const;

  // Replaces each covered tap of `t` whose own point is farther than `reach` from `own_uv` by
  // its horizontal, else vertical, else diagonal neighbour in the sample that is near; taps the
  // atlas does not cover are left (their support is 0), and so is a sample with no near tap.
  void keep_near(Taps& t, const Vec2& own_uv, double reach) const;

 private:
  const Correspondence& m_c;
  int m_width, m_height;
  std::vector<std::array<float, 2>> m_own;  // NaN where no patch triangle covers the texel
};

}  // namespace furrow::mesh::raster
