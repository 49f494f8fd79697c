#include "furrow/mesh/gltf_writer.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <tuple>

#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/mesh/udim.hpp"

namespace furrow::mesh {
namespace {

// The one binary buffer and its views and accessors, each view 4-byte aligned.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model& model) : m_model(model) {
    m_model.buffers.emplace_back();
  }

  // An accessor over `values` (floats or uint32), `components` per element.
  template <class T>
  int add(const std::vector<T>& values, int components, int gl_target, bool with_bounds) {
    auto& data = m_model.buffers[0].data;
    while (data.size() % 4 != 0) data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = data.size();
    view.byteLength = values.size() * sizeof(T);
    view.target = gl_target;
    const auto* bytes = reinterpret_cast<const unsigned char*>(values.data());
    data.insert(data.end(), bytes, bytes + view.byteLength);
    m_model.bufferViews.push_back(view);

    tinygltf::Accessor a;
    a.bufferView = int(m_model.bufferViews.size()) - 1;
    a.byteOffset = 0;
    a.componentType = std::is_same_v<T, float> ? TINYGLTF_COMPONENT_TYPE_FLOAT
                                               : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.count = values.size() / std::size_t(components);
    a.type = components == 1   ? TINYGLTF_TYPE_SCALAR
             : components == 2 ? TINYGLTF_TYPE_VEC2
             : components == 3 ? TINYGLTF_TYPE_VEC3
                               : TINYGLTF_TYPE_VEC4;
    if (with_bounds && a.count > 0) {
      a.minValues.assign(std::size_t(components), std::numeric_limits<double>::infinity());
      a.maxValues.assign(std::size_t(components), -std::numeric_limits<double>::infinity());
      for (std::size_t i = 0; i < values.size(); ++i) {
        const std::size_t c = i % std::size_t(components);
        a.minValues[c] = std::min(a.minValues[c], double(values[i]));
        a.maxValues[c] = std::max(a.maxValues[c], double(values[i]));
      }
    }
    m_model.accessors.push_back(a);
    return int(m_model.accessors.size()) - 1;
  }

 private:
  tinygltf::Model& m_model;
};

void push(std::vector<float>& out, const Vec3& v) {
  for (double x : v) out.push_back(float(x));
}

// A unit vector in float, as the validator checks it (|length - 1| within 0.0005): normalized in
// double, then once more after the rounding where that still leaves it off.
Vec3 unit_or(const Vec3& v, const Vec3& fallback) {
  const double l = length(v);
  return l > 1e-20 && std::isfinite(l) ? (1.0 / l) * v : fallback;
}

}  // namespace

