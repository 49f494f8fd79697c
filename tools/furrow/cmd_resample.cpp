// furrow resample: an atlas map into a face's own UV layout.
#include "atlas_source.hpp"
#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/baked_maps_files.hpp"
#include "progress.hpp"
#include "results.hpp"
#include "template_option.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_resample(const Args& args) {
  po::options_description options("furrow resample");
  std::string map_path, mesh_path, output, template_path, storage = "float";
  int size = default_map_size, padding = 4;
  AtlasSource source;
  options.add_options()                                                                        //
      ("map", po::value(&map_path)->required(), "an atlas map (EXR, PNG, JPEG)")               //
      ("mesh", po::value(&mesh_path)->required(), "the face, with its own UVs")                //
      ("output,o", po::value(&output)->required(), "the map in the face's own UVs (EXR)")      //
      ("size", po::value(&size)->default_value(size, shown(size)), "output width and height")  //
      ("padding", po::value(&padding)->default_value(padding, shown(padding)),
       "texels the UV seams are dilated by")  //
      ("file-precision", po::value(&storage)->default_value(storage, shown(storage)),
       "EXR channels: float or half")  //
      ("template", po::value(&template_path), "face template JSON (default: the built-in face68)");
  source.add_options(options);
  po::positional_options_description pos;
  pos.add("map", 1).add("mesh", 1);
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm,
                  "furrow resample ATLAS_MAP MESH (--landmarks L.json | --correspondence C.json) "
                  "-o OUT.exr",
                  "furrow resample detail.exr LeePerrySmith.obj --correspondence lps.atlas.json -o "
                  "detail_own_uv.exr"))
    return 0;
  if (size < 16 || size > 16384)
    throw UsageError("--size " + std::to_string(size) + ", expected 16..16384");
  if (padding < 0 || padding > 256)
    throw UsageError("--padding " + std::to_string(padding) + ", expected 0..256");
  if (source.atlas_uvs)
    throw UsageError(
        "--atlas-uvs leaves no own UVs to resample into; use --landmarks or "
        "--correspondence");
  const mesh::FaceTemplate t = load_template(template_path);
  const mesh::Mesh face = mesh::read_mesh(mesh_path);
  const mesh::Correspondence c = source.load(face, t, mesh_path, stderr_log("resample"));
  pipeline::require_atlas_map(map_path, "an atlas map");
  const map::Map atlas = map::read_image(map_path);
  map::ExrWriteOptions w;
  w.precision = map::parse_precision(storage);
  w.attributes = {{"furrow.version", FURROW_VERSION},
                  {"furrow.command", "resample"},
                  {"furrow.source", map_path},
                  {"furrow.mesh", mesh_path},
                  // Its layout, as bake --own-uvs records it: not taken again for an atlas map.
                  {"furrow.space", "the face's own UVs"}};
  map::write_exr(output, mesh::resample_to_own_uvs(c, atlas, size, padding, "'" + mesh_path + "'"),
                 w);
  results().path(output);
  return 0;
}

}  // namespace furrow::tools
