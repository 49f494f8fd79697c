// How a mesh command finds a face's place in the atlas: from its landmarks (corresponded here),
// from a correspondence of a face of its topology (--correspondence), or from its own UVs when they
// are the atlas already (--atlas-uvs, e.g. the PREFIX.obj that furrow correspond writes).
#pragma once

#include <boost/program_options.hpp>
#include <string>

#include "furrow/mesh/correspondence.hpp"

namespace furrow::tools {

struct AtlasSource {
  std::string landmarks, like;
  bool atlas_uvs = false;
  double keep_radius = mesh::CorrespondOptions{}.keep_radius;
  // The options' prefix where a command takes several faces ("neutral-", "target-"): their
  // spellings in messages. Such commands have no --atlas-uvs or --keep-radius of their own.
  std::string role;

  void add_options(boost::program_options::options_description& options);
  // Throws UsageError unless exactly one source is given.
  mesh::Correspondence load(const mesh::Mesh& face, const mesh::FaceTemplate& t,
                            const std::string& mesh_path, const char* command) const;
};

}  // namespace furrow::tools
