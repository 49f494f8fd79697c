// Saving and reading correspondences (JSON): enough to rebuild the working mesh on the same
// face (or one of its topology) and to give every input vertex its atlas UV and patch.
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../json_whole_number.hpp"
#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/input_file.hpp"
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
  if (!c.input_topology.empty()) j["input_topology"] = c.input_topology;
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
    for (std::size_t k = 0;
         k < (p.patch >= 0 ? t.patches[std::size_t(p.patch)].vertices.size() : 0); ++k)
      e.push_back(p.weights[k]);
    vertices.push_back(e);
  }
  j["vertices"] = vertices;
  // The working mesh, enough to rebuild it on a face of this topology.
  nlohmann::ordered_json w;
  std::vector<std::uint32_t> tris;
  for (const Tri& tri : c.mesh.triangles) tris.insert(tris.end(), tri.begin(), tri.end());
  w["triangles"] = tris;
  nlohmann::ordered_json weights = nlohmann::ordered_json::array();
  for (const auto& vw : c.vertex_weights) {
    nlohmann::ordered_json e = nlohmann::ordered_json::array();
    for (const auto& [v, x] : vw) e.push_back(v), e.push_back(x);
    weights.push_back(e);
  }
  w["weights"] = weights;
  std::vector<double> atlas;
  for (std::size_t v = 0; v < c.atlas_uv.size(); ++v) {
    atlas.push_back(c.in_atlas[v] ? c.atlas_uv[v][0] : -1.0);
    atlas.push_back(c.in_atlas[v] ? c.atlas_uv[v][1] : -1.0);
  }
  w["atlas_uv"] = atlas;
  w["triangle_patch"] = c.triangle_patch;
  w["input_triangle"] = c.input_triangle;
  w["landmark_vertices"] = c.landmark_vertex;
  if (c.mesh.has_uvs()) {
    std::vector<double> own;
    for (const Tri& corners : c.mesh.triangle_uvs)
      for (auto k : corners) own.push_back(c.mesh.uvs[k][0]), own.push_back(c.mesh.uvs[k][1]);
    w["own_uv"] = own;
  }
  j["working"] = w;
  nlohmann::ordered_json rep;
  rep["region_triangles"] = c.report.region_triangles;
  rep["closed_holes"] = c.report.closed_holes;
  rep["faces_in_atlas"] = c.report.faces_in_atlas;
  rep["faces_dropped"] = c.report.faces_dropped;
  rep["flipped"] = c.report.flipped;
  rep["flipped_orientation"] = c.report.flipped_orientation;
  if (!c.report.pockets_cut.empty()) {
    nlohmann::ordered_json pockets = nlohmann::ordered_json::array();
    for (const auto& [opening, triangles] : c.report.pockets_cut)
      pockets.push_back({{"opening", opening}, {"triangles", triangles}});
    rep["pockets_cut"] = pockets;
  }
  nlohmann::ordered_json patches = nlohmann::ordered_json::array();
  for (const auto& p : c.report.patches)
    patches.push_back({{"triangles", p.triangles},
                       {"flipped", p.flipped},
                       {"l2_stretch", p.l2_stretch},
                       {"max_anisotropy", p.max_anisotropy}});
  rep["patches"] = patches;
  j["report"] = rep;
  map::AtomicFile file(path);
  {
    std::ofstream out(file.temp_path());
    out << j.dump() << "\n";
    out.flush();
    if (!out)
      throw OutputError("mesh::write_correspondence(): writing '" + file.temp_path() + "' failed");
  }
  file.commit();
}

