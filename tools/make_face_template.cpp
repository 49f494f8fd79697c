// Builds templates/face68.json, furrow's default face template, from ICT-FaceKit's generic
// neutral face (../shared/data/ict-facekit): its 68 iBUG landmarks plus derived points, laid out
// in the atlas by a cylindrical projection of the neutral face (arc length around a vertical
// axis, height), and tiled into triangles (always convex) by a constrained Delaunay
// triangulation whose constraints are the chart border, the eye and mouth openings and the
// outer lip line. A developer tool: the JSON it writes is committed; tests check that it still
// reproduces it.
//
//   furrow_make_face_template ICT_DIR OUTPUT.json
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <set>

#include "furrow/error.hpp"
#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"

using namespace furrow::mesh;

namespace {

std::string ibug_name(int i) {
  const char* group = i <= 16   ? "jaw"
                      : i <= 26 ? "brow"
                      : i <= 35 ? "nose"
                      : i <= 47 ? "eye"
                                : "lip";
  char buf[16];
  std::snprintf(buf, sizeof buf, "%s_%02d", group, i);
  return buf;
}

// up(f) = f * (B - C): B the middle of the brows (19, 24), C the chin (8): the face's own
// vertical measure, so that derived points scale with the face.
std::map<std::string, double> above(std::map<std::string, double> base, double f) {
  base[ibug_name(19)] += 0.5 * f;
  base[ibug_name(24)] += 0.5 * f;
  base[ibug_name(8)] -= f;
  return base;
}

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

bool inside(const std::vector<Vec2>& poly, const Vec2& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i][1] > p[1]) != (poly[j][1] > p[1]) &&
        p[0] < (poly[j][0] - poly[i][0]) * (p[1] - poly[i][1]) / (poly[j][1] - poly[i][1]) +
                   poly[i][0])
      in = !in;
  return in;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc != 3) {
    std::cerr << "usage: furrow_make_face_template ICT_DIR OUTPUT.json\n";
    return 2;
  }
  const std::string dir = argv[1];
  const Mesh ict = read_mesh(dir + "/generic_neutral_mesh.obj");

  FaceTemplate t;
  t.name = "face68";
  t.description =
      "furrow's default face template: the 68 iBUG / Multi-PIE landmarks plus derived points "
      "(forehead to the hairline, temples, cheeks, chin), tiled into convex triangle patches "
      "laid out like the face (a cylindrical projection of ICT-FaceKit's generic neutral). Eye "
      "and mouth openings are holes bounded by patch borders; lips, nose and eyelids are masked.";
  for (int i = 0; i < 68; ++i) t.vertices.push_back({ibug_name(i), {0, 0}, i, {}});
  const auto derived = [&](const std::string& name, std::map<std::string, double> w) {
    t.vertices.push_back({name, {0, 0}, -1, std::move(w)});
  };
  const int brows[6] = {17, 19, 21, 22, 24, 26};
  for (int k = 0; k < 6; ++k)
    derived("forehead_" + std::to_string(k + 1), above({{ibug_name(brows[k]), 1.0}}, 0.2));
  // The hairline row at 0.46 of the brow-to-chin height above the brows: nearly as high as
  // ICT-FaceKit's brow expressions move the forehead (0.5, where its skin meets the hair). Above
  // 0.46 the forehead turns back to the scalp, and points put onto it along the face's forward
  // direction graze it: small changes of the landmarks move them far. Faces cut lower draw the
  // row back (docs/templates.md).
  for (int k = 0; k < 6; ++k)
    derived("hairline_" + std::to_string(k + 1), above({{ibug_name(brows[k]), 1.0}}, 0.46));
  // The midline above the nose, so that no patch straddles it: regions split into sides.
  const std::map<std::string, double> between_brows{{ibug_name(21), 0.5}, {ibug_name(22), 0.5}};
  derived("glabella_mid", between_brows);
  derived("forehead_mid", above(between_brows, 0.2));
  derived("hairline_mid", above(between_brows, 0.46));
  derived("temple_r", above({{ibug_name(0), 1.0}}, 0.22));
  derived("temple_l", above({{ibug_name(16), 1.0}}, 0.22));
  derived("cheek_r", {{ibug_name(2), 0.4}, {ibug_name(41), 0.3}, {ibug_name(31), 0.3}});
  derived("cheek_l", {{ibug_name(14), 0.4}, {ibug_name(46), 0.3}, {ibug_name(35), 0.3}});
  derived("cheek_low_r", {{ibug_name(4), 0.4}, {ibug_name(48), 0.3}, {ibug_name(31), 0.3}});
  derived("cheek_low_l", {{ibug_name(12), 0.4}, {ibug_name(54), 0.3}, {ibug_name(35), 0.3}});
  // Eyelids and under-eye: between the eye opening and the brows and cheeks, so that eye
  // patches are not slivers reaching from the lid to the brow.
  derived("lid_r_1", {{ibug_name(37), 0.5}, {ibug_name(19), 0.5}});
  derived("lid_r_2", {{ibug_name(38), 0.5}, {ibug_name(20), 0.5}});
  // The outer lid points sit just above the eye's corner (by 0.15 of the lid-to-brow height):
  // the skin beyond the corner is where crow's feet form, and only the lids are masked.
  derived("lid_r_out", {{ibug_name(36), 1.0}, {ibug_name(19), 0.15}, {ibug_name(41), -0.15}});
  derived("under_r_1", {{ibug_name(41), 1.35}, {ibug_name(19), -0.35}});
  derived("under_r_2", {{ibug_name(40), 1.35}, {ibug_name(20), -0.35}});
  derived("lid_l_1", {{ibug_name(44), 0.5}, {ibug_name(24), 0.5}});
  derived("lid_l_2", {{ibug_name(43), 0.5}, {ibug_name(23), 0.5}});
  derived("lid_l_out", {{ibug_name(45), 1.0}, {ibug_name(24), 0.15}, {ibug_name(46), -0.15}});
  derived("under_l_1", {{ibug_name(46), 1.35}, {ibug_name(24), -0.35}});
  derived("under_l_2", {{ibug_name(47), 1.35}, {ibug_name(23), -0.35}});
  derived("chin_mid", {{ibug_name(8), 0.5}, {ibug_name(57), 0.5}});

  // Placed on the neutral as any face would be: the 68 from ICT's indices, derived ones snapped.
  const LandmarkSet lm = read_landmarks(dir + "/vertex_indices.json", t);
  const SurfaceLocator locator(ict);
  const auto placed = place_on_surface(ict, locator, t, lm, "ICT generic neutral");

  // Atlas layout: arc length around a vertical axis behind the face, and height; the scale is
  // the same in u and v so that the atlas keeps the face's proportions.
  const double axis_z = 0.0, radius = 10.0;
  std::vector<Vec2> xy;
  for (const auto& p : placed)
    xy.push_back({radius * std::atan2(p.position[0], p.position[2] - axis_z), p.position[1]});
  Vec2 lo{1e9, 1e9}, hi{-1e9, -1e9};
  for (const auto& p : xy)
    for (int c = 0; c < 2; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
  const double scale = 0.94 / std::max(hi[0] - lo[0], hi[1] - lo[1]);
  for (std::size_t i = 0; i < xy.size(); ++i)
    t.vertices[i].uv = {0.5 + (xy[i][0] - 0.5 * (lo[0] + hi[0])) * scale,
                        0.5 + (xy[i][1] - 0.5 * (lo[1] + hi[1])) * scale};

  const auto idx = [&](const std::string& n) { return t.vertex_index(n); };
  std::vector<int> border;
  for (int i = 0; i <= 16; ++i) border.push_back(i);
  border.push_back(idx("temple_l"));
  for (int k = 6; k >= 1; --k) {
    border.push_back(idx("hairline_" + std::to_string(k)));
    if (k == 4) border.push_back(idx("hairline_mid"));
  }
  border.push_back(idx("temple_r"));
  const std::vector<int> eye_r{36, 37, 38, 39, 40, 41}, eye_l{42, 43, 44, 45, 46, 47};
  const std::vector<int> mouth{60, 61, 62, 63, 64, 65, 66, 67};
  std::vector<int> outer_lip;
  for (int i = 48; i <= 59; ++i) outer_lip.push_back(i);
  // The midline, top to bottom, through the mouth opening.
  const std::vector<std::vector<int>> midline{
      {idx("hairline_mid"), idx("forehead_mid"), idx("glabella_mid"), 27, 28, 29, 30, 33, 51, 62},
      {66, 57, idx("chin_mid"), 8}};

  CDT cdt;
  std::vector<CDT::Vertex_handle> vh;
  for (std::size_t i = 0; i < t.vertices.size(); ++i) {
    vh.push_back(cdt.insert(K::Point_2(t.vertices[i].uv[0], t.vertices[i].uv[1])));
    vh.back()->info() = int(i);
  }
  for (const std::vector<int>* loop :
       std::vector<const std::vector<int>*>{&border, &eye_r, &eye_l, &mouth, &outer_lip})
    for (std::size_t k = 0; k < loop->size(); ++k)
      cdt.insert_constraint(vh[std::size_t((*loop)[k])],
                            vh[std::size_t((*loop)[(k + 1) % loop->size()])]);
  for (const auto& path : midline)
    for (std::size_t k = 0; k + 1 < path.size(); ++k)
      cdt.insert_constraint(vh[std::size_t(path[k])], vh[std::size_t(path[k + 1])]);
  double mid_u = 0;
  std::size_t mid_n = 0;
  for (const auto& path : midline)
    for (int i : path) mid_u += t.vertices[std::size_t(i)].uv[0], ++mid_n;
  mid_u /= double(mid_n);

  const auto poly = [&](const std::vector<int>& loop) {
    std::vector<Vec2> p;
    for (int i : loop) p.push_back(t.vertices[std::size_t(i)].uv);
    return p;
  };
  const auto border_poly = poly(border), eye_r_poly = poly(eye_r), eye_l_poly = poly(eye_l);
  const auto mouth_poly = poly(mouth), lip_poly = poly(outer_lip);
  const std::set<int> nose{27, 28, 29, 30, 31, 32, 33, 34, 35};
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    const int a = f->vertex(0)->info(), b = f->vertex(1)->info(), c = f->vertex(2)->info();
    const Vec2 centroid{(t.vertices[std::size_t(a)].uv[0] + t.vertices[std::size_t(b)].uv[0] +
                         t.vertices[std::size_t(c)].uv[0]) /
                            3,
                        (t.vertices[std::size_t(a)].uv[1] + t.vertices[std::size_t(b)].uv[1] +
                         t.vertices[std::size_t(c)].uv[1]) /
                            3};
    if (!inside(border_poly, centroid) || inside(eye_r_poly, centroid) ||
        inside(eye_l_poly, centroid) || inside(mouth_poly, centroid))
      continue;
    TemplatePatch p;
    p.vertices = {a, b, c};
    // Region from the vertices' groups, most specific first.
    const auto count = [&](auto pred) { return int(pred(a)) + int(pred(b)) + int(pred(c)); };
    const auto in = [](const std::vector<int>& s) {
      return [&s](int i) { return std::find(s.begin(), s.end(), i) != s.end(); };
    };
    const auto named = [&](const char* prefix) {
      return [&t, prefix](int i) { return t.vertices[std::size_t(i)].name.rfind(prefix, 0) == 0; };
    };
    const auto brow = [](int i) { return i >= 17 && i <= 26; };
    if (inside(lip_poly, centroid))
      p.region = "lips", p.masked = true;
    else if (count([&](int i) { return nose.count(i) > 0; }) == 3)
      p.region = "nose", p.masked = true;
    else if (count(in(eye_r)) >= 2 || count(in(eye_l)) >= 2 ||
             count([&](int i) {
               return in(eye_r)(i) || in(eye_l)(i) || named("lid")(i) || named("under")(i);
             }) == 3)
      p.region = "eye", p.masked = true;
    else if (count(named("forehead")) + count(named("hairline")) > 0)
      p.region = "forehead";
    else if (count([](int i) { return i == 21 || i == 22 || i == 27; }) >= 2)
      p.region = "glabella";
    else if (count(brow) >= 1 && count(named("cheek")) == 0 &&
             count([](int i) { return i <= 16; }) <= 1)
      p.region = "brow";
    else if (count([](int i) { return i >= 48 && i <= 59; }) >= 1 &&
             count([](int i) { return i >= 5 && i <= 11; }) == 0)
      p.region = "mouth";
    else if (count([](int i) { return (i >= 5 && i <= 11) || (i >= 55 && i <= 59); }) +
                 count(named("chin")) >=
             2)
      p.region = "chin";
    else if (count(named("temple")) > 0 ||
             count([](int i) { return i == 0 || i == 16 || i == 17 || i == 26; }) >= 2)
      p.region = "temple";
    else
      p.region = "cheek";
    // The side: ICT-FaceKit's left (+x, its _L expressions) is u above the midline's. The
    // midline is a constraint, so no patch has corners on both sides.
    const auto side = [&](int i) {
      const double d = t.vertices[std::size_t(i)].uv[0] - mid_u;
      return d > 1e-3 ? 1 : d < -1e-3 ? -1 : 0;
    };
    const int lo_side = std::min({side(a), side(b), side(c)}),
              hi_side = std::max({side(a), side(b), side(c)});
    if (lo_side < 0 && hi_side > 0)
      throw furrow::InternalError("patch " + t.vertices[std::size_t(a)].name + ", " +
                                  t.vertices[std::size_t(b)].name + ", " +
                                  t.vertices[std::size_t(c)].name + " straddles the midline");
    p.region += hi_side > 0 ? "_l" : "_r";
    // Counter-clockwise in the atlas.
    const Vec2 &A = t.vertices[std::size_t(a)].uv, &B = t.vertices[std::size_t(b)].uv,
               &C = t.vertices[std::size_t(c)].uv;
    if ((B[0] - A[0]) * (C[1] - A[1]) - (B[1] - A[1]) * (C[0] - A[0]) < 0)
      std::swap(p.vertices[1], p.vertices[2]);
    t.patches.push_back(p);
  }
  // A stable order: by region, then by the patch's vertices.
  std::stable_sort(t.patches.begin(), t.patches.end(),
                   [](const TemplatePatch& x, const TemplatePatch& y) {
                     std::array<int, 3> sx{x.vertices[0], x.vertices[1], x.vertices[2]},
                         sy{y.vertices[0], y.vertices[1], y.vertices[2]};
                     std::sort(sx.begin(), sx.end());
                     std::sort(sy.begin(), sy.end());
                     return sx < sy;
                   });
  validate(t, "generated face68");
  std::ofstream out(argv[2]);
  out << face_template_to_json(t);
  std::map<std::string, int> per_region;
  for (const auto& p : t.patches) ++per_region[p.region];
  std::cout << t.vertices.size() << " vertices, " << t.patches.size() << " patches:";
  for (const auto& [r, n] : per_region) std::cout << " " << r << " " << n;
  std::cout << "\n";
  return 0;
} catch (const furrow::Error& e) {
  std::cerr << e.what() << "\n";
  return int(e.code());
}
