#include "atlas_source.hpp"

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/mesh/landmarks.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

void AtlasSource::add_options(po::options_description& options) {
  options.add_options()                                                                       //
      ("landmarks,l", po::value(&landmarks), "the face's landmark file: correspond it here")  //
      ("correspondence", po::value(&like),
       "a correspondence (JSON) of a face with this face's topology")  //
      ("atlas-uvs", po::bool_switch(&atlas_uvs),
       "the mesh's own UVs are the atlas (furrow correspond's OBJ)")  //
      ("keep-radius", po::value(&keep_radius)->default_value(keep_radius, shown(keep_radius)),
       "with --landmarks: the surface kept around each landmark, in longest template edges");
}

mesh::Correspondence AtlasSource::load(const mesh::Mesh& face, const mesh::FaceTemplate& t,
                                       const std::string& mesh_path, const char* command) const {
  const int given = int(!landmarks.empty()) + int(!like.empty()) + int(atlas_uvs);
  if (given != 1)
    throw UsageError(std::string(command) + ": give exactly one of --" + role + "landmarks" +
                     (role.empty() ? ", --correspondence and --atlas-uvs"
                                   : " and --" + role + "correspondence"));
  if (!landmarks.empty()) {
    const mesh::SurfaceLocator locator(face);
    const auto set = mesh::read_landmarks(landmarks, t);
    const auto placed = mesh::place_on_surface(face, locator, t, set, "'" + landmarks + "'");
    mesh::CorrespondOptions co;
    co.keep_radius = keep_radius;
    return mesh::correspond(face, t, placed, "'" + mesh_path + "'", co);
  }
  if (!like.empty()) return mesh::read_correspondence(like, face, t);
  const auto uv = mesh::vertex_uvs_without_seams(face);
  if (uv.empty())
    throw InputError(
        std::string("furrow ") + command + ": --atlas-uvs, but '" + mesh_path +
        "' has no UVs or has UV seams; an atlas is one chart (expected furrow correspond's OBJ)");
  return mesh::correspond_by_uvs(face, t, uv, std::vector<std::uint8_t>(uv.size(), 1),
                                 "'" + mesh_path + "'");
}

}  // namespace furrow::tools
