// The options that say where a face is in the atlas (pipeline/face_placement.hpp): its
// landmarks (corresponded here), a correspondence of a face of its topology
// (--correspondence), or its own UVs when they are the atlas already (--atlas-uvs, e.g. the
// PREFIX.obj that furrow correspond writes).
#pragma once

#include <boost/program_options.hpp>
#include <string>

#include "furrow/pipeline/face_placement.hpp"

namespace furrow::tools {

struct AtlasSource {
  std::string landmarks, correspondence;
  bool atlas_uvs = false;
  double keep_radius = mesh::CorrespondOptions{}.keep_radius;
  // The options' prefix where a command takes several faces ("neutral-", "target-"): their
  // spellings in messages (--neutral-landmarks, --neutral-correspondence,
  // --neutral-atlas-uvs). Such commands have no --keep-radius of their own.
  std::string role;

  void add_options(boost::program_options::options_description& options);
  // The placement given; UsageError unless exactly one way is.
  pipeline::FacePlacement placement() const;
  // The face in the atlas; its warnings (a face wound inward, patches left out) to `log`.
  mesh::Correspondence load(const mesh::Mesh& face, const mesh::FaceTemplate& t,
                            const std::string& mesh_path, const pipeline::Log& log = {}) const;
};

}  // namespace furrow::tools
