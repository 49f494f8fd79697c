// How well two faces of one topology, put into the atlas independently (as if their
// topologies differed), correspond: where each vertex of B lands on A against A's own vertex
// of the same index (ISSUE 5's accuracy figure).
#include <algorithm>
#include <cstdio>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/surface_point.hpp"
#include "furrow/pipeline/face_placement.hpp"
#include "template_option.hpp"

namespace furrow::tools {
namespace po = boost::program_options;
using mesh::operator-;

int cmd_correspond_error(const Args& args) {
  po::options_description options("furrow correspond-error");
  std::string mesh_a, atlas_a, mesh_b, corr_b, template_path;
  double unit_mm = 10.0;
  bool atlas_uvs_b = false;
  options.add_options()                                              //
      ("mesh-a", po::value(&mesh_a)->required(), "face A as given")  //
      ("atlas-a", po::value(&atlas_a)->required(),
       "face A in the atlas (PREFIX.obj of furrow correspond)")                           //
      ("mesh-b", po::value(&mesh_b)->required(), "face B as given (same topology as A)")  //
      ("correspondence-b", po::value(&corr_b), "face B's correspondence (PREFIX.json)")   //
      ("atlas-uvs-b", po::bool_switch(&atlas_uvs_b),
       "instead: face B's own UVs are the atlas (a shared topology or a studio's common UV "
       "layout, or the PREFIX.obj of furrow correspond)")  //
      ("template", po::value(&template_path),
       "face template JSON (default: the built-in face68)")  //
      ("unit-mm", po::value(&unit_mm)->default_value(unit_mm, shown(unit_mm)),
       "millimetres per mesh unit");
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(
          args, options, pos, vm,
          "furrow correspond-error --mesh-a A.obj --atlas-a A.atlas.obj --mesh-b B.obj "
          "(--correspondence-b B.atlas.json | --atlas-uvs-b)",
          "furrow correspond-error --mesh-a generic_neutral_mesh.obj --atlas-a neutral.atlas.obj "
          "--mesh-b identity000.obj --correspondence-b identity000.atlas.json"))
    return 0;
  if (corr_b.empty() == !atlas_uvs_b)
    throw UsageError("give exactly one of --correspondence-b and --atlas-uvs-b");
  if (!(unit_mm > 0)) throw UsageError("--unit-mm " + number_text(unit_mm) + ": expected > 0");
  const mesh::FaceTemplate t = load_template(template_path);
  const mesh::Mesh a = mesh::read_mesh(mesh_a), a_atlas = mesh::read_mesh(atlas_a),
                   b = mesh::read_mesh(mesh_b);
  if (a.positions.size() != b.positions.size())
    throw InputError("'" + mesh_a + "' has " + std::to_string(a.positions.size()) +
                     " vertices and '" + mesh_b + "' " + std::to_string(b.positions.size()) +
                     "; expected one topology (vertex i is vertex i)");
  {
    // The atlas mesh is A's face region (furrow correspond's OBJ of A): its vertices lie on A.
    // Another face's atlas (the same template, another person) would be measured as an error
    // of centimetres, with exit 0.
    const mesh::SurfaceLocator on_a(a);
    std::vector<double> off;
    const std::size_t step = std::max<std::size_t>(1, a_atlas.positions.size() / 256);
    for (std::size_t v = 0; v < a_atlas.positions.size(); v += step)
      off.push_back(
          mesh::length(on_a.closest(a_atlas.positions[v]).position - a_atlas.positions[v]));
    std::nth_element(off.begin(), off.begin() + std::ptrdiff_t(off.size() / 2), off.end());
    const double median = off.empty() ? 0.0 : off[off.size() / 2];
    if (median > mesh::mean_edge_length(a))
      throw InputError("'" + atlas_a + "' is not the atlas mesh of '" + mesh_a +
                       "': its vertices lie " + number_text(median * unit_mm) +
                       " mm (median) off that face; expected furrow correspond's OBJ of it");
  }
  const auto a_uv = mesh::vertex_uvs_without_seams(a_atlas);
  if (a_uv.empty())
    throw InputError("'" + atlas_a +
                     "' has no UVs or UV seams; expected the atlas mesh "
                     "that furrow correspond writes");
  const mesh::Correspondence ca = mesh::correspond_by_uvs(
      a_atlas, t, a_uv, std::vector<std::uint8_t>(a_uv.size(), 1), "'" + atlas_a + "'");
  pipeline::FacePlacement placement_b;
  placement_b.correspondence = corr_b;
  placement_b.atlas_uvs = atlas_uvs_b;
  const mesh::Correspondence cb = pipeline::place_in_atlas(b, mesh_b, t, placement_b);
  const mesh::AtlasLocator locator(ca);
  const auto b_uv = cb.input_uv();
  const auto b_in = cb.input_in_atlas();
  const mesh::PatchLocator patches(t);
  std::vector<double> all, unmasked;
  std::size_t missed = 0;
  for (std::size_t v = 0; v < b.positions.size(); ++v) {
    if (!b_in[v]) continue;
    std::uint32_t tri;
    std::array<double, 3> bary;
    if (!locator.locate(b_uv[v], tri, bary, 1e-4)) {
      ++missed;
      continue;
    }
    const double e = mesh::length(locator.position(tri, bary) - a.positions[v]) * unit_mm;
    all.push_back(e);
    const mesh::PatchPoint p = patches.locate(b_uv[v]);
    if (p.patch >= 0 && !t.patches[std::size_t(p.patch)].masked) unmasked.push_back(e);
  }
  const auto report = [](const char* what, std::vector<double> e) {
    if (e.empty()) return;
    std::sort(e.begin(), e.end());
    double sum = 0;
    for (double x : e) sum += x;
    std::printf(
        "%-34s %7zu vertices: mean %.2f mm, median %.2f mm, 95th percentile %.2f mm, max %.2f mm\n",
        what, e.size(), sum / double(e.size()), e[e.size() / 2],
        e[std::min(e.size() - 1, e.size() * 95 / 100)], e.back());
  };
  report("face region (all patches)", all);
  report("wrinkle region (unmasked patches)", unmasked);
  if (missed) std::printf("%zu vertices of B land outside A's atlas\n", missed);
  return 0;
}

}  // namespace furrow::tools
