#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "atlas_source.hpp"
#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/content_check.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/baked_maps_files.hpp"
#include "progress.hpp"
#include "results.hpp"
#include "template_option.hpp"
#include "trace_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_bake(const Args& args) {
  po::options_description options("furrow bake");
  std::string mesh_path, out_dir, template_path, displacement_path, normal_map_path,
      storage = "float";
  mesh::BakeOptions bo;
  bo.size = default_map_size;
  double feather_mm = 5.0, unit_mm = 10.0;
  bool own_uvs = false, tangent = false;
  AtlasSource source;
  options.add_options()                                                                          //
      ("mesh", po::value(&mesh_path)->required(), "the face (OBJ, PLY, OFF, GLB)")               //
      ("output,o", po::value(&out_dir)->required(), "folder for the maps (created if missing)")  //
      ("size", po::value(&bo.size)->default_value(bo.size, shown(bo.size)),
       "map width and height in texels")  //
      ("own-uvs", po::bool_switch(&own_uvs),
       "bake in the face's own UV layout instead of the atlas")  //
      ("padding", po::value(&bo.padding)->default_value(bo.padding, shown(bo.padding)),
       "texels grown outward from the surface")  //
      ("feather-mm", po::value(&feather_mm)->default_value(feather_mm, shown(feather_mm)),
       "transfer and region feathering (mm)")  //
      ("unit-mm", po::value(&unit_mm)->default_value(unit_mm, shown(unit_mm)),
       "millimetres per mesh unit (10: centimetres)")  //
      ("normal-map", po::value(&normal_map_path),
       "a normal map in the face's own UVs (object space): the atlas normals from it")  //
      ("displacement", po::value(&displacement_path),
       "a displacement map in the face's own UVs: normals from it")  //
      ("displacement-scale", po::value(&bo.displacement_scale)->default_value(0.1, shown(0.1)),
       "mesh units per unit of the displacement map's value")  //
      ("displacement-mid", po::value(&bo.displacement_mid)->default_value(0.5, shown(0.5)),
       "the map value of no displacement")                                          //
      ("tangent-map", po::bool_switch(&tangent), "also write tangent.exr (dP/du)")  //
      ("file-precision", po::value(&storage)->default_value(storage, shown(storage)),
       "EXR channels: float or half")                                                           //
      ("threads", po::value(&bo.threads)->default_value(0, shown(0)), "host threads (0: all)")  //
      ("template", po::value(&template_path), "face template JSON (default: the built-in face68)");
  source.add_options(options);
  HostTraceOptions traced;
  traced.add_to(options);
  po::positional_options_description pos;
  pos.add("mesh", 1);
  po::variables_map vm;
  if (!parse_args(
          args, options, pos, vm,
          "furrow bake MESH (--landmarks L.json | --correspondence C.json | --atlas-uvs) -o DIR "
          "[--size N]",
          "furrow bake identity000.obj --landmarks identity000.landmarks.json -o identity000.maps"))
    return 0;
  if (bo.size < 16 || bo.size > 16384)
    throw UsageError("--size " + std::to_string(bo.size) + ", expected 16..16384");
  if (bo.padding < 0 || bo.padding > 256)
    throw UsageError("--padding " + std::to_string(bo.padding) + ", expected 0..256");
  if (!(feather_mm >= 0))
    throw UsageError("--feather-mm " + number_text(feather_mm) + ": expected 0 or more");
  if (!(unit_mm > 0)) throw UsageError("--unit-mm " + number_text(unit_mm) + ": expected > 0");
  bo.space = own_uvs ? mesh::BakeSpace::own_uvs : mesh::BakeSpace::atlas;
  bo.feather = feather_mm / unit_mm;
  map::ExrWriteOptions w;
  w.precision = map::parse_precision(storage);

  const auto start = std::chrono::steady_clock::now();
  const mesh::FaceTemplate t = load_template(template_path);
  using graph::HostSpan;
  auto& rec = traced.recorder();
  const mesh::Mesh face = graph::in_span(rec, "read the face", HostSpan::Kind::work,
                                         [&] { return mesh::read_mesh(mesh_path); });
  const mesh::Correspondence c =
      graph::in_span(rec, "place in the atlas", HostSpan::Kind::work,
                     [&] { return source.load(face, t, mesh_path, stderr_log("bake")); });
  if (!normal_map_path.empty() && !displacement_path.empty())
    throw UsageError("give --normal-map or --displacement, not both");
  map::Map normal_map;
  if (!normal_map_path.empty()) {
    normal_map =
        map::read_image(normal_map_path, map::detect_format(normal_map_path) == map::FileFormat::exr
                                             ? map::Encoding::value
                                             : map::Encoding::normal);
    if (normal_map.channels() < 3)
      throw InputError("--normal-map '" + normal_map_path + "' has " +
                       std::to_string(normal_map.channels()) + " channel(s), expected 3 or 4");
    map::require_unit_normals(normal_map, normal_map_path);
    bo.normal_map = &normal_map;
  }
  map::Map displacement;
  if (!displacement_path.empty()) {
    displacement = map::read_image(displacement_path);
    map::require_height_map(displacement, displacement_path);
    bo.displacement = &displacement;
  }
  const auto baking = std::chrono::steady_clock::now();
  const mesh::BakedMaps b = graph::in_span(rec, "bake", HostSpan::Kind::work, [&] {
    return mesh::bake(c, t, bo, "'" + mesh_path + "'");
  });
  const auto baked = std::chrono::steady_clock::now();
  map::set_exr_threads(bo.threads > 0 ? bo.threads : int(std::thread::hardware_concurrency()));
  w.attributes = {{"furrow.version", FURROW_VERSION},
                  {"furrow.command", "bake"},
                  {"furrow.mesh", mesh_path},
                  {"furrow.template", t.name},
                  {"furrow.space", own_uvs ? "the face's own UVs" : "atlas"}};
  if (!displacement_path.empty()) w.attributes["furrow.displacement"] = displacement_path;
  pipeline::BakedMapsFiles files;
  files.precision = w.precision;
  files.attributes = w.attributes;
  files.tangent = tangent;
  graph::in_span(rec, "write the maps", HostSpan::Kind::work,
                 [&] { pipeline::write_baked_maps(out_dir, b, t, files); });
  const auto regions = t.regions();
  const auto now = std::chrono::steady_clock::now();
  const auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  std::fprintf(
      stderr,
      "%s: %dx%d %s maps, %zu texels on the surface (%.1f%%), %zu regions; %zu triangles "
      "flipped in the atlas; wrote %s/{normal,support,transfer,regions,position%s}.exr and "
      "normal.png in %.1f s (mesh and atlas %.1f s, bake %.1f s, files %.1f s)\n",
      mesh_path.c_str(), bo.size, bo.size, own_uvs ? "own-UV" : "atlas", b.covered,
      100.0 * double(b.covered) / (double(bo.size) * bo.size), regions.size(), c.report.flipped,
      out_dir.c_str(), tangent ? ",tangent" : "", secs(start, now), secs(start, baking),
      secs(baking, baked), secs(baked, now));
  traced.finish();
  results().path(out_dir);
  return 0;
}

}  // namespace furrow::tools
