#include "atlas_source.hpp"

#include "command.hpp"
#include "furrow/error.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

void AtlasSource::add_options(po::options_description& options) {
  options.add_options()                                                                       //
      ("landmarks,l", po::value(&landmarks), "the face's landmark file: correspond it here")  //
      ("correspondence", po::value(&correspondence),
       "a correspondence (JSON) of a face with this face's topology")  //
      ("atlas-uvs", po::bool_switch(&atlas_uvs),
       "the mesh's own UVs are the atlas (furrow correspond's OBJ)")  //
      ("keep-radius", po::value(&keep_radius)->default_value(keep_radius, shown(keep_radius)),
       "with --landmarks: the surface kept around each landmark, in longest template edges");
}

pipeline::FacePlacement AtlasSource::placement() const {
  pipeline::FacePlacement p;
  p.landmarks = landmarks;
  p.correspondence = correspondence;
  p.atlas_uvs = atlas_uvs;
  p.keep_radius = keep_radius;
  if (p.given() != 1)
    throw UsageError("give exactly one of --" + role + "landmarks, --" + role +
                     "correspondence and --" + role + "atlas-uvs");
  if (!(keep_radius > 0))
    throw UsageError("--keep-radius " + shown(keep_radius) + ", expected > 0");
  return p;
}

mesh::Correspondence AtlasSource::load(const mesh::Mesh& face, const mesh::FaceTemplate& t,
                                       const std::string& mesh_path,
                                       const pipeline::Log& log) const {
  return pipeline::place_in_atlas(face, mesh_path, t, placement(), {}, log);
}

}  // namespace furrow::tools
