#include <doctest/doctest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "furrow/error.hpp"
#include "furrow/mesh/gltf_writer.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "mesh_fixtures.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {

// A 4 x 4 grid with smooth normals, two morph targets (a bulge, a shear), a UV seam down its
// middle column (the right half's own UVs) and a 3-key animation.
mesh::GltfScene grid_scene() {
  mesh::GltfScene s;
  s.name = "grid";
  s.mesh = test::plane_grid(4);
  mesh::Mesh& m = s.mesh;
  // The seam: triangles right of x = 0 use copies of their UVs, shifted.
  const auto base = std::uint32_t(m.uvs.size());
  for (std::size_t i = 0; i < base; ++i) m.uvs.push_back({m.uvs[i][0] - 0.01, m.uvs[i][1]});
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    double cx = 0;
    for (auto v : m.triangles[t]) cx += m.positions[v][0] / 3;
    if (cx > 0)
      for (int k = 0; k < 3; ++k)
        m.triangle_uvs[t][std::size_t(k)] = base + m.triangles[t][std::size_t(k)];
  }
  m.normals = mesh::vertex_normals(m);
  m.triangle_normals = m.triangles;
  s.tangents = mesh::mikktspace_tangents(m);
  s.target_names = {"bulge", "shear"};
  for (int t = 0; t < 2; ++t) {
    std::vector<mesh::Vec3> p = m.positions;
    for (auto& v : p) {
      if (t == 0)
        v[2] += 0.3 * (1 - v[0] * v[0]) * (1 - v[1] * v[1]);
      else
        v[0] += 0.2 * v[1];
    }
    s.target_positions.push_back(p);
    mesh::Mesh moved = m;
    moved.positions = p;
    s.target_normals.push_back(mesh::vertex_normals(moved));
  }
  s.animation_name = "take";
  s.times = {0.0, 1.0 / 30, 2.0 / 30};
  s.weights = {{0, 0}, {1, 0.5f}, {0.25f, 1}};
  s.normal_textures[1001] = "normal.png";
  return s;
}

// The .glb as tinygltf reads it (its texture, a file beside it, not loaded).
tinygltf::Model load_glb(const std::string& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  REQUIRE_MESSAGE(loader.LoadBinaryFromFile(&model, &err, &warn, path), err);
  return model;
}

template <class T>
std::vector<T> accessor_values(const tinygltf::Model& model, int index) {
  const auto& a = model.accessors[std::size_t(index)];
  const auto& view = model.bufferViews[std::size_t(a.bufferView)];
  const auto& data = model.buffers[std::size_t(view.buffer)].data;
  const std::size_t n =
      a.count * std::size_t(tinygltf::GetNumComponentsInType(std::uint32_t(a.type)));
  std::vector<T> out(n);
  std::memcpy(out.data(), data.data() + view.byteOffset + a.byteOffset, n * sizeof(T));
  return out;
}

}  // namespace