Correspondence read_correspondence(const std::string& path, const Mesh& face,
                                   const FaceTemplate& t) {
  map::require_input_file("mesh::read_correspondence()", path);
  std::ifstream in(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("mesh::read_correspondence(): '" + path + "' is not valid JSON: " + e.what());
  }
  const std::string what = "'" + path + "'";
  try {
    if (j.value("format", "") != "furrow-correspondence" ||
        furrow::detail::whole_number_or<int>(j, "version", 0) != 1)
      throw InputError("mesh::read_correspondence(): " + what +
                       " is not a furrow correspondence (version 1)");
    if (j.value("template", "") != t.name)
      throw InputError("mesh::read_correspondence(): " + what + " is for template '" +
                       j.value("template", "") + "', expected '" + t.name + "'");
    const std::size_t n = furrow::detail::whole_number<std::size_t>(j.at("input_vertices"));
    if (face.positions.size() != n || j.at("vertices").size() != n)
      throw InputError("mesh::read_correspondence(): the mesh has " +
                       std::to_string(face.positions.size()) + " vertices, but " + what +
                       " was made for " + std::to_string(n));
    // The same vertex count is not the same topology: the file records its face's triangles.
    if (j.contains("input_topology")) {
      if (!j["input_topology"].is_string())
        throw InputError("mesh::read_correspondence(): " + what + ": input_topology is " +
                         j["input_topology"].dump() + ", expected a SHA-256 string");
      if (j["input_topology"].get<std::string>() != topology_hash(face))
        throw InputError("mesh::read_correspondence(): " + what + " was made for a face of " +
                         std::to_string(n) +
                         " vertices with other triangles, or its vertices in another order, "
                         "than the mesh given; expected that face's topology, or a "
                         "correspondence of this mesh (furrow correspond)");
    }
    Correspondence ref;
    ref.input_vertices = n;
    ref.input_topology = j.value("input_topology", std::string());
    const auto& w = j.at("working");
    const auto tris = furrow::detail::whole_numbers<std::uint32_t>(w.at("triangles"));
    const auto& weights = w.at("weights");
    const auto atlas = w.at("atlas_uv").get<std::vector<double>>();
    const std::size_t nv = weights.size();
    if (tris.size() % 3 || atlas.size() != 2 * nv)
      throw InputError("mesh::read_correspondence(): " + what +
                       ": the working mesh's arrays disagree in length");
    for (std::size_t k = 0; k < tris.size(); k += 3) {
      if (tris[k] >= nv || tris[k + 1] >= nv || tris[k + 2] >= nv)
        throw InputError("mesh::read_correspondence(): " + what + ": working triangle " +
                         std::to_string(k / 3) + " uses a vertex past " + std::to_string(nv));
      ref.mesh.triangles.push_back({tris[k], tris[k + 1], tris[k + 2]});
    }
    ref.mesh.positions.resize(nv);
    ref.vertex_normal.resize(nv);
    ref.vertex_weights.resize(nv);
    ref.input_vertex.assign(nv, -1);
    ref.atlas_uv.resize(nv);
    ref.in_atlas.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) {
      const auto& e = weights.at(v);
      for (std::size_t k = 0; k + 1 < e.size(); k += 2) {
        const auto iv = furrow::detail::whole_number<std::uint32_t>(e.at(k));
        if (iv >= n)
          throw InputError("mesh::read_correspondence(): " + what + ": working vertex " +
                           std::to_string(v) + " is made of input vertex " + std::to_string(iv) +
                           ", past " + std::to_string(n));
        ref.vertex_weights[v].push_back({iv, e.at(k + 1).get<double>()});
      }
      if (ref.vertex_weights[v].size() == 1 && ref.vertex_weights[v][0].second == 1.0)
        ref.input_vertex[v] = ref.vertex_weights[v][0].first;
      ref.atlas_uv[v] = {atlas[2 * v], atlas[2 * v + 1]};
      ref.in_atlas[v] = atlas[2 * v] >= 0;
    }
    ref.triangle_patch = furrow::detail::whole_numbers<int>(w.at("triangle_patch"));
    ref.input_triangle = furrow::detail::whole_numbers<std::int64_t>(w.at("input_triangle"));
    ref.landmark_vertex = furrow::detail::whole_numbers<std::int64_t>(w.at("landmark_vertices"));
    if (ref.triangle_patch.size() != ref.mesh.triangles.size() ||
        ref.input_triangle.size() != ref.mesh.triangles.size())
      throw InputError("mesh::read_correspondence(): " + what +
                       ": the working mesh's arrays disagree in length");
    for (int p : ref.triangle_patch)
      if (p >= int(t.patches.size()))
        throw InputError("mesh::read_correspondence(): " + what + " names patch " +
                         std::to_string(p) + ", but template '" + t.name + "' has " +
                         std::to_string(t.patches.size()));
    if (w.contains("own_uv")) {
      const auto own = w.at("own_uv").get<std::vector<double>>();
      if (own.size() != 6 * ref.mesh.triangles.size())
        throw InputError("mesh::read_correspondence(): " + what +
                         ": own UVs for the wrong number of corners");
      for (std::size_t k = 0; k < own.size(); k += 2) ref.mesh.uvs.push_back({own[k], own[k + 1]});
      for (std::uint32_t k = 0; k < ref.mesh.triangles.size(); ++k)
        ref.mesh.triangle_uvs.push_back({3 * k, 3 * k + 1, 3 * k + 2});
    }
    const auto& rep = j.at("report");
    ref.report.region_triangles =
        furrow::detail::whole_number<std::size_t>(rep.at("region_triangles"));
    ref.report.closed_holes = furrow::detail::whole_number<std::size_t>(rep.at("closed_holes"));
    ref.report.faces_in_atlas = furrow::detail::whole_number<std::size_t>(rep.at("faces_in_atlas"));
    ref.report.faces_dropped = furrow::detail::whole_number<std::size_t>(rep.at("faces_dropped"));
    ref.report.flipped_orientation = rep.at("flipped_orientation").get<bool>();
    if (rep.contains("pockets_cut"))
      for (const auto& p : rep.at("pockets_cut"))
        ref.report.pockets_cut.push_back(
            {p.at("opening").get<std::string>(),
             furrow::detail::whole_number<std::size_t>(p.at("triangles"))});
    ref.report.patches.resize(t.patches.size());
    return correspond_like(face, ref, what);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("mesh::read_correspondence(): " + what +
                     " does not follow the correspondence format: " + e.what());
  }
}

}  // namespace furrow::mesh
