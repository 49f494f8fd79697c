// How a mesh command finds a face's place in the atlas: from its landmarks (corresponded here),
// from a correspondence of a face of its topology (--like), or from its own UVs when they are
// the atlas already (--atlas-uvs, e.g. the PREFIX.obj that furrow correspond writes).
#pragma once

#include <boost/program_options.hpp>
#include <string>

#include "furrow/mesh/correspondence.hpp"

namespace furrow::tools {

struct AtlasSource {
  std::string landmarks, like;
  bool atlas_uvs = false;
  double keep_radius = mesh::CorrespondOptions{}.keep_radius;

  void add_options(boost::program_options::options_description& options);
  // Throws UsageError unless exactly one source is given.
  mesh::Correspondence load(const mesh::Mesh& face, const mesh::FaceTemplate& t,
                            const std::string& mesh_path, const char* command) const;
};

}  // namespace furrow::tools
