#include "furrow/mesh/landmarks.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>

#include "../json_known_keys.hpp"
#include "../json_whole_number.hpp"
#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/input_file.hpp"

namespace furrow::mesh {

namespace {

Landmark landmark_from_json(const nlohmann::json& j, const std::string& what,
                            const std::string& name) {
  Landmark l;
  l.given = true;
  if (j.is_number_integer()) {
    l.vertex = furrow::detail::whole_number<std::int64_t>(j);
  } else if (j.is_array() && j.size() == 3) {
    l.point = {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
  } else if (j.is_object() && j.contains("vertex")) {
    l.vertex = furrow::detail::whole_number<std::int64_t>(j.at("vertex"));
  } else if (j.is_object() && j.contains("point") && j.at("point").size() == 3) {
    const auto& p = j.at("point");
    l.point = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
  } else {
    throw InputError("mesh::parse_landmarks(): " + what + ": landmark '" + name +
                     "' is neither {\"vertex\": i} nor {\"point\": [x, y, z]}");
  }
  // A vertex given (bare or as {"vertex": i}) is an index: -1 too is refused (it read as "no
  // vertex", a point at the origin).
  if ((j.is_number_integer() || (j.is_object() && j.contains("vertex"))) && l.vertex < 0)
    throw InputError("mesh::parse_landmarks(): " + what + ": landmark '" + name + "' has vertex " +
                     std::to_string(l.vertex) + ", expected >= 0");
  return l;
}

}  // namespace

LandmarkSet parse_landmarks(const std::string& text, const FaceTemplate& t,
                            const std::string& what) {
  nlohmann::json j;
  try {
    j = furrow::detail::parse_json_keys_once(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("mesh::parse_landmarks(): " + what + " is not valid JSON: " + e.what());
  }
  LandmarkSet set;
  set.template_name = t.name;
  set.points.resize(t.vertices.size());
  try {
    std::vector<nlohmann::json> ibug;
    if (j.contains("idx_to_landmark_verts")) {  // ICT-FaceKit's vertex_indices.json
      for (const auto& v : j.at("idx_to_landmark_verts")) ibug.push_back(v);
    } else if (j.contains("ibug68")) {
      for (const auto& v : j.at("ibug68")) ibug.push_back(v);
    } else {
      if (j.value("format", "") != "furrow-landmarks")
        throw InputError(
            "mesh::parse_landmarks(): " + what +
            " is not a landmark file (expected format \"furrow-landmarks\", an \"ibug68\" "
            "list or ICT-FaceKit's idx_to_landmark_verts)");
      set.mesh = j.value("mesh", "");
      const std::string tn = j.value("template", "");
      if (!tn.empty() && !t.name.empty() && tn != t.name)
        throw InputError("mesh::parse_landmarks(): " + what + " is for template '" + tn +
                         "', expected '" + t.name + "'");
      for (const auto& [name, v] : j.at("landmarks").items()) {
        const int i = t.vertex_index(name);
        if (i < 0)
          throw InputError("mesh::parse_landmarks(): " + what + " names '" + name +
                           "', which template '" + t.name + "' does not have");
        set.points[std::size_t(i)] = landmark_from_json(v, what, name);
      }
      return set;
    }
    if (ibug.size() != 68)
      throw InputError("mesh::parse_landmarks(): " + what + " lists " +
                       std::to_string(ibug.size()) + " iBUG points, expected 68");
    for (std::size_t i = 0; i < t.vertices.size(); ++i)
      if (t.vertices[i].ibug68 >= 0)
        set.points[i] =
            landmark_from_json(ibug[std::size_t(t.vertices[i].ibug68)], what, t.vertices[i].name);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("mesh::parse_landmarks(): " + what +
                     " does not follow the landmark format: " + e.what());
  }
  return set;
}

LandmarkSet read_landmarks(const std::string& path, const FaceTemplate& t) {
  map::require_input_file("mesh::read_landmarks()", path);
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_landmarks(ss.str(), t, "'" + path + "'");
}

void write_landmarks(const std::string& path, const LandmarkSet& set, const FaceTemplate& t) {
  nlohmann::ordered_json j;
  j["format"] = "furrow-landmarks";
  j["version"] = 1;
  j["template"] = t.name;
  j["mesh"] = set.mesh;
  nlohmann::ordered_json l = nlohmann::ordered_json::object();
  for (std::size_t i = 0; i < t.vertices.size() && i < set.points.size(); ++i) {
    const Landmark& p = set.points[i];
    if (!p.given) continue;
    if (p.vertex >= 0)
      l[t.vertices[i].name] = {{"vertex", p.vertex}};
    else
      l[t.vertices[i].name] = {{"point", {p.point[0], p.point[1], p.point[2]}}};
  }
  j["landmarks"] = l;
  map::AtomicFile file(path);
  {
    std::ofstream out(file.temp_path());
    out << j.dump(1) << "\n";
    out.flush();
    if (!out)
      throw OutputError("mesh::write_landmarks(): writing '" + file.temp_path() + "' failed");
  }
  file.commit();
}

Vec3 face_forward(const std::vector<SurfacePoint>& points, const SurfaceLocator& locator) {
  Vec3 mean_normal{0, 0, 0};
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    centre += Eigen::Vector3d(p.position[0], p.position[1], p.position[2]);
    mean_normal = mean_normal + locator.triangle_normal(p.triangle);
  }
  if (points.size() < 3) return normalized(mean_normal);
  centre /= double(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = Eigen::Vector3d(p.position[0], p.position[1], p.position[2]) - centre;
    cov += d * d.transpose();
  }
  const Eigen::Vector3d f =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
  const Vec3 forward{f.x(), f.y(), f.z()};  // the smallest eigenvalue's vector
  return dot(forward, mean_normal) < 0 ? -1.0 * forward : forward;
}

SurfacePoint vertex_point(const Mesh& mesh, std::uint32_t v) {
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c)
      if (mesh.triangles[t][c] == v) {
        SurfacePoint s;
        s.triangle = t;
        s.bary = {0, 0, 0};
        s.bary[std::size_t(c)] = 1;
        s.position = mesh.positions[v];
        return s;
      }
  SurfacePoint s;
  s.position = mesh.positions[v];
  return s;
}

std::vector<SurfacePoint> place_on_surface(const Mesh& mesh, const SurfaceLocator& locator,
                                           const FaceTemplate& t, const LandmarkSet& set,
                                           const std::string& what) {
  std::vector<SurfacePoint> out(t.vertices.size());
  std::vector<bool> done(t.vertices.size(), false);
  for (std::size_t i = 0; i < t.vertices.size(); ++i) {
    const Landmark& l = i < set.points.size() ? set.points[i] : Landmark{};
    if (!l.given) {
      if (!t.vertices[i].is_derived())
        throw InputError("mesh::place_on_surface(): " + what +
                         " has no landmark for template vertex '" + t.vertices[i].name +
                         "', expected every placed vertex of template '" + t.name + "'");
      continue;
    }
    if (l.vertex >= 0) {
      if (std::size_t(l.vertex) >= mesh.positions.size())
        throw InputError("mesh::place_on_surface(): " + what + ": landmark '" + t.vertices[i].name +
                         "' is vertex " + std::to_string(l.vertex) + ", expected < " +
                         std::to_string(mesh.positions.size()) + " (the mesh's vertex count)");
      out[i] = vertex_point(mesh, std::uint32_t(l.vertex));
    } else {
      out[i] = locator.closest(l.point);
    }
    done[i] = true;
  }
  std::vector<SurfacePoint> placed;
  for (std::size_t i = 0; i < t.vertices.size(); ++i)
    if (done[i]) placed.push_back(out[i]);
  const Vec3 forward = face_forward(placed, locator);
  // The face's own piece: the connected triangles that hold most placed landmarks. Derived
  // points land on it, never on an eyeball or the teeth that a projection line meets first.
  std::vector<std::uint8_t> face_piece;
  {
    const auto piece_of = connected_pieces(mesh);
    std::map<std::uint32_t, int> votes;
    for (const auto& p : placed)
      if (p.triangle < mesh.triangles.size()) ++votes[piece_of[mesh.triangles[p.triangle][0]]];
    std::uint32_t piece = 0;
    int most = -1;
    for (const auto& [r, n] : votes)
      if (n > most) most = n, piece = r;
    face_piece.resize(mesh.triangles.size());
    for (std::size_t ti = 0; ti < mesh.triangles.size(); ++ti)
      face_piece[ti] = most > 0 && piece_of[mesh.triangles[ti][0]] == piece;
  }
  // The face's outer border: of the face piece's border loops (edges that only one triangle
  // uses), the longest. The others are openings (eyes, mouth), which a derived point next to
  // an eye's corner may well touch.
  std::vector<std::uint8_t> border(mesh.positions.size(), 0);
  {
    std::unordered_map<std::uint64_t, int> uses;
    for (std::size_t ti = 0; ti < mesh.triangles.size(); ++ti) {
      if (!face_piece[ti]) continue;
      const Tri& tri = mesh.triangles[ti];
      for (int k = 0; k < 3; ++k) {
        const auto [a, b] = std::minmax(tri[std::size_t(k)], tri[std::size_t((k + 1) % 3)]);
        ++uses[(std::uint64_t(a) << 32) | b];
      }
    }
    std::vector<std::uint32_t> parent(mesh.positions.size());
    for (std::uint32_t v = 0; v < parent.size(); ++v) parent[v] = v;
    const auto root = [&](std::uint32_t v) {
      while (parent[v] != v) v = parent[v] = parent[parent[v]];
      return v;
    };
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (const auto& [key, n] : uses)
      if (n == 1) {
        const auto a = std::uint32_t(key >> 32), b = std::uint32_t(key & 0xffffffffu);
        edges.push_back({a, b});
        parent[root(a)] = root(b);
      }
    std::unordered_map<std::uint32_t, double> loop_length;
    for (const auto& [a, b] : edges)
      loop_length[root(a)] += length(mesh.positions[a] - mesh.positions[b]);
    std::uint32_t outer = 0;
    double longest = -1;
    for (const auto& [r, l] : loop_length)
      if (l > longest || (l == longest && r < outer)) longest = l, outer = r;
    for (const auto& [a, b] : edges)
      if (root(a) == outer) border[a] = border[b] = 1;
  }
  // A face that ends short of where derived points reach (a forehead cut below the hairline):
  // all of them are drawn back towards their main vertex by one common factor, the largest that
  // puts every one clear of the border, so that they keep their order (a forehead column drawn
  // back alone would fold its patches against the temple's).
  const auto on_border = [&](std::uint32_t ti) {
    const Tri& tri = mesh.triangles[ti];
    return border[tri[0]] || border[tri[1]] || border[tri[2]];
  };
  const auto place_derived = [&](double f) {
    bool clear = true;
    for (std::size_t i = 0; i < t.vertices.size(); ++i) {
      if (done[i]) continue;
      // The affine point lies off the surface (inside a curved face): it goes onto the skin
      // along the face's forward direction (the normal of the landmarks' plane), which keeps its
      // place in the face's front view; a local normal can tilt it onto an eyelid or into a socket.
      Vec3 p{0, 0, 0}, anchor{0, 0, 0};
      double heaviest = -1e300;
      std::uint32_t anchor_triangle = 0;
      for (const auto& [name, w] : t.vertices[i].derived) {
        const SurfacePoint& x = out[std::size_t(t.vertex_index(name))];
        p = p + w * x.position;
        if (w > heaviest) heaviest = w, anchor = x.position, anchor_triangle = x.triangle;
      }
      out[i] = locator.project_along(anchor + f * (p - anchor), forward, &face_piece);
      // A point whose main vertex is on the border itself (a temple above a jaw line that ends
      // the mesh) cannot be helped by drawing back.
      if (!on_border(anchor_triangle)) clear = clear && !on_border(out[i].triangle);
    }
    return clear;
  };
  for (int step = 0; step <= 16; ++step)
    if (place_derived(1.0 - 0.05 * step)) break;
  return out;
}

}  // namespace furrow::mesh