void write_glb(const std::string& path, const GltfScene& s, const std::string& what) {
  const Mesh& m = s.mesh;
  const auto fail = [&](const std::string& why) {
    throw InputError("mesh::write_glb(): " + what + ": " + why);
  };
  validate(m, what);
  const std::size_t targets = s.target_names.size();
  if (s.target_positions.size() != targets)
    fail(std::to_string(s.target_positions.size()) + " morph target shapes for " +
         std::to_string(targets) + " names, expected one per name");
  if (!s.target_normals.empty() && s.target_normals.size() != targets)
    fail(std::to_string(s.target_normals.size()) + " morph target normal sets for " +
         std::to_string(targets) + " names, expected one per name or none");
  for (std::size_t t = 0; t < targets; ++t) {
    if (s.target_positions[t].size() != m.positions.size())
      fail("morph target " + s.target_names[t] + " has " +
           std::to_string(s.target_positions[t].size()) + " positions, expected " +
           std::to_string(m.positions.size()));
    if (!s.target_normals.empty() && s.target_normals[t].size() != m.normals.size())
      fail("morph target " + s.target_names[t] + " has " +
           std::to_string(s.target_normals[t].size()) + " normals, expected " +
           std::to_string(m.normals.size()));
  }
  if (!s.tangents.empty() && s.tangents.size() != 3 * m.triangles.size())
    fail(std::to_string(s.tangents.size()) + " tangents, expected one per corner (" +
         std::to_string(3 * m.triangles.size()) + ")");
  if ((!s.tangents.empty() || !s.normal_textures.empty()) && !m.has_uvs())
    fail("tangents or a normal texture without UVs, expected the mesh's UVs");
  if (!s.tangents.empty() && !m.has_normals())
    fail("tangents without normals, expected the normals they were made for");
  if (s.weights.size() != s.times.size())
    fail(std::to_string(s.weights.size()) + " weight keys for " + std::to_string(s.times.size()) +
         " times, expected one per time");
  for (std::size_t k = 0; k < s.times.size(); ++k) {
    if (s.weights[k].size() != targets)
      fail("animation key " + std::to_string(k) + " has " + std::to_string(s.weights[k].size()) +
           " weights, expected one per morph target (" + std::to_string(targets) + ")");
    if (!std::isfinite(s.times[k]) || (k > 0 && !(s.times[k] > s.times[k - 1])))
      fail("animation time " + std::to_string(s.times[k]) + " at key " + std::to_string(k) +
           ", expected increasing finite seconds");
  }

  const auto face_normal = [&](std::size_t t) {
    const auto& tri = m.triangles[t];
    return unit_or(
        cross(m.positions[tri[1]] - m.positions[tri[0]], m.positions[tri[2]] - m.positions[tri[0]]),
        {0, 0, 1});
  };
  // The triangles by UDIM tile (their UV centroid's), each tile a primitive whose UVs are moved
  // into 0-1, as glTF has no tiles: a texture per tile, as the UDIM files are.
  std::map<int, std::vector<std::size_t>> by_tile;
  const std::vector<int> tile_of = triangle_udim_tiles(m);
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    by_tile[tile_of.empty() ? k_first_udim : tile_of[t]].push_back(t);
  for (const auto& [tile, uri] : s.normal_textures)
    if (uri.empty() || uri.find('/') != std::string::npos || uri.find('\\') != std::string::npos ||
        uri.find("..") != std::string::npos)
      fail("the normal texture \"" + uri + "\" of tile " + std::to_string(tile) +
           ", expected a file name beside it");

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "furrow";
  BufferBuilder buffer(model);
  tinygltf::Mesh mesh;
  mesh.name = s.name;
  for (const auto& [tile, triangles] : by_tile) {
    const Vec2 origin = udim_origin(tile);
    const double du = origin[0], dv = origin[1];
    // glTF vertices: one per distinct (position, UV, normal, tangent) of the tile's corners.
    struct Source {
      std::uint32_t position, uv, normal;
      std::size_t corner;
    };
    std::vector<Source> sources;
    std::vector<std::uint32_t> indices;
    indices.reserve(3 * triangles.size());
    {
      using Key = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, std::array<double, 4>>;
      std::map<Key, std::uint32_t> vertex_of;
      for (std::size_t t : triangles)
        for (std::size_t k = 0; k < 3; ++k) {
          const std::size_t c = 3 * t + k;
          const std::uint32_t p = m.triangles[t][k];
          const std::uint32_t uv = m.has_uvs() ? m.triangle_uvs[t][k] : 0;
          const std::uint32_t n = m.has_normals() ? m.triangle_normals[t][k] : 0;
          const std::array<double, 4> tangent =
              s.tangents.empty() ? std::array<double, 4>{0, 0, 0, 0} : s.tangents[c];
          const auto [it, added] =
              vertex_of.emplace(Key{p, uv, n, tangent}, std::uint32_t(sources.size()));
          if (added) sources.push_back({p, uv, n, c});
          indices.push_back(it->second);
        }
    }
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    std::vector<float> positions, normals, uvs, tangents;
    for (const Source& v : sources) {
      push(positions, m.positions[v.position]);
      if (m.has_normals()) push(normals, unit_or(m.normals[v.normal], face_normal(v.corner / 3)));
      if (m.has_uvs()) {
        uvs.push_back(float(m.uvs[v.uv][0] - du));
        uvs.push_back(float(1.0 - (m.uvs[v.uv][1] - dv)));
      }
      if (!s.tangents.empty()) {
        const auto& tg = s.tangents[v.corner];
        push(tangents, unit_or({tg[0], tg[1], tg[2]}, {1, 0, 0}));
        tangents.push_back(tg[3] < 0 ? -1.0f : 1.0f);
      }
    }
    primitive.attributes["POSITION"] = buffer.add(positions, 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    if (!normals.empty())
      primitive.attributes["NORMAL"] = buffer.add(normals, 3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    if (!uvs.empty())
      primitive.attributes["TEXCOORD_0"] = buffer.add(uvs, 2, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    if (!tangents.empty())
      primitive.attributes["TANGENT"] =
          buffer.add(tangents, 4, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    primitive.indices = buffer.add(indices, 1, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER, false);
    for (std::size_t t = 0; t < targets; ++t) {
      std::vector<float> dp, dn;
      for (const Source& v : sources) {
        push(dp, s.target_positions[t][v.position] - m.positions[v.position]);
        if (!s.target_normals.empty() && m.has_normals()) {
          const Vec3 base = unit_or(m.normals[v.normal], face_normal(v.corner / 3));
          push(dn, unit_or(s.target_normals[t][v.normal], base) - base);
        }
      }
      std::map<std::string, int> target;
      target["POSITION"] = buffer.add(dp, 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
      if (!dn.empty()) target["NORMAL"] = buffer.add(dn, 3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
      primitive.targets.push_back(std::move(target));
    }

    // The tile's material: its normal texture where it has one.
    tinygltf::Material material;
    material.name = "tile " + std::to_string(tile);
    material.pbrMetallicRoughness.baseColorFactor = {0.80, 0.62, 0.55, 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.55;
    const auto texture = s.normal_textures.find(tile);
    if (texture != s.normal_textures.end()) {
      if (model.samplers.empty()) {
        tinygltf::Sampler sampler;
        sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
        sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
        sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
        model.samplers.push_back(sampler);
      }
      tinygltf::Image image;
      image.uri = texture->second;
      image.mimeType = "image/png";
      model.images.push_back(image);
      tinygltf::Texture tex;
      tex.source = int(model.images.size()) - 1;
      tex.sampler = 0;
      model.textures.push_back(tex);
      material.normalTexture.index = int(model.textures.size()) - 1;
    }
    model.materials.push_back(material);
    primitive.material = int(model.materials.size()) - 1;
    mesh.primitives.push_back(std::move(primitive));
  }
  if (targets > 0) {
    mesh.weights.assign(targets, 0.0);
    tinygltf::Value::Array names;
    for (const auto& n : s.target_names) names.emplace_back(n);
    tinygltf::Value::Object extras;
    extras["targetNames"] = tinygltf::Value(std::move(names));
    mesh.extras = tinygltf::Value(std::move(extras));
  }
  model.meshes.push_back(std::move(mesh));
  tinygltf::Node node;
  node.name = s.name;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.name = s.name;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  if (!s.times.empty() && targets > 0) {
    std::vector<float> times, weights;
    for (std::size_t k = 0; k < s.times.size(); ++k) {
      times.push_back(float(s.times[k]));
      for (float w : s.weights[k]) weights.push_back(w);
    }
    // float keeps the times increasing only while they are apart by more than its rounding.
    for (std::size_t k = 1; k < times.size(); ++k)
      if (!(times[k] > times[k - 1]))
        fail("animation times " + std::to_string(s.times[k - 1]) + " and " +
             std::to_string(s.times[k]) + " are one float, expected them apart");
    tinygltf::AnimationSampler sampler;
    sampler.input = buffer.add(times, 1, 0, true);
    sampler.output = buffer.add(weights, 1, 0, false);
    sampler.interpolation = "LINEAR";
    tinygltf::Animation animation;
    animation.name = s.animation_name.empty() ? "take" : s.animation_name;
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = 0;
    channel.target_node = 0;
    channel.target_path = "weights";
    animation.channels.push_back(channel);
    model.animations.push_back(std::move(animation));
  }

  map::AtomicFile file(path);
  {
    std::ofstream out(file.temp_path(), std::ios::binary);
    tinygltf::TinyGLTF writer;
    // The texture is a file beside the .glb: written by its maker, only named here.
    writer.SetImageWriter(nullptr, nullptr);
    if (!out || !writer.WriteGltfSceneToStream(&model, out, false, true) || !out.flush())
      throw OutputError("mesh::write_glb(): cannot write '" + file.temp_path() + "' for '" + path +
                        "'");
  }
  file.commit();
}

}  // namespace furrow::mesh
