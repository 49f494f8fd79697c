// Saving and reading correspondences (JSON): enough to rebuild the working mesh on the same
// face (or one of its topology) and to give every input vertex its atlas UV and patch.
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../map/input_file.hpp"
#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/mesh/correspondence.hpp"

namespace furrow::mesh {

void write_correspondence(const std::string& path, const Correspondence& c, const FaceTemplate& t,
                          const std::string& mesh_path) {
  nlohmann::ordered_json j;
  j["format"] = "furrow-correspondence";
  j["version"] = 1;
  j["template"] = t.name;
  j["mesh"] = mesh_path;
  j["input_vertices"] = c.input_vertices;
  // Per input vertex: [u, v, patch, barycentric (mean value) coordinates in the patch...], or
  // null outside the atlas.
  const auto uv = c.input_uv();
  const auto valid = c.input_in_atlas();
  const PatchLocator locator(t);
  nlohmann::ordered_json vertices = nlohmann::ordered_json::array();
  for (std::size_t v = 0; v < c.input_vertices; ++v) {
    if (!valid[v]) {
      vertices.push_back(nullptr);
      continue;
    }
    const PatchPoint p = locator.locate(uv[v]);
    nlohmann::ordered_json e = {uv[v][0], uv[v][1], p.patch};
    for (std::size_t k = 0; k < (p.patch >= 0 ? t.patches[std::size_t(p.patch)].vertices.size() : 0); ++k)
      e.push_back(p.weights[k]);
    vertices.push_back(e);
  }
  j["vertices"] = vertices;
  nlohmann::ordered_json rep;
  rep["region_triangles"] = c.report.region_triangles;
  rep["closed_holes"] = c.report.closed_holes;
  rep["faces_in_atlas"] = c.report.faces_in_atlas;
  rep["faces_dropped"] = c.report.faces_dropped;
  rep["flipped"] = c.report.flipped;
  rep["flipped_orientation"] = c.report.flipped_orientation;
  nlohmann::ordered_json patches = nlohmann::ordered_json::array();
  for (const auto& p : c.report.patches)
    patches.push_back({{"triangles", p.triangles}, {"flipped", p.flipped}, {"l2_stretch", p.l2_stretch},
                       {"max_anisotropy", p.max_anisotropy}});
  rep["patches"] = patches;
  j["report"] = rep;
  map::AtomicFile file(path);
  {
    std::ofstream out(file.temp_path());
    out << j.dump() << "\n";
    out.flush();
    if (!out) throw OutputError("mesh::write_correspondence(): writing '" + file.temp_path() + "' failed");
  }
  file.commit();
}

Correspondence read_correspondence(const std::string& path, const Mesh& face, const FaceTemplate& t) {
  map::detail::require_input_file("mesh::read_correspondence()", path);
  std::ifstream in(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError("mesh::read_correspondence(): '" + path + "' is not valid JSON: " + e.what());
  }
  const std::string what = "'" + path + "'";
  try {
    if (j.value("format", "") != "furrow-correspondence" || j.value("version", 0) != 1)
      throw InputError("mesh::read_correspondence(): " + what + " is not a furrow correspondence (version 1)");
    if (j.value("template", "") != t.name)
      throw InputError("mesh::read_correspondence(): " + what + " is for template '" + j.value("template", "") +
                       "', expected '" + t.name + "'");
    const std::size_t n = j.at("input_vertices").get<std::size_t>();
    if (face.positions.size() != n || j.at("vertices").size() != n)
      throw InputError("mesh::read_correspondence(): the mesh has " + std::to_string(face.positions.size()) +
                       " vertices, but " + what + " was made for " + std::to_string(n));
    std::vector<Vec2> uv(n, Vec2{0, 0});
    std::vector<std::uint8_t> valid(n, 0);
    for (std::size_t v = 0; v < n; ++v) {
      const auto& e = j.at("vertices").at(v);
      if (e.is_null()) continue;
      uv[v] = {e.at(0).get<double>(), e.at(1).get<double>()};
      valid[v] = 1;
    }
    return correspond_like(face, t, uv, valid, what);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("mesh::read_correspondence(): " + what + " does not follow the correspondence format: " + e.what());
  }
}

}  // namespace furrow::mesh
