#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/mesh/align.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/face_placement.hpp"
#include "named_args.hpp"
#include "results.hpp"
#include "template_option.hpp"

namespace furrow::tools {
namespace po = boost::program_options;
// The vector operators live with Vec3 (std::array), where argument lookup does not look.
using mesh::operator+;
using mesh::operator-;
using mesh::operator*;

namespace {

// NAME=VERTEX or NAME=X,Y,Z: a template vertex picked on the new face.
std::pair<std::string, mesh::Vec3> parse_pick(const std::string& text, const mesh::Mesh& face) {
  const auto [name, value] = parse_named(text, "--pick");
  const auto xs = parse_numbers<double>(value, "--pick " + name);
  if (xs.size() == 1) {
    if (xs[0] < 0 || xs[0] >= double(face.positions.size()) || xs[0] != std::floor(xs[0]))
      throw UsageError("--pick \"" + text + "\": vertex " + value + " is not in 0.." +
                       std::to_string(face.positions.size() - 1));
    return {name, face.positions[std::size_t(xs[0])]};
  }
  if (xs.size() == 3) return {name, {xs[0], xs[1], xs[2]}};
  throw UsageError("--pick \"" + text + "\" is not NAME=VERTEX or NAME=X,Y,Z");
}

}  // namespace

int cmd_landmarks(const Args& args) {
  po::options_description options("furrow landmarks");
  std::string mesh_path, reference_path, reference_landmarks_path, output, template_path,
      truth_path;
  std::vector<std::string> picks;
  double scale = 1.0, unit_mm = 10.0;
  mesh::IcpOptions icp;
  options.add_options()  //
      ("mesh", po::value(&mesh_path)->required(),
       "the face to place landmarks on (OBJ, PLY, OFF, GLB)")  //
      ("reference,r", po::value(&reference_path)->required(),
       "a face that has landmarks (e.g. ICT-FaceKit's generic neutral)")  //
      ("reference-landmarks", po::value(&reference_landmarks_path)->required(),
       "its landmark file (ICT-FaceKit's vertex_indices.json is one)")  //
      ("output,o", po::value(&output)->required(),
       "landmark file to write (JSON), for the user to correct")  //
      ("template", po::value(&template_path),
       "face template JSON (default: the built-in face68)")  //
      ("pick,p", po::value(&picks)->composing(),
       "NAME=VERTEX or NAME=X,Y,Z: a template vertex on this face; 3 or more start the alignment "
       "from "
       "them instead of the default (same orientation, frontmost points together)")  //
      ("scale", po::value(&scale)->default_value(scale, shown(scale)),
       "this face's units per reference unit, for the default start")  //
      ("iterations",
       po::value(&icp.iterations)->default_value(icp.iterations, shown(icp.iterations)),
       "ICP iterations at most")        //
      ("rigid", "ICP without scaling")  //
      ("truth", po::value(&truth_path),
       "landmarks known on this face: print the placement error")  //
      ("unit-mm", po::value(&unit_mm)->default_value(unit_mm, shown(unit_mm)),
       "millimetres per mesh unit, for the report");
  po::positional_options_description pos;
  pos.add("mesh", 1);
  po::variables_map vm;
  if (!parse_args(
          args, options, pos, vm,
          "furrow landmarks MESH -r REFERENCE --reference-landmarks L.json -o OUT.json [--pick "
          "NAME=V...]",
          "furrow landmarks identity000.obj -r generic_neutral_mesh.obj --reference-landmarks "
          "vertex_indices.json -o identity000.landmarks.json --truth vertex_indices.json"))
    return 0;
  if (!(scale > 0)) throw UsageError("--scale " + std::to_string(scale) + ", expected > 0");
  if (icp.iterations < 0) throw UsageError("--iterations must be >= 0");
  if (!(unit_mm > 0)) throw UsageError("--unit-mm " + number_text(unit_mm) + ": expected > 0");
  icp.with_scale = !vm.count("rigid");
  const auto start_time = std::chrono::steady_clock::now();
  const mesh::FaceTemplate t = load_template(template_path);
  const mesh::Mesh reference = mesh::read_mesh(reference_path);
  const mesh::Mesh face = mesh::read_mesh(mesh_path);
  pipeline::PlaceLandmarksOptions po;
  po.scale = scale;
  po.icp = icp;
  for (const auto& p : picks) po.picks.push_back(parse_pick(p, face));
  // Read before the output is written: an output over it is then refused (inputs are never
  // modified, furrow/input_files.hpp).
  std::optional<mesh::LandmarkSet> truth_set;
  if (!truth_path.empty()) truth_set = mesh::read_landmarks(truth_path, t);
  auto placed_landmarks =
      pipeline::place_landmarks(reference, mesh::read_landmarks(reference_landmarks_path, t),
                                "'" + reference_landmarks_path + "'", face, t, po);
  const auto& report = placed_landmarks.report;
  mesh::LandmarkSet& placed = placed_landmarks.landmarks;
  // A placement of no size (every pick on one point) or that kept no pair puts every landmark
  // on one spot: refused, not written with a clean report.
  if (!(report.icp.transform.scale > 1e-9) || (icp.iterations > 0 && report.icp.pairs == 0))
    throw InputError("the placement of the reference onto '" + mesh_path +
                     "' is degenerate (scale " + number_text(report.icp.transform.scale) + ", " +
                     std::to_string(report.icp.pairs) +
                     " pairs kept): expected picks at distinct points of the face, and reference "
                     "landmarks '" +
                     reference_landmarks_path + "' of the reference mesh '" + reference_path + "'");
  placed.mesh = mesh_path;
  mesh::write_landmarks(output, placed, t);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  std::fprintf(
      stderr,
      "%s: ICP over %zu reference points, %d iterations, scale %.4f, rms %.3f mm (%zu pairs "
      "kept)\n",
      mesh_path.c_str(), report.samples, report.icp.iterations, report.icp.transform.scale,
      report.icp.rms * unit_mm, report.icp.pairs);
  // How far to trust the placement: the fit against the face's size, and the points moved
  // onto an opening's edge afterwards.
  const double relative = report.relative_rms();
  std::string moved;
  for (std::size_t k = 0; k < report.snapped.size() && k < 4; ++k) {
    char b[96];
    std::snprintf(b, sizeof b, "%s%s %.2f mm", k ? ", " : "",
                  t.vertices[report.snapped[k].first].name.c_str(),
                  report.snapped[k].second * unit_mm);
    moved += b;
  }
  std::fprintf(stderr,
               "confidence: rms %.1f%% of the face's size; %zu lip and lid point(s) moved onto "
               "the opening's edge%s%s%s\n",
               100 * relative, report.snapped.size(),
               moved.empty() ? "" : " (farthest: ", moved.c_str(), moved.empty() ? "" : ")");
  if (relative > 0.02)
    std::fprintf(stderr,
                 "warning: the fit is poor (rms above 2%% of the face's size): the reference may "
                 "not look like this face or not be in its units (--scale); check the landmarks "
                 "in a viewer and pick a few by hand (--pick NAME=X,Y,Z) where they are off\n");
  if (truth_set) {
    double sum = 0, worst = 0;
    std::size_t n = 0;
    std::string worst_name;
    for (std::size_t i = 0; i < t.vertices.size(); ++i) {
      const auto& l = truth_set->points[i];
      if (!l.given) continue;
      if (l.vertex >= 0 && std::size_t(l.vertex) >= face.positions.size())
        throw InputError("--truth '" + truth_path + "' names vertex " + std::to_string(l.vertex) +
                         ", but the mesh has " + std::to_string(face.positions.size()));
      const mesh::Vec3 truth = l.vertex >= 0 ? face.positions[std::size_t(l.vertex)] : l.point;
      const double e = mesh::length(placed.points[i].point - truth) * unit_mm;
      sum += e;
      ++n;
      if (e > worst) worst = e, worst_name = t.vertices[i].name;
    }
    if (n)
      std::fprintf(stderr, "placement error over %zu landmarks: mean %.2f mm, max %.2f mm (%s)\n",
                   n, sum / double(n), worst, worst_name.c_str());
  }
  std::fprintf(stderr, "landmarks: done in %.1f s\n", seconds);
  results().path(output);
  return 0;
}

}  // namespace furrow::tools
