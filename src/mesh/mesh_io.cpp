#include "furrow/mesh/mesh_io.hpp"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/input_file.hpp"
#include "mesh_triangulate.hpp"

namespace furrow::mesh {

MeshFormat mesh_format_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".obj") return MeshFormat::obj;
  if (ext == ".ply") return MeshFormat::ply;
  if (ext == ".off") return MeshFormat::off;
  if (ext == ".glb") return MeshFormat::glb;
  if (ext == ".gltf")
    throw InputError("mesh::read_mesh(): '" + path +
                     "' is text glTF; expected binary glTF (.glb), OBJ, PLY or OFF");
  throw InputError("mesh::read_mesh(): '" + path + "' has extension '" + ext +
                   "', expected .obj, .ply, .off or .glb");
}

Mesh read_mesh(const std::string& path) {
  const MeshFormat format = mesh_format_of(path);
  map::require_input_file("mesh::read_mesh()", path);
  Mesh mesh;
  switch (format) {
    case MeshFormat::obj:
      mesh = read_obj(path);
      break;
    case MeshFormat::ply:
    case MeshFormat::off:
      mesh = read_ply_or_off(path, format);
      break;
    case MeshFormat::glb:
      mesh = read_glb(path);
      break;
  }
  validate(mesh, "'" + path + "'");
  if (mesh.triangles.empty())
    throw InputError("mesh::read_mesh(): '" + path + "' has no faces, expected a surface mesh");
  return mesh;
}

namespace {
// Per face, in the file's order, its corner count as its f line lists them (a line ending in a
// backslash goes on); empty when tinyobjloader's own counts add up to its indices, as they do
// unless a polygon has 256 corners or more.
std::vector<std::size_t> face_corner_counts(const std::string& path,
                                            const std::vector<tinyobj::shape_t>& shapes) {
  std::size_t listed = 0, counted = 0, faces = 0;
  for (const auto& shape : shapes) {
    listed += shape.mesh.indices.size();
    faces += shape.mesh.num_face_vertices.size();
    for (unsigned char fv : shape.mesh.num_face_vertices) counted += fv;
  }
  if (listed == counted) return {};
  std::vector<std::size_t> counts;
  std::ifstream in(path);
  std::string line, joined;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line.back() == '\\') {
      line.back() = ' ';
      joined += line;
      continue;
    }
    joined += line;
    std::istringstream words(joined);
    joined.clear();
    std::string word;
    if (!(words >> word) || word != "f") continue;
    std::size_t n = 0;
    while (words >> word) ++n;
    counts.push_back(n);
  }
  std::size_t total = 0;
  for (std::size_t n : counts) total += n;
  if (counts.size() != faces || total != listed)
    throw InputError("mesh::read_obj(): '" + path + "': its " + std::to_string(counts.size()) +
                     " f lines list " + std::to_string(total) + " corners, but " +
                     std::to_string(faces) + " faces of " + std::to_string(listed) +
                     " corners were read; expected one face per f line");
  return counts;
}
// tinyobjloader reads a coordinate it cannot parse ("nan", "1,5") as 0, and a face index too
// big for an int wrapped (10^20 became a valid-looking vertex): every v line's coordinates are
// checked here to be finite numbers, and every f line's indices to be integers from -(2^31-1)
// to 2^31-1 other than 0, naming the line.
void check_obj_numbers(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  const auto token_at = [&](std::size_t& i) {
    i = line.find_first_not_of(" \t\r", i);
    const std::size_t end = i == std::string::npos ? i : line.find_first_of(" \t\r", i);
    std::string token = i == std::string::npos
                            ? std::string()
                            : line.substr(i, end == std::string::npos ? end : end - i);
    i = end;
    return token;
  };
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    std::size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || i + 1 >= line.size() ||
        (line[i + 1] != ' ' && line[i + 1] != '\t'))
      continue;
    const char kind = line[i];
    ++i;
    if (kind == 'v') {
      for (int k = 0; k < 3; ++k) {
        const std::string token = token_at(i);
        double v = 0;
        // from_chars takes no leading '+', which OBJ writers may put.
        const char* first = token.data() + (token.size() > 1 && token[0] == '+' ? 1 : 0);
        const auto r = std::from_chars(first, token.data() + token.size(), v);
        if (token.empty() || r.ec != std::errc() || r.ptr != token.data() + token.size() ||
            !std::isfinite(v))
          throw InputError("mesh::read_obj(): '" + path + "' line " + std::to_string(line_no) +
                           ": coordinate " + std::to_string(k + 1) + " is \"" + token +
                           "\", expected a finite number");
      }
    } else if (kind == 'f') {
      for (std::string token = token_at(i); !token.empty(); token = token_at(i)) {
        if (token == "\\" || token[0] == '#') break;  // a continued line, a comment
        std::size_t p = 0;
        while (p <= token.size()) {
          const std::size_t slash = std::min(token.find('/', p), token.size());
          const std::string part = token.substr(p, slash - p);
          long long v = 0;
          const auto r = std::from_chars(part.data(), part.data() + part.size(), v);
          // "1//3" leaves the texture index out; the vertex index is never left out.
          if ((!part.empty() || p == 0) &&
              (r.ec != std::errc() || r.ptr != part.data() + part.size() || v == 0 ||
               v > 2147483647LL || v < -2147483647LL))
            throw InputError("mesh::read_obj(): '" + path + "' line " + std::to_string(line_no) +
                             ": face index \"" + part + "\" in \"" + token +
                             "\", expected a whole number from -2147483647 to 2147483647 other "
                             "than 0");
          p = slash + 1;
        }
      }
    }
  }
}
}  // namespace

