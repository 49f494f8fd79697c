#include <doctest/doctest.h>

#include <cmath>

#include "furrow/error.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/transfer.hpp"
#include "ict_neutral.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {

// Details of one expression made here: the neutral and the expression baked in the atlas at
// `size`, then extracted.
pipeline::DetailMaps details_of(const ops::Target& target, const mesh::Correspondence& neutral_c,
                                const mesh::Mesh& expression, const mesh::FaceTemplate& t,
                                int size) {
  mesh::BakeOptions bo;
  bo.size = size;
  const auto n = mesh::bake(neutral_c, t, bo, "neutral");
  const auto e =
      mesh::bake(mesh::correspond_like(expression, neutral_c, "expression"), t, bo, "expression");
  pipeline::ExtractOptions eo;
  const auto s0 = pipeline::build_scales(target, n.normal, &n.support, eo);
  const auto si = pipeline::build_scales(target, e.normal, &e.support, eo);
  return pipeline::extract_expression(target, s0, si, eo);
}

}  // namespace

TEST_CASE(
    "transfer: weight 0 leaves the target as it is, weight 1 moves it and turns its normals") {
  const auto ict_neutral = test::ict_neutral_or_skip();
  if (!ict_neutral) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const std::string& ict = ict_neutral->dir;
  const mesh::Mesh& e0 = ict_neutral->mesh;
  const auto& c0 = ict_neutral->atlas;
  const mesh::Mesh smile = mesh::read_mesh(ict + "/mouthSmile_L.obj");
  const ops::Target target(test::cpu_runtime());
  auto d = details_of(target, c0, smile, t, 128);
  // The target is identity000, through its shared topology.
  const mesh::Mesh id0 = mesh::read_mesh(ict + "/identity000.obj");
  const auto c1 = mesh::correspond_like(id0, c0, "identity000");
  const auto sources = [&](std::vector<pipeline::ExampleExpression> e) {
    return pipeline::TransferSources{&t, &e0, &c0, std::move(e), &id0, &c1};
  };
  const auto setup = pipeline::prepare_transfer(sources({{"smile", d, "smile.exr", smile}}));
  CHECK(setup.shared_topology);
  pipeline::TransferOptions o;
  const auto still = pipeline::transfer_frame(target, setup, {0.0f}, o);
  double moved = 0;
  for (std::size_t v = 0; v < id0.positions.size(); ++v)
    moved = std::max(moved, mesh::length(mesh::operator-(still.deformed[v], id0.positions[v])));
  CHECK(moved < 1e-6);
  CHECK(test::max_abs_diff(still.normal_atlas, still.large_scale_atlas) < 1e-5);
  REQUIRE_FALSE(still.normal_own.empty());
  {
    // At weight 0 the own-UV map is the target's own shading: in tangent space under its own
    // normals, straight up, over the skin too (ICT's eyes and teeth share the skin's UV space;
    // the skin must win there, or the map is made against the wrong triangles).
    const mesh::Mesh written = pipeline::deformed_mesh(id0, still.deformed);
    const auto ts =
        mesh::tangent_space_map(written, mesh::mikktspace_tangents(written), still.normal_own,
                                mesh::GreenAxis::y_up, 0, "id0", &setup.skin);
    std::size_t flat = 0, total = 0;
    for (int y = 0; y < ts.height(); ++y)
      for (int x = 0; x < ts.width(); ++x) {
        if (ts.get(x, y, 3) < 1) continue;
        ++total;
        flat += ts.get(x, y, 2) > std::cos(5 * 3.14159265 / 180);
      }
    MESSAGE("weight 0, tangent space within 5 deg of straight up: " << flat << " of " << total);
    CHECK(double(flat) > 0.95 * double(total));
  }
  const auto smiling = pipeline::transfer_frame(target, setup, {1.0f}, o);
  double lip = 0;
  for (std::size_t v = 0; v < id0.positions.size(); ++v)
    lip = std::max(lip, mesh::length(mesh::operator-(smiling.deformed[v], id0.positions[v])));
  MESSAGE("smile on identity000: largest motion " << 10 * lip << " mm");
  CHECK(lip > 0.5);  // centimetres: the mouth corner moves
  // Region weights: every region at the frame's weight is the frame itself (the feathered
  // region weights sum to 1); an unknown region or expression is refused.
  pipeline::TransferOptions everywhere;
  for (const auto& region : t.regions()) everywhere.region_weights[region]["smile"] = 1.0f;
  const auto same = pipeline::transfer_frame(target, setup, {1.0f}, everywhere);
  CHECK(test::max_abs_diff(same.normal_atlas, smiling.normal_atlas) < 1e-4);
  pipeline::TransferOptions unknown;
  unknown.region_weights["ears"]["smile"] = 1.0f;
  CHECK_THROWS_AS(pipeline::transfer_frame(target, setup, {1.0f}, unknown), InputError);
  pipeline::TransferOptions stranger;
  stranger.region_weights["mouth"]["frown"] = 1.0f;
  CHECK_THROWS_AS(pipeline::transfer_frame(target, setup, {1.0f}, stranger), InputError);
  // Detail maps of another size are refused naming the file.
  auto small = details_of(target, c0, smile, t, 64);
  CHECK_THROWS_AS(pipeline::prepare_transfer(sources(
                      {{"smile", d, "smile.exr", smile}, {"small", small, "small.exr", smile}})),
                  InputError);
}
