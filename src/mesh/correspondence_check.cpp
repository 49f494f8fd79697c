#include "furrow/mesh/correspondence_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace furrow::mesh {

namespace {

double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * length(cross(b - a, c - a));
}

std::string shown(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", x);
  return b;
}

}  // namespace

std::string patch_label(const FaceTemplate& t, std::size_t p) {
  std::string s = "patch " + std::to_string(p) + " (" + t.patches[p].region + ":";
  for (int v : t.patches[p].vertices) s += " " + t.vertices[std::size_t(v)].name;
  return s + ")";
}

CorrespondCheck check_correspondence(const Correspondence& c, const FaceTemplate& t,
                                     const CorrespondCheckBounds& bounds) {
  CorrespondCheck r;
  r.patches.resize(t.patches.size());
  std::vector<double> atlas_area(t.patches.size(), 0);
  for (std::size_t ti = 0; ti < c.mesh.triangles.size(); ++ti) {
    const int p = c.triangle_patch[ti];
    if (p < 0 || std::size_t(p) >= r.patches.size()) continue;
    const Tri& x = c.mesh.triangles[ti];
    const double a =
        triangle_area(c.mesh.positions[x[0]], c.mesh.positions[x[1]], c.mesh.positions[x[2]]);
    // A hole's filling is no surface of the face: its 3D shape is made up (a fan to the
    // border's mean), so it counts by its share of the patch in the atlas.
    const double uv_area =
        std::abs(signed_area(c.atlas_uv[x[0]], c.atlas_uv[x[1]], c.atlas_uv[x[2]]));
    atlas_area[std::size_t(p)] += uv_area;
    if (c.input_triangle[ti] < 0)
      r.patches[std::size_t(p)].opening_share += uv_area;
    else
      r.patches[std::size_t(p)].area += a;
  }
  const bool placed = c.landmark_vertex.size() == t.vertices.size();
  double area = 0, landmark_area = 0;
  for (std::size_t p = 0; p < t.patches.size(); ++p) {
    PatchCheck& k = r.patches[p];
    if (p < c.report.patches.size()) {
      k.flipped = c.report.patches[p].flipped;
      k.triangles = c.report.patches[p].triangles;
      k.l2_stretch = c.report.patches[p].l2_stretch;
    }
    const auto& vs = t.patches[p].vertices;
    if (placed) {
      const auto at = [&](std::size_t i) {
        return c.mesh.positions[std::size_t(c.landmark_vertex[std::size_t(vs[i % vs.size()])])];
      };
      // A quad's corners need not be planar: the mean over both diagonals' splits.
      if (vs.size() == 3) {
        k.landmark_area = triangle_area(at(0), at(1), at(2));
      } else {
        for (std::size_t s = 0; s < vs.size(); ++s)
          k.landmark_area += triangle_area(at(s), at(s + 1), at(s + 2)) / 2;
      }
    }
    if (atlas_area[p] > 0) k.opening_share /= atlas_area[p];
    if (k.landmark_area > 0) k.area_ratio = k.area / k.landmark_area;
    if (k.area > 0) area += k.area, landmark_area += k.landmark_area;
  }
  if (landmark_area > 0) r.region_area_ratio = area / landmark_area;

  const auto add = [&](std::vector<std::string>& to, std::size_t p, const std::string& what,
                       const std::string& hint) {
    to.push_back(patch_label(t, p) + ": " + what + "; " + hint);
  };
  for (std::size_t p = 0; p < t.patches.size(); ++p) {
    const PatchCheck& k = r.patches[p];
    if (k.area <= 0) continue;
    const std::string region = region_without_side(t.patches[p].region);
    const bool opening_side = region == "lips" || region == "mouth" || region == "eye";
    const std::string hint =
        opening_side ? "the landmarks on the " + region +
                           "'s edge are likely inside the opening: move them onto the edge of "
                           "the lips or lids"
                     : "its corner landmarks are likely misplaced: check them in the landmark "
                       "file";
    if (k.flipped)
      add(k.flipped > std::max(double(bounds.flipped), bounds.flipped_share * double(k.triangles))
              ? r.problems
              : r.warnings,
          p,
          std::to_string(k.flipped) + " of " + std::to_string(k.triangles) +
              " triangles flipped in the atlas (at most " + std::to_string(bounds.flipped) +
              " or " + shown(100 * bounds.flipped_share) + "% expected)",
          hint);
    if (k.area_ratio > bounds.area_ratio)
      add(r.problems, p,
          "its surface is " + shown(k.area_ratio) + " times the area its landmarks span (at most " +
              shown(bounds.area_ratio) + " expected)",
          hint);
    if (k.l2_stretch > bounds.l2_stretch)
      add(r.problems, p,
          "L2 stretch " + shown(k.l2_stretch) + " (at most " + shown(bounds.l2_stretch) +
              " expected)",
          hint);
    if (k.opening_share > bounds.opening_share)
      add(r.problems, p,
          shown(100 * k.opening_share) + "% of it closes a hole of the mesh (at most " +
              shown(100 * bounds.opening_share) +
              "% expected): it crosses an opening, or the mesh lacks surface there (a hole "
              "left by the scan: fill it before corresponding)",
          hint);
  }
  if (r.region_area_ratio > bounds.region_area_ratio)
    r.problems.push_back("the face region in the atlas is " + shown(r.region_area_ratio) +
                         " times the area its landmarks span (at most " +
                         shown(bounds.region_area_ratio) +
                         " expected): the patches take in surface beyond the face's landmarks");
  return r;
}

}  // namespace furrow::mesh