Mesh read_obj(const std::string& path) {
  map::require_input_file("mesh::read_obj()", path);
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // ours keeps the source polygon of every triangle
  config.vertex_color = false;
  config.mtl_search_path = "";  // materials are not needed; a missing .mtl is only a warning
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config)) {
    std::string err = reader.Error();
    while (!err.empty() && std::isspace(static_cast<unsigned char>(err.back()))) err.pop_back();
    throw InputError("mesh::read_obj(): '" + path + "': " + (err.empty() ? "unreadable" : err));
  }
  check_obj_numbers(path);
  const tinyobj::attrib_t& a = reader.GetAttrib();
  Mesh mesh;
  mesh.positions.resize(a.vertices.size() / 3);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i)
    mesh.positions[i] = {a.vertices[3 * i], a.vertices[3 * i + 1], a.vertices[3 * i + 2]};
  mesh.uvs.resize(a.texcoords.size() / 2);
  for (std::size_t i = 0; i < mesh.uvs.size(); ++i)
    mesh.uvs[i] = {a.texcoords[2 * i], a.texcoords[2 * i + 1]};
  mesh.normals.resize(a.normals.size() / 3);
  for (std::size_t i = 0; i < mesh.normals.size(); ++i)
    mesh.normals[i] = {a.normals[3 * i], a.normals[3 * i + 1], a.normals[3 * i + 2]};

  // A corner without vt or vn makes the whole attribute unusable: per-corner attributes are
  // all or nothing.
  bool all_uv = !mesh.uvs.empty(), all_n = !mesh.normals.empty();
  for (const auto& shape : reader.GetShapes())
    for (const auto& idx : shape.mesh.indices) {
      all_uv = all_uv && idx.texcoord_index >= 0;
      all_n = all_n && idx.normal_index >= 0;
    }
  // tinyobjloader takes any positive index; one past the end is the file's error, at its line.
  const auto line_of_face = [&](std::size_t face) {
    std::ifstream in(path);
    std::size_t line_no = 0, seen = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      const auto first = line.find_first_not_of(" \t");
      if (first != std::string::npos && line.compare(first, 2, "f ") == 0 && seen++ == face)
        return line_no;
    }
    return line_no;
  };
  // tinyobjloader counts a face's corners in an unsigned char, so a polygon of 256 corners or
  // more comes with its count wrapped and every later face's corners shifted. Its indices are
  // all there: then the counts are taken from the file's own f lines.
  const std::vector<std::size_t> counts = face_corner_counts(path, reader.GetShapes());
  const auto corners_of = [&](std::size_t face, unsigned char wrapped) {
    return counts.empty() ? std::size_t(wrapped) : counts[face];
  };
  {
    std::size_t face = 0;
    for (const auto& shape : reader.GetShapes()) {
      std::size_t base = 0;
      for (unsigned char wrapped : shape.mesh.num_face_vertices) {
        const std::size_t fv = corners_of(face, wrapped);
        for (std::size_t k = 0; k < fv; ++k) {
          const auto& idx = shape.mesh.indices[base + k];
          const auto bad = [&](const char* what, int i, std::size_t n) {
            return InputError("mesh::read_obj(): '" + path + "' line " +
                              std::to_string(line_of_face(face)) + ": the face uses " + what + " " +
                              std::to_string(i + 1) + ", but the file has " + std::to_string(n));
          };
          if (idx.vertex_index < 0 || std::size_t(idx.vertex_index) >= mesh.positions.size())
            throw bad("vertex", idx.vertex_index, mesh.positions.size());
          if (idx.texcoord_index >= 0 && std::size_t(idx.texcoord_index) >= mesh.uvs.size())
            throw bad("texture coordinate", idx.texcoord_index, mesh.uvs.size());
          if (idx.normal_index >= 0 && std::size_t(idx.normal_index) >= mesh.normals.size())
            throw bad("normal", idx.normal_index, mesh.normals.size());
        }
        base += fv;
        ++face;
      }
    }
  }
  std::uint32_t polygon = 0;
  std::vector<std::uint32_t> corners;
  for (const auto& shape : reader.GetShapes()) {
    std::size_t base = 0;
    for (unsigned char wrapped : shape.mesh.num_face_vertices) {
      const std::size_t fv = corners_of(polygon, wrapped);
      std::vector<Vec3> ring;
      for (std::size_t k = 0; k < fv; ++k)
        ring.push_back(mesh.positions[std::size_t(shape.mesh.indices[base + k].vertex_index)]);
      for (const auto& t : triangulate_polygon(ring)) {
        Tri v, uv, n;
        for (int c = 0; c < 3; ++c) {
          const auto& idx = shape.mesh.indices[base + t[c]];
          v[c] = std::uint32_t(idx.vertex_index);
          uv[c] = all_uv ? std::uint32_t(idx.texcoord_index) : 0;
          n[c] = all_n ? std::uint32_t(idx.normal_index) : 0;
        }
        mesh.triangles.push_back(v);
        if (all_uv) mesh.triangle_uvs.push_back(uv);
        if (all_n) mesh.triangle_normals.push_back(n);
        mesh.triangle_polygon.push_back(polygon);
      }
      base += fv;
      ++polygon;
    }
  }
  if (!all_uv) mesh.uvs.clear();
  if (!all_n) mesh.normals.clear();
  return mesh;
}

