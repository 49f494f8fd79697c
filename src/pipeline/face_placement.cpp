#include "furrow/pipeline/face_placement.hpp"

#include <filesystem>

#include "furrow/error.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/surface_point.hpp"

namespace furrow::pipeline {

PlacedLandmarks place_landmarks(const mesh::Mesh& reference,
                                const mesh::LandmarkSet& reference_landmarks,
                                const std::string& reference_what, const mesh::Mesh& face,
                                const mesh::FaceTemplate& t, const PlaceLandmarksOptions& options) {
  const mesh::SurfaceLocator reference_locator(reference), face_locator(face);
  const auto reference_points =
      mesh::place_on_surface(reference, reference_locator, t, reference_landmarks, reference_what);
  mesh::Similarity start;
  if (!options.picks.empty()) {
    std::vector<mesh::Vec3> from, to;
    for (const auto& [name, at] : options.picks) {
      const int i = t.vertex_index(name);
      if (i < 0)
        throw UsageError("pipeline::place_landmarks(): the pick names '" + name +
                         "', which template '" + t.name + "' does not have");
      from.push_back(reference_points[std::size_t(i)].position);
      to.push_back(at);
    }
    start = mesh::fit_similarity(from, to, true, "the picks");
  } else {
    start = mesh::frontmost_start(reference_points, reference_locator, face, options.scale);
  }
  PlacedLandmarks out;
  out.landmarks = mesh::transfer_landmarks(reference, reference_points, t, face, face_locator,
                                           start, options.icp, out.report);
  return out;
}

mesh::Correspondence correspond_from_landmarks(const mesh::Mesh& face, const mesh::FaceTemplate& t,
                                               const mesh::LandmarkSet& landmarks,
                                               const std::string& landmarks_what,
                                               const std::string& what,
                                               const mesh::CorrespondOptions& options) {
  const mesh::SurfaceLocator locator(face);
  const auto placed = mesh::place_on_surface(face, locator, t, landmarks, landmarks_what);
  return mesh::correspond(face, t, placed, what, options);
}

int FacePlacement::given() const {
  return int(!landmarks.empty()) + int(!correspondence.empty()) + int(atlas_uvs) +
         int(place.has_value());
}

mesh::Correspondence place_in_atlas(const mesh::Mesh& face, const std::string& mesh_path,
                                    const mesh::FaceTemplate& t, const FacePlacement& placement,
                                    const PlacementOutputs& outputs, const Log& log) {
  if (placement.given() != 1)
    throw InternalError("pipeline::place_in_atlas(): " + std::to_string(placement.given()) +
                        " ways to place '" + mesh_path + "' given, expected exactly one");
  const std::string what = "'" + mesh_path + "'";
  if (!placement.correspondence.empty())
    return mesh::read_correspondence(placement.correspondence, face, t);
  if (placement.atlas_uvs) {
    const auto uv = mesh::vertex_uvs_without_seams(face);
    if (uv.empty())
      throw InputError("pipeline::place_in_atlas(): " + what +
                       " has no UVs or has UV seams; an atlas is one chart (expected furrow "
                       "correspond's OBJ)");
    return mesh::correspond_by_uvs(face, t, uv, std::vector<std::uint8_t>(uv.size(), 1), what);
  }
  const auto file = [&](const std::string& suffix) {
    return (std::filesystem::path(outputs.folder) / (outputs.stem + suffix)).string();
  };
  mesh::LandmarkSet landmarks;
  std::string landmarks_what;
  if (placement.place) {
    const auto& p = *placement.place;
    const mesh::Mesh reference = mesh::read_mesh(p.reference);
    PlaceLandmarksOptions po;
    po.scale = p.scale;
    auto placed = place_landmarks(reference, mesh::read_landmarks(p.reference_landmarks, t),
                                  "'" + p.reference_landmarks + "'", face, t, po);
    placed.landmarks.mesh = mesh_path;
    landmarks = std::move(placed.landmarks);
    landmarks_what = "the landmarks placed on " + what;
    if (!outputs.folder.empty()) {
      mesh::write_landmarks(file(".landmarks.json"), landmarks, t);
      if (log)
        log("placed " + outputs.stem + "'s landmarks from " + p.reference + " (written to " +
            file(".landmarks.json") + ")");
    }
  } else {
    landmarks = mesh::read_landmarks(placement.landmarks, t);
    landmarks_what = "'" + placement.landmarks + "'";
  }
  mesh::CorrespondOptions co;
  co.keep_radius = placement.keep_radius;
  co.force = placement.force;
  co.cut_closed_openings = !placement.keep_closed_openings;
  auto c = [&] {
    if (!placement.place)
      return correspond_from_landmarks(face, t, landmarks, landmarks_what, what, co);
    // Landmarks placed by fitting a reference can fail where the faces differ too much (another
    // species, another topology of the mouth): say where the placed set is, to correct.
    try {
      return correspond_from_landmarks(face, t, landmarks, landmarks_what, what, co);
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + "; these landmarks were placed by fitting " +
                       placement.place->reference +
                       (outputs.folder.empty()
                            ? std::string(" (give a folder to have them written)")
                            : " and written to " + file(".landmarks.json")) +
                       ": correct them there (furrow landmarks, or by hand) and give them as the "
                       "face's landmarks");
    }
  }();
  if (!outputs.folder.empty()) mesh::write_correspondence(file(".atlas.json"), c, t, mesh_path);
  for (const std::string& problem : c.report.problems)
    if (log) log("warning: " + what + ": kept though broken: " + problem);
  for (const std::string& w : c.report.warnings)
    if (log) log("warning: " + what + ": " + w);
  for (std::size_t p : c.report.missing_patches)
    if (log)
      log("warning: " + what + " does not reach the template's border patch " + std::to_string(p) +
          " (" + t.patches[p].region + "): left out of the atlas");
  return c;
}

}  // namespace furrow::pipeline
