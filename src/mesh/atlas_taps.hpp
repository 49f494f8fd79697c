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
#include "texel_raster.hpp"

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

  const Correspondence& correspondence() const { return m_c; }
  int width() const { return m_width; }
  int height() const { return m_height; }

 private:
  const Correspondence& m_c;
  int m_width, m_height;
  std::vector<std::array<float, 2>> m_own;  // NaN where no patch triangle covers the texel
};

// The one loop of both users: each texel (x, y) of UDIM tile `tile`'s size x size own-UV map
// that a patch triangle of the surface's face covers, with the taps of its atlas point kept
// near (keep_near): fn(x, y, taps), the rows in bands over threads, a later triangle winning a
// texel (as mesh::bake draws).
template <class Fn>
void for_own_texel_taps(const AtlasSurface& surface, int size, int tile, Fn&& fn) {
  const Correspondence& c = surface.correspondence();
  const Mesh& m = c.mesh;
  for_bands(size, 0, [&](int y0, int y1) {
    for (std::size_t ti = 0; ti < m.triangles.size(); ++ti) {
      if (c.triangle_patch[ti] < 0) continue;
      const Tri& tri = m.triangles[ti];
      std::array<Vec2, 3> px, atlas, own;
      for (std::size_t k = 0; k < 3; ++k) {
        own[k] = m.uvs[m.triangle_uvs[ti][k]];
        px[k] = to_tile_texel(own[k], tile, size);
        atlas[k] = c.atlas_uv[tri[k]];
      }
      const double reach = surface.reach(ti);
      rasterize(px, size, y0, y1, [&](int x, int y, const std::array<double, 3>& l) {
        Taps t = bilinear_taps(l[0] * atlas[0][0] + l[1] * atlas[1][0] + l[2] * atlas[2][0],
                               l[0] * atlas[0][1] + l[1] * atlas[1][1] + l[2] * atlas[2][1],
                               surface.width(), surface.height());
        surface.keep_near(t,
                          {l[0] * own[0][0] + l[1] * own[1][0] + l[2] * own[2][0],
                           l[0] * own[0][1] + l[1] * own[1][1] + l[2] * own[2][1]},
                          reach);
        fn(x, y, t);
      });
    }
  });
}

}  // namespace furrow::mesh::raster