TEST_CASE("glTF out: morph targets with their names, the animation, tangents, a seam's split") {
  test::ScratchDir dir;
  const mesh::GltfScene s = grid_scene();
  mesh::write_glb(dir.file("grid.glb"), s, "the grid");

  const tinygltf::Model model = load_glb(dir.file("grid.glb"));
  REQUIRE(model.meshes.size() == 1);
  const auto& prim = model.meshes[0].primitives[0];
  // 25 positions, the 5 of the seam column split in two: 30 vertices.
  const int position = prim.attributes.at("POSITION");
  CHECK(model.accessors[std::size_t(position)].count == 30);
  CHECK(model.accessors[std::size_t(prim.attributes.at("TANGENT"))].count == 30);
  CHECK(model.accessors[std::size_t(prim.indices)].count == 3 * s.mesh.triangles.size());
  REQUIRE(prim.targets.size() == 2);
  const auto& names = model.meshes[0].extras.Get("targetNames");
  REQUIRE(names.ArrayLen() == 2);
  CHECK(names.Get(0).Get<std::string>() == "bulge");
  CHECK(names.Get(1).Get<std::string>() == "shear");
  // The bulge's differences: at the centre vertex (0, 0) it is 0.3 up.
  const auto base = accessor_values<float>(model, position);
  const auto bulge = accessor_values<float>(model, prim.targets[0].at("POSITION"));
  bool centre = false;
  for (std::size_t v = 0; v < base.size() / 3; ++v)
    if (std::abs(base[3 * v]) < 1e-6 && std::abs(base[3 * v + 1]) < 1e-6) {
      CHECK(bulge[3 * v + 2] == doctest::Approx(0.3));
      centre = true;
    }
  CHECK(centre);
  // UVs with glTF's origin at the top left; tangents unit, signs +-1.
  const auto uv = accessor_values<float>(model, prim.attributes.at("TEXCOORD_0"));
  const auto tangents = accessor_values<float>(model, prim.attributes.at("TANGENT"));
  for (std::size_t v = 0; v < 30; ++v) {
    const double y = base[3 * v + 1];
    CHECK(uv[2 * v + 1] == doctest::Approx(1 - (y + 1) / 2).epsilon(1e-6));
    const double l =
        std::sqrt(tangents[4 * v] * tangents[4 * v] + tangents[4 * v + 1] * tangents[4 * v + 1] +
                  tangents[4 * v + 2] * tangents[4 * v + 2]);
    CHECK(l == doctest::Approx(1).epsilon(1e-6));
    CHECK(std::abs(tangents[4 * v + 3]) == 1.0f);
  }
  // The animation: 3 keys of 2 weights on node 0's weights.
  REQUIRE(model.animations.size() == 1);
  const auto& anim = model.animations[0];
  CHECK(anim.channels[0].target_path == "weights");
  CHECK(anim.channels[0].target_node == 0);
  const auto times = accessor_values<float>(model, anim.samplers[0].input);
  const auto weights = accessor_values<float>(model, anim.samplers[0].output);
  REQUIRE(times.size() == 3);
  CHECK(times[2] == doctest::Approx(2.0 / 30));
  REQUIRE(weights.size() == 6);
  CHECK(weights[3] == 0.5f);
  CHECK(model.materials[0].normalTexture.index == 0);
  CHECK(model.images[0].uri == "normal.png");

  // furrow's own reader takes it back: the same positions (the seam's split vertices one
  // again, so the surface is whole: its triangles' corners as the grid's) and OBJ-convention UVs.
  const mesh::Mesh back = mesh::read_mesh(dir.file("grid.glb"));
  CHECK(back.triangles.size() == s.mesh.triangles.size());
  CHECK(back.positions.size() == s.mesh.positions.size());
  bool same_corners = true;
  for (std::size_t t = 0; t < back.triangles.size(); ++t)
    for (std::size_t k = 0; k < 3; ++k)
      same_corners = same_corners && back.positions[back.triangles[t][k]] ==
                                         s.mesh.positions[s.mesh.triangles[t][k]];
  CHECK(same_corners);
  CHECK(back.triangle_uvs.size() == back.triangles.size());
  CHECK(back.uvs.size() == 30);  // the seam's corners keep their own UVs
  CHECK(back.uvs[back.triangle_uvs[0][0]][1] ==
        doctest::Approx(s.mesh.uvs[s.mesh.triangle_uvs[0][0]][1]).epsilon(1e-6));
}

TEST_CASE("glTF out: a UDIM layout is a primitive per tile, its UVs in 0-1, its own material") {
  test::ScratchDir dir;
  mesh::GltfScene s = grid_scene();
  // The seam's right half moves to tile 1002 (u + 1).
  for (std::size_t i = 25; i < s.mesh.uvs.size(); ++i) s.mesh.uvs[i][0] += 1;
  s.tangents = mesh::mikktspace_tangents(s.mesh);
  mesh::write_glb(dir.file("udim.glb"), s, "the grid");
  const tinygltf::Model model = load_glb(dir.file("udim.glb"));
  const auto& prims = model.meshes[0].primitives;
  REQUIRE(prims.size() == 2);
  std::size_t triangles = 0;
  for (const auto& p : prims) {
    triangles += model.accessors[std::size_t(p.indices)].count / 3;
    CHECK(p.targets.size() == 2);
    for (float u : accessor_values<float>(model, p.attributes.at("TEXCOORD_0"))) {
      CHECK(u >= -1e-6f);
      CHECK(u <= 1 + 1e-6f);
    }
  }
  CHECK(triangles == s.mesh.triangles.size());
  CHECK(model.materials[std::size_t(prims[0].material)].normalTexture.index == 0);
  CHECK(model.materials[std::size_t(prims[1].material)].normalTexture.index == -1);
}

TEST_CASE("glTF out: a scene that disagrees with itself is refused, nothing written") {
  test::ScratchDir dir;
  const auto refused = [&](mesh::GltfScene s, const char* part) {
    std::string e;
    try {
      mesh::write_glb(dir.file("bad.glb"), s, "the scene");
    } catch (const InputError& x) {
      e = x.what();
    }
    CHECK_MESSAGE(e.find(part) != std::string::npos, e);
    CHECK(!std::filesystem::exists(dir.file("bad.glb")));
  };
  mesh::GltfScene s = grid_scene();
  s.target_positions[1].pop_back();
  refused(s, "morph target shear has 24 positions, expected 25");
  s = grid_scene();
  s.times[2] = s.times[1];
  refused(s, "expected increasing finite seconds");
  s = grid_scene();
  s.weights[1].push_back(1);
  refused(s, "animation key 1 has 3 weights, expected one per morph target (2)");
  s = grid_scene();
  s.normal_textures[1001] = "../normal.png";
  refused(s, "expected a file name beside it");
  s = grid_scene();
  s.tangents.pop_back();
  refused(s, "tangents, expected one per corner");
}
