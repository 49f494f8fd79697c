#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/face_placement.hpp"
#include "results.hpp"
#include "template_option.hpp"
#include "trace_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_correspond(const Args& args) {
  po::options_description options("furrow correspond");
  std::string mesh_path, landmarks_path, like_path, output, template_path;
  mesh::CorrespondOptions co;
  bool force = false, keep_closed_openings = false;
  HostTraceOptions traced;
  options.add_options()                                                             //
      ("mesh", po::value(&mesh_path)->required(), "the face (OBJ, PLY, OFF, GLB)")  //
      ("landmarks,l", po::value(&landmarks_path),
       "its landmark file (furrow landmarks writes one)")  //
      ("correspondence", po::value(&like_path),
       "a correspondence of a face with this face's topology: take its atlas UVs, no tracing")  //
      ("output,o", po::value(&output)->required(),
       "output prefix: PREFIX.obj (the face region, UVs = atlas) and PREFIX.json (the "
       "correspondence)")  //
      ("template", po::value(&template_path),
       "face template JSON (default: the built-in face68)")  //
      ("keep-radius",
       po::value(&co.keep_radius)->default_value(co.keep_radius, shown(co.keep_radius)),
       "keep the surface within this multiple of a landmark's longest template edge")  //
      ("force", po::bool_switch(&force),
       "keep a result that the correspondence's own check finds broken (flipped or "
       "overstretched patches, a patch across an opening); its findings are printed as "
       "warnings")  //
      ("keep-closed-openings", po::bool_switch(&keep_closed_openings),
       "where the mesh closes its mouth (a mouth bag, a closed head's inside) and the first "
       "tracing is broken, do not trace again with what lies behind the lips cut away: the "
       "first result is refused (or kept with --force)");
  po::positional_options_description pos;
  pos.add("mesh", 1);
  traced.add_to(options);
  po::variables_map vm;
  if (!parse_args(
          args, options, pos, vm,
          "furrow correspond MESH (--landmarks L.json | --correspondence REF.json) -o PREFIX",
          "furrow correspond identity000.obj -l identity000.landmarks.json -o identity000.atlas"))
    return 0;
  if (landmarks_path.empty() == like_path.empty())
    throw UsageError("give exactly one of --landmarks and --correspondence");
  if (!(co.keep_radius > 0))
    throw UsageError("--keep-radius " + std::to_string(co.keep_radius) + ", expected > 0");
  const mesh::FaceTemplate t = load_template(template_path);
  const auto start = std::chrono::steady_clock::now();
  using graph::HostSpan;
  auto& rec = traced.recorder();
  const mesh::Mesh face = graph::in_span(rec, "read the face", HostSpan::Kind::work,
                                         [&] { return mesh::read_mesh(mesh_path); });
  pipeline::FacePlacement placement;
  placement.landmarks = landmarks_path;
  placement.correspondence = like_path;
  placement.keep_radius = co.keep_radius;
  placement.force = force;
  placement.keep_closed_openings = keep_closed_openings;
  const auto placing = std::chrono::steady_clock::now();
  const mesh::Correspondence c =
      graph::in_span(rec, "place in the atlas", HostSpan::Kind::work,
                     [&] { return pipeline::place_in_atlas(face, mesh_path, t, placement); });
  // The correspondence's own stages (CorrespondReport::stages), back to back up to its end: the
  // tracing that was kept (a closed mouth is traced twice; the first lies before them).
  {
    auto end = std::chrono::steady_clock::now();
    for (auto it = c.report.stages.rbegin(); it != c.report.stages.rend(); ++it) {
      const auto begin =
          std::max(placing, end - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                      std::chrono::duration<double>(it->second)));
      rec.record_host(it->first, begin, end, false, false);
      end = begin;
    }
  }
  graph::in_span(rec, "write the correspondence", HostSpan::Kind::work, [&] {
    mesh::write_obj(output + ".obj", c.atlas_mesh(),
                    "furrow correspond: " + mesh_path + " in the atlas of template " + t.name +
                        " (vt = atlas UV)");
    mesh::write_correspondence(output + ".json", c, t, mesh_path);
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::fprintf(
      stderr,
      "%s: %zu input vertices, %zu region triangles (%zu holes closed) -> %zu cut triangles: %zu "
      "in the "
      "atlas, %zu dropped%s\n",
      mesh_path.c_str(), c.input_vertices, c.report.region_triangles, c.report.closed_holes,
      c.mesh.triangles.size(), c.report.faces_in_atlas, c.report.faces_dropped,
      c.report.flipped_orientation ? " (winding was inward)" : "");
  for (const auto& [opening, triangles] : c.report.pockets_cut)
    std::fprintf(stderr,
                 "%s: closed in the mesh (a pocket, or the inside of a closed head behind it): "
                 "the first tracing took it in; traced again with %zu triangles behind it cut "
                 "away\n",
                 opening.c_str(), triangles);
  if (!c.report.patches.empty()) {
    double worst_l2 = 1, sum_l2 = 0, worst_aniso = 1;
    std::size_t worst_patch = 0;
    for (std::size_t p = 0; p < c.report.patches.size(); ++p) {
      const auto& r = c.report.patches[p];
      sum_l2 += r.l2_stretch;
      worst_aniso = std::max(worst_aniso, r.max_anisotropy);
      if (r.l2_stretch > worst_l2) worst_l2 = r.l2_stretch, worst_patch = p;
    }
    std::fprintf(
        stderr,
        "%zu patches: flipped triangles %zu; L2 stretch mean %.3f, worst %.3f (patch %zu, %s); "
        "worst triangle anisotropy %.1f\n",
        c.report.patches.size(), c.report.flipped, sum_l2 / double(c.report.patches.size()),
        worst_l2, worst_patch, t.patches[worst_patch].region.c_str(), worst_aniso);
  }
  for (const std::string& problem : c.report.problems)
    std::fprintf(stderr, "warning: kept with --force though broken: %s\n", problem.c_str());
  for (const std::string& w : c.report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!c.report.missing_patches.empty()) {
    std::string list;
    for (std::size_t p : c.report.missing_patches)
      list += (list.empty() ? "" : ", ") + std::to_string(p) + " (" + t.patches[p].region + ")";
    std::fprintf(stderr,
                 "warning: %zu border patch(es) of the template that the face does not reach, "
                 "left out of the atlas: %s\n",
                 c.report.missing_patches.size(), list.c_str());
  }
  std::string stages;
  for (const auto& [name, s] : c.report.stages) {
    char b[96];
    std::snprintf(b, sizeof b, "%s%s %.2f s", stages.empty() ? "" : ", ", name.c_str(), s);
    stages += b;
  }
  std::fprintf(stderr, "correspond: done in %.1f s (%s)\n", seconds, stages.c_str());
  traced.finish();
  results().path(output + ".obj");
  results().path(output + ".json");
  return 0;
}

}  // namespace furrow::tools
