// Binary glTF 2.0 through tinygltf: the triangle primitives of the default scene's meshes, with
// their node transforms applied (positions, and normals by the inverse transpose).
#include <tiny_gltf.h>

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>

#include "furrow/error.hpp"
#include "furrow/map/input_file.hpp"
#include "furrow/map/input_limits.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "vertex_weld.hpp"

namespace furrow::mesh {

namespace {

// Textures are not needed to read the geometry; skipping them keeps a big .glb quick.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                const unsigned char*, int, void*) {
  return true;
}

// The files tinygltf may open: the .glb itself, and buffers or images its URIs name inside the
// .glb's own folder. A URI is the file's to choose: "/etc/shadow" or "../../x" is refused, and
// no path is expanded (tinygltf's default runs wordexp on it).
struct AllowedFolder {
  std::filesystem::path glb, folder;
  bool allows(const std::string& file) const {
    std::error_code ec;
    const auto f = std::filesystem::weakly_canonical(file, ec);
    if (ec) return false;
    if (f == glb) return true;
    const auto rel = f.lexically_relative(folder);
    return !rel.empty() && *rel.begin() != "..";
  }
};
bool glb_file_exists(const std::string& file, void* user) {
  std::error_code ec;
  return static_cast<AllowedFolder*>(user)->allows(file) &&
         std::filesystem::is_regular_file(file, ec);
}
std::string glb_expand_path(const std::string& file, void*) {
  return file;
}
bool glb_read_file(std::vector<unsigned char>* out, std::string* err, const std::string& file,
                   void* user) {
  if (!static_cast<AllowedFolder*>(user)->allows(file)) {
    if (err)
      *err += "the file names '" + file + "' outside its own folder, which furrow does not open\n";
    return false;
  }
  return tinygltf::ReadWholeFile(out, err, file, nullptr);
}
bool glb_write_file(std::string* err, const std::string&, const std::vector<unsigned char>&,
                    void*) {
  if (err) *err += "furrow writes no file while reading a glTF\n";
  return false;
}

struct AccessorView {
  const unsigned char* data = nullptr;
  std::size_t stride = 0, count = 0;
  int component = 0, components = 0;
};

AccessorView view_of(const tinygltf::Model& m, int index, const std::string& path,
                     const char* what) {
  const auto fail = [&](const std::string& why) {
    return InputError("mesh::read_glb(): '" + path + "': " + what + " accessor " +
                      std::to_string(index) + " " + why);
  };
  if (index < 0 || std::size_t(index) >= m.accessors.size()) throw fail("does not exist");
  const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
  if (a.sparse.isSparse) throw fail("is sparse, which furrow does not read");
  if (a.bufferView < 0 || std::size_t(a.bufferView) >= m.bufferViews.size())
    throw fail("has no buffer view");
  const tinygltf::BufferView& bv = m.bufferViews[std::size_t(a.bufferView)];
  if (bv.buffer < 0 || std::size_t(bv.buffer) >= m.buffers.size()) throw fail("has no buffer");
  const tinygltf::Buffer& b = m.buffers[std::size_t(bv.buffer)];
  AccessorView v;
  v.component = a.componentType;
  v.components = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
  const int csize = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
  if (v.components <= 0 || csize <= 0) throw fail("has an unknown type");
  const std::size_t elem = std::size_t(v.components) * std::size_t(csize);
  v.stride = bv.byteStride ? bv.byteStride : elem;
  v.count = a.count;
  // Every sum and product of the file's offsets and counts is checked before it is formed, so
  // that none wraps into a range that passes (a wrapped end read outside the buffer).
  const std::size_t size = b.data.size();
  if (bv.byteOffset > size || bv.byteLength > size - bv.byteOffset)
    throw fail("has a buffer view of bytes " + std::to_string(bv.byteOffset) + " + " +
               std::to_string(bv.byteLength) + ", past its buffer (" + std::to_string(size) +
               " bytes)");
  if (v.stride < elem)
    throw fail("has a stride of " + std::to_string(v.stride) + " bytes, expected at least " +
               std::to_string(elem) + " (one element)");
  const std::size_t room = bv.byteLength;  // the view's bytes, from its start
  const bool fits = a.byteOffset <= room &&
                    (v.count == 0 || (elem <= room - a.byteOffset &&
                                      (v.count - 1) <= (room - a.byteOffset - elem) / v.stride));
  if (!fits)
    throw fail("has " + std::to_string(v.count) + " elements of " + std::to_string(elem) +
               " bytes every " + std::to_string(v.stride) + " from byte " +
               std::to_string(a.byteOffset) + " of a buffer view of " + std::to_string(room) +
               " bytes; expected them inside it");
  map::check_limit("mesh::read_glb()", path, std::string(what) + " accessor count", v.count,
                   map::input_limits().mesh_elements, "mesh_elements");
  const std::size_t begin = bv.byteOffset + a.byteOffset;
  v.data = b.data.data() + begin;
  return v;
}

Eigen::Matrix4d local_matrix(const tinygltf::Node& n) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = n.matrix[std::size_t(i)];  // column-major
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3)
    t.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)
    t.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2])
                 .normalized());
  if (n.scale.size() == 3) t.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
  return t.matrix();
}

}  // namespace

