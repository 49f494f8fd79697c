#include "furrow/pipeline/face_placement.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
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
  const auto place_from = [&](const mesh::Similarity& from) {
    PlacedLandmarks out;
    out.landmarks = mesh::transfer_landmarks(reference, reference_points, t, face, face_locator,
                                             from, options.icp, out.report);
    return out;
  };
  const auto relative_rms = [](const PlacedLandmarks& p) {
    return p.report.face_size > 0 ? p.report.relative_rms() : 1.0;  // unknown: no good fit
  };
  PlacedLandmarks out = place_from(start);
  // A poor fit from the frontmost points at the given scale is most often a face in other units
  // (three.js's glTF of the Lee Perry-Smith scan is a fifth of its OBJ: 15% against 3.6%): ICP
  // from that scale stops in a wrong minimum. Started again at the two faces' size ratio, the
  // better fit is kept.
  if (options.picks.empty() && relative_rms(out) > 0.05) {
    using mesh::operator+, mesh::operator-, mesh::operator*;
    // The mean distance from the centre of the vertices the triangles use (not stray ones).
    const auto spread = [](const mesh::Mesh& m) {
      std::vector<std::uint8_t> used(m.positions.size(), 0);
      for (const auto& t : m.triangles)
        for (std::uint32_t v : t) used[v] = 1;
      mesh::Vec3 c{0, 0, 0};
      double n = 0, sum = 0;
      for (std::size_t v = 0; v < used.size(); ++v)
        if (used[v]) c = c + m.positions[v], n += 1;
      if (n == 0) return 0.0;
      c = (1.0 / n) * c;
      for (std::size_t v = 0; v < used.size(); ++v)
        if (used[v]) sum += mesh::length(m.positions[v] - c);
      return sum / n;
    };
    const double ratio = spread(face) / std::max(1e-300, spread(reference));
    if (std::isfinite(ratio) && ratio > 0 &&
        std::abs(std::log(ratio / options.scale)) > std::log(1.25)) {
      PlacedLandmarks again =
          place_from(mesh::frontmost_start(reference_points, reference_locator, face, ratio));
      if (relative_rms(again) < relative_rms(out)) out = std::move(again);
    }
  }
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
  // How far to trust landmarks placed by fitting: the fit's rms against the face's size (as
  // furrow landmarks says it). Two people's faces fit to a few percent (ICT-FaceKit's generic
  // face onto the Lee Perry-Smith scan: 3.6%); above k_poor_fit the reference likely is not in
  // the face's units or orientation (the same scan as three.js's glTF, a fifth of the size:
  // 15%).
  constexpr double k_poor_fit = 0.08;
  double poor_fit = 0;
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
    const auto& report = placed.report;
    const double relative = report.relative_rms();
    if (relative > k_poor_fit) poor_fit = relative;
    char fit[160];
    std::snprintf(fit, sizeof fit, "fit rms %.1f%% of the face's size, scale %.4g", 100 * relative,
                  report.icp.transform.scale);
    if (!outputs.folder.empty()) {
      mesh::write_landmarks(file(".landmarks.json"), landmarks, t);
      if (log)
        log("placed " + outputs.stem + "'s landmarks from " + p.reference + " (" + fit +
            "; written to " + file(".landmarks.json") + ")");
    }
    if (poor_fit > 0 && log)
      log("warning: " + what + ": the fit of " + p.reference +
          " is poor (rms above 8% of the face's size): the reference may not be in this face's "
          "units (place_landmarks.scale) or orientation, or not look like it; check the placed "
          "landmarks");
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
      throw InputError(
          std::string(e.what()) + "; these landmarks were placed by fitting " +
          placement.place->reference +
          (outputs.folder.empty() ? std::string(" (give a folder to have them written)")
                                  : " and written to " + file(".landmarks.json")) +
          ": correct them there (furrow landmarks, or by hand) and give them as the "
          "face's landmarks" +
          (poor_fit > 0 ? std::string("; the fit was poor (rms ") +
                              std::to_string(int(std::lround(100 * poor_fit))) +
                              "% of the face's size): the reference may not be in this "
                              "face's units (place_landmarks.scale) or orientation"
                        : std::string()));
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