namespace {
// An OBJ's text, built with std::to_chars (9 significant digits, as before with iostreams, at a
// fifth of the time: a 512k-vertex frame's mesh was a tenth of its frame) and written in chunks.
class ObjText {
 public:
  explicit ObjText(std::ofstream& out) : m_out(out) { m_buf.reserve(kChunk + 256); }
  ~ObjText() { flush(); }
  ObjText& operator<<(const char* s) { return m_buf += s, spill(); }
  ObjText& operator<<(char c) { return m_buf += c, spill(); }
  ObjText& number(double v) {
    char tmp[32];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::general, 9);
    m_buf.append(tmp, r.ptr);
    return spill();
  }
  ObjText& index(std::uint64_t v) {
    char tmp[24];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    m_buf.append(tmp, r.ptr);
    return spill();
  }
  void flush() {
    m_out.write(m_buf.data(), std::streamsize(m_buf.size()));
    m_buf.clear();
  }

 private:
  static constexpr std::size_t kChunk = 1 << 20;
  ObjText& spill() {
    if (m_buf.size() >= kChunk) flush();
    return *this;
  }
  std::ofstream& m_out;
  std::string m_buf;
};
}  // namespace

void write_obj(const std::string& path, const Mesh& mesh, const std::string& header) {
  map::AtomicFile file(path);
  {
    std::ofstream out(file.temp_path(), std::ios::binary);
    if (!out)
      throw OutputError("mesh::write_obj(): cannot open '" + file.temp_path() + "' for writing");
    {
      ObjText text(out);
      std::istringstream lines(header);
      for (std::string line; std::getline(lines, line);) text << "# " << line.c_str() << '\n';
      for (const Vec3& p : mesh.positions)
        text << "v ", text.number(p[0]) << ' ', text.number(p[1]) << ' ', text.number(p[2]) << '\n';
      for (const Vec2& t : mesh.uvs)
        text << "vt ", text.number(t[0]) << ' ', text.number(t[1]) << '\n';
      for (const Vec3& n : mesh.normals)
        text << "vn ", text.number(n[0]) << ' ', text.number(n[1]) << ' ',
            text.number(n[2]) << '\n';
      const bool uv = mesh.has_uvs(), nn = mesh.has_normals();
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        text << 'f';
        for (int c = 0; c < 3; ++c) {
          text << ' ';
          text.index(std::uint64_t(mesh.triangles[t][c]) + 1);
          if (uv || nn) text << '/';
          if (uv) text.index(std::uint64_t(mesh.triangle_uvs[t][c]) + 1);
          if (nn) text << '/', text.index(std::uint64_t(mesh.triangle_normals[t][c]) + 1);
        }
        text << '\n';
      }
    }
    out.flush();
    if (!out)
      throw OutputError("mesh::write_obj(): writing '" + file.temp_path() +
                        "' failed (disk full?)");
  }
  file.commit();
}

}  // namespace furrow::mesh