Mesh read_glb(const std::string& path) {
  map::require_input_file("mesh::read_glb()", path);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  std::error_code ec;
  AllowedFolder allowed{std::filesystem::weakly_canonical(path, ec), {}};
  allowed.folder = allowed.glb.parent_path();
  loader.SetFsCallbacks(
      {glb_file_exists, glb_expand_path, glb_read_file, glb_write_file, &allowed});
  tinygltf::Model model;
  std::string err, warn;
  bool loaded = false;
  try {
    loaded = loader.LoadBinaryFromFile(&model, &err, &warn, path);
  } catch (const std::exception& e) {
    // tinygltf 2.5 throws from inside its parser on some malformed files (vector::at on an
    // index the file gives; tests/fuzz fuzz_glb): the file's fault, said as such.
    err = e.what();
  }
  if (!loaded)
    throw InputError("mesh::read_glb(): '" + path +
                     "' is not a readable binary glTF 2.0 file: " + (err.empty() ? warn : err));
  for (const std::string& ext : model.extensionsRequired)
    throw InputError("mesh::read_glb(): '" + path + "' requires the extension " + ext +
                     " (compressed or quantized geometry), which furrow does not decode; expected "
                     "plain float positions (re-export without compression)");

  Mesh mesh;
  bool any_uv = false, all_uv = true, all_n = true;
  std::vector<Vec2> vertex_uv;
  std::vector<Vec3> vertex_n;
  const auto add_primitive = [&](const tinygltf::Primitive& p, const Eigen::Matrix4d& world) {
    if (p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLES)
      throw InputError("mesh::read_glb(): '" + path + "' has a primitive of mode " +
                       std::to_string(p.mode) + ", expected triangles (mode 4)");
    const auto pos = p.attributes.find("POSITION");
    if (pos == p.attributes.end())
      throw InputError("mesh::read_glb(): '" + path + "' has a primitive without POSITION");
    const AccessorView P = view_of(model, pos->second, path, "POSITION");
    if (P.component != TINYGLTF_COMPONENT_TYPE_FLOAT || P.components != 3)
      throw InputError("mesh::read_glb(): '" + path + "': POSITION is not float VEC3");
    const std::uint32_t base = std::uint32_t(mesh.positions.size());
    const Eigen::Matrix3d normal_matrix = world.topLeftCorner<3, 3>().inverse().transpose();
    for (std::size_t i = 0; i < P.count; ++i) {
      float f[3];
      std::memcpy(f, P.data + i * P.stride, sizeof f);
      const Eigen::Vector4d w = world * Eigen::Vector4d(f[0], f[1], f[2], 1.0);
      mesh.positions.push_back({w.x(), w.y(), w.z()});
    }
    const auto read_float_attr = [&](const char* name, int comps, auto&& store) {
      const auto it = p.attributes.find(name);
      if (it == p.attributes.end()) return false;
      const AccessorView A = view_of(model, it->second, path, name);
      if (A.component != TINYGLTF_COMPONENT_TYPE_FLOAT || A.components != comps ||
          A.count != P.count)
        throw InputError("mesh::read_glb(): '" + path + "': " + name +
                         " is not float with one value per vertex");
      for (std::size_t i = 0; i < A.count; ++i) {
        float f[3] = {0, 0, 0};
        std::memcpy(f, A.data + i * A.stride, sizeof(float) * std::size_t(comps));
        store(f);
      }
      return true;
    };
    const bool has_uv = read_float_attr("TEXCOORD_0", 2, [&](const float* f) {
      vertex_uv.push_back({f[0], 1.0 - double(f[1])});  // glTF's v runs down; OBJ's (ours) up
    });
    const bool has_n = read_float_attr("NORMAL", 3, [&](const float* f) {
      const Eigen::Vector3d n = (normal_matrix * Eigen::Vector3d(f[0], f[1], f[2])).normalized();
      vertex_n.push_back({n.x(), n.y(), n.z()});
    });
    if (!has_uv) vertex_uv.resize(mesh.positions.size(), Vec2{0, 0});
    if (!has_n) vertex_n.resize(mesh.positions.size(), Vec3{0, 0, 0});
    any_uv = any_uv || has_uv;
    all_uv = all_uv && has_uv;
    all_n = all_n && has_n;
    std::vector<std::uint32_t> idx;
    if (p.indices >= 0) {
      const AccessorView I = view_of(model, p.indices, path, "index");
      for (std::size_t i = 0; i < I.count; ++i) {
        const unsigned char* d = I.data + i * I.stride;
        std::uint32_t v = 0;
        if (I.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE)
          v = *d;
        else if (I.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
          std::uint16_t s;
          std::memcpy(&s, d, 2);
          v = s;
        } else if (I.component == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
          std::memcpy(&v, d, 4);
        else
          throw InputError("mesh::read_glb(): '" + path + "': indices are not unsigned integers");
        if (v >= P.count)
          throw InputError("mesh::read_glb(): '" + path + "': index " + std::to_string(i) + " is " +
                           std::to_string(v) + ", expected < " + std::to_string(P.count));
        idx.push_back(v);
      }
    } else {
      for (std::uint32_t i = 0; i < P.count; ++i) idx.push_back(i);
    }
    if (idx.size() % 3)
      throw InputError("mesh::read_glb(): '" + path + "': " + std::to_string(idx.size()) +
                       " indices, expected a multiple of 3 for triangles");
    const bool flip = world.topLeftCorner<3, 3>().determinant() < 0;  // a mirror turns the winding
    for (std::size_t i = 0; i < idx.size(); i += 3) {
      Tri t{base + idx[i], base + idx[i + 1], base + idx[i + 2]};
      if (flip) std::swap(t[1], t[2]);
      mesh.triangles.push_back(t);
      mesh.triangle_polygon.push_back(std::uint32_t(mesh.triangle_polygon.size()));
    }
  };

  // The scene's nodes, depth first with an explicit stack (no recursion whose depth the file
  // chooses), each node once: glTF's nodes form disjoint trees, and a node reached again is a
  // cycle or a shared child, which the file may not have.
  std::vector<char> reached(model.nodes.size(), 0);
  const auto visit = [&](int root) {
    std::vector<std::pair<int, Eigen::Matrix4d>> stack;
    stack.emplace_back(root, Eigen::Matrix4d::Identity());
    while (!stack.empty()) {
      const auto [node, parent] = stack.back();
      stack.pop_back();
      if (node < 0 || std::size_t(node) >= model.nodes.size())
        throw InputError("mesh::read_glb(): '" + path + "': node " + std::to_string(node) +
                         " does not exist");
      if (reached[std::size_t(node)])
        throw InputError("mesh::read_glb(): '" + path + "': node " + std::to_string(node) +
                         " is reached twice (a cycle, or a child of two nodes); expected the "
                         "scene's nodes to form trees");
      reached[std::size_t(node)] = 1;
      const tinygltf::Node& n = model.nodes[std::size_t(node)];
      const Eigen::Matrix4d world = parent * local_matrix(n);
      if (n.mesh >= 0) {
        if (std::size_t(n.mesh) >= model.meshes.size())
          throw InputError("mesh::read_glb(): '" + path + "': node " + std::to_string(node) +
                           " uses a missing mesh");
        for (const auto& p : model.meshes[std::size_t(n.mesh)].primitives) add_primitive(p, world);
      }
      // Children in their order: the last pushed is taken first.
      for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.emplace_back(*c, world);
    }
  };
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (std::size_t(scene) < model.scenes.size()) {
    for (int node : model.scenes[std::size_t(scene)].nodes) visit(node);
  }
  if (mesh.triangles.empty())  // no scene, or a scene without meshes: every mesh, untransformed
    for (const auto& m : model.meshes)
      for (const auto& p : m.primitives) add_primitive(p, Eigen::Matrix4d::Identity());

  // glTF attributes are per vertex: corner indices are the vertex indices.
  if (any_uv && all_uv) {
    mesh.uvs = vertex_uv;
    mesh.triangle_uvs = mesh.triangles;
  }
  if (all_n && !vertex_n.empty()) {
    mesh.normals = vertex_n;
    mesh.triangle_normals = mesh.triangles;
  }
  // glTF splits a vertex wherever its UV or normal differ (vertex_weld.hpp).
  detail::weld_split_vertices(mesh);
  return mesh;
}

}  // namespace furrow::mesh
