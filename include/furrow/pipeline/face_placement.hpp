// A face's place in the template's atlas, however it is given: its landmarks (corresponded
// here), a correspondence of a face of its topology, its own UVs when they are the atlas, or
// landmarks placed here from a reference face by ICP. The one implementation under `furrow
// landmarks`, `correspond`, `bake`, `resample`, `transfer`, `animate` and `run`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "furrow/mesh/align.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/pipeline/callbacks.hpp"

namespace furrow::pipeline {

struct PlaceLandmarksOptions {
  // Template vertex name -> a point on the face: three or more start the alignment there;
  // otherwise the frontmost points of the two faces are put together at `scale`.
  std::vector<std::pair<std::string, mesh::Vec3>> picks;
  double scale = 1.0;  // the face's units per reference unit, for the default start
  mesh::IcpOptions icp;
};

struct PlacedLandmarks {
  mesh::LandmarkSet landmarks;  // on the face, for the user to check and correct
  mesh::LandmarkTransferReport report;
};

// The reference's landmarks carried onto `face` by aligning the reference to it (ICP).
PlacedLandmarks place_landmarks(const mesh::Mesh& reference,
                                const mesh::LandmarkSet& reference_landmarks,
                                const std::string& reference_what, const mesh::Mesh& face,
                                const mesh::FaceTemplate& t,
                                const PlaceLandmarksOptions& options = {});

// The face cut along the template from its landmarks (the traced patches, CGAL
// parameterization). `landmarks_what` names the landmarks, `what` the face in errors.
mesh::Correspondence correspond_from_landmarks(const mesh::Mesh& face, const mesh::FaceTemplate& t,
                                               const mesh::LandmarkSet& landmarks,
                                               const std::string& landmarks_what,
                                               const std::string& what,
                                               const mesh::CorrespondOptions& options = {});

struct FacePlacement {
  std::string landmarks;       // a landmark file
  std::string correspondence;  // a correspondence of a face of this topology (JSON)
  bool atlas_uvs = false;      // the mesh's own UVs are the atlas (furrow correspond's OBJ)
  struct FromReference {
    std::string reference, reference_landmarks;
    double scale = 1.0;
  };
  std::optional<FromReference> place;  // landmarks placed from a reference face by ICP
  double keep_radius = mesh::CorrespondOptions{}.keep_radius;
  bool force = false;  // keep a correspondence from landmarks that its check finds broken
  // Never trace again with a closed mouth's or eye's inside cut away
  // (mesh::CorrespondOptions::cut_closed_openings).
  bool keep_closed_openings = false;

  // How many of the four ways are given; exactly one is expected.
  int given() const;
};

// Where a placement's derived files go: with `folder` set, landmarks placed here are written
// to folder/stem.landmarks.json and a correspondence made from landmarks to
// folder/stem.atlas.json, for the user to check and reuse.
struct PlacementOutputs {
  std::string folder, stem;
};

// The face in the atlas. The caller checks that exactly one way is given (its message names
// its own options or job keys); InternalError otherwise. Errors in the files are InputErrors
// naming them.
mesh::Correspondence place_in_atlas(const mesh::Mesh& face, const std::string& mesh_path,
                                    const mesh::FaceTemplate& t, const FacePlacement& placement,
                                    const PlacementOutputs& outputs = {}, const Log& log = {});

}  // namespace furrow::pipeline
