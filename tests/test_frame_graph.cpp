#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "furrow/graph/executor.hpp"
#include "furrow/mesh/mikktspace.hpp"
#include "furrow/pipeline/frame_graph.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/transfer.hpp"
#include "test_support.hpp"
#include "transfer_fixtures.hpp"

using namespace furrow;

namespace {

// A frame as render_sequence made it before its compute became one graph: transfer_frame, then
// prepare_frame. `mesh` and `tangents` as frame_in_one_graph takes them.
pipeline::PreparedFrame one_call_at_a_time(
    const ops::Target& target, const pipeline::TransferSetup& setup, const std::vector<float>& w,
    pipeline::TransferOptions to, const pipeline::FrameOutputOptions& out,
    const pipeline::CaptureFrame* capture, mesh::Mesh mesh, std::vector<mesh::Tangent> tangents) {
  to.own_uv_map_only = true;
  auto r = pipeline::transfer_frame(target, setup, w, to, capture);
  r.large_scale_atlas = map::Map();
  r.large_scale_own = map::Map();
  r.normal_atlas = map::Map();
  return pipeline::prepare_frame(setup.target, r, out, &setup.skin, std::move(mesh),
                                 std::move(tangents));
}

// Both ways, and their files' maps compared bit for bit.
void same_frame(const ops::Target& target, const pipeline::TransferSetup& setup,
                const std::vector<float>& w, const pipeline::TransferOptions& to,
                const pipeline::FrameOutputOptions& out,
                const pipeline::CaptureFrame* capture = nullptr) {
  mesh::Mesh m =
      pipeline::deformed_mesh(setup.target, pipeline::frame_positions(setup, w, capture));
  std::vector<mesh::Tangent> tangents;
  if (out.tangents == pipeline::TangentBasis::frame) tangents = mesh::mikktspace_tangents(m);
  const auto reference = one_call_at_a_time(target, setup, w, to, out, capture, m, tangents);
  auto in_graph = m;
  auto graph_tangents = tangents;
  auto one =
      pipeline::frame_in_one_graph(target, setup, w, to, out, capture, in_graph, graph_tangents);
  REQUIRE(one.has_value());
  CHECK(in_graph.positions.empty());  // taken
  CHECK(one->tiled == reference.tiled);
  CHECK(one->mesh.positions == reference.mesh.positions);
  CHECK(one->mesh.normals == reference.mesh.normals);
  REQUIRE(one->tiles.size() == reference.tiles.size());
  for (std::size_t k = 0; k < reference.tiles.size(); ++k) {
    CAPTURE(reference.tiles[k].tile);
    CHECK(one->tiles[k].tile == reference.tiles[k].tile);
    CHECK(one->tiles[k].normal.precision() == reference.tiles[k].normal.precision());
    CHECK(test::max_abs_diff(one->tiles[k].normal, reference.tiles[k].normal) == 0.0);
    CHECK(one->tiles[k].tangent_space.empty() == reference.tiles[k].tangent_space.empty());
    if (!reference.tiles[k].tangent_space.empty())
      CHECK(test::max_abs_diff(one->tiles[k].tangent_space, reference.tiles[k].tangent_space) ==
            0.0);
  }
}

// The frames of these tests: own-UV maps of 64, the output as render_sequence sets it.
pipeline::TransferOptions options_64() {
  pipeline::TransferOptions to;
  to.own_size = 64;
  return to;
}
pipeline::FrameOutputOptions output_on(const ops::Target& target,
                                       const pipeline::TransferOptions& to) {
  pipeline::FrameOutputOptions out;
  out.padding = to.padding;
  out.device = &target;
  return out;
}

}  // namespace

TEST_CASE("a frame's one graph gives the bytes of its ops one call at a time") {
  const auto faces = test::smile_onto_identity();
  if (!faces) return;
  graph::ExecutorOptions eo;
  eo.trace = true;
  graph::Executor ex({&test::cpu_runtime()}, eo);
  const ops::Target target(ex);
  const auto setup = faces->setup(target, 64);
  pipeline::TransferOptions to = options_64();
  pipeline::FrameOutputOptions out = output_on(target, to);
  SUBCASE("a frame, every UDIM tile of identity000") {
    same_frame(target, setup, {0.8f}, to, out);
  }
  SUBCASE("a frame without details: the large scale as it is") {
    same_frame(target, setup, {0.0f}, to, out);
  }
  SUBCASE("region weights and gains") {
    to.region_weights["mouth"]["smile"] = 0.3f;
    to.gains = {1.0f, 1.5f, 0.7f};
    same_frame(target, setup, {0.8f}, to, out);
  }
  SUBCASE("half storage on the device") {
    to.numerics.storage = map::Precision::f16;
    same_frame(target, setup, {0.6f}, to, out);
  }
  SUBCASE("some UDIM tiles, 1001 not among them") {
    to.udim_tiles = {1004, 1007};
    same_frame(target, setup, {0.8f}, to, out);
  }
  SUBCASE("the bind pose's tangents, Y- (DirectX)") {
    out.tangents = pipeline::TangentBasis::bind_pose;
    out.green = mesh::GreenAxis::y_down;
    out.bind_pose_tangents = std::make_shared<const std::vector<mesh::Tangent>>(
        pipeline::bind_pose_tangents(setup.target));
    same_frame(target, setup, {0.8f}, to, out);
  }
  SUBCASE("no tangent-space map, float maps for previews") {
    out.tangent_space = false;
    out.previews = true;
    same_frame(target, setup, {0.8f}, to, out);
  }
  SUBCASE("a capture frame turned by its head") {
    pipeline::CaptureFrame c;
    c.unposed = pipeline::frame_positions(setup, {0.7f});
    const double a = 0.3;  // about y
    c.head.rotation = {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
    c.head.translation = {1, 2, 3};
    same_frame(target, setup, {0.7f}, to, out, &c);
  }
  SUBCASE("the schedule changes nothing: small tiles, bands of a few rows") {
    to.schedule = ops::Schedule{64, 16, 1};
    same_frame(target, setup, {0.8f}, to, out);
  }
  SUBCASE("the device tasks are in the graph: the gather, the resampling, the tangent space") {
    same_frame(target, setup, {0.8f}, to, out);
    std::size_t gathers = 0, resamples = 0, encodes = 0;
    for (const auto& e : ex.totals().trace) {
      if (e.track.rfind("device", 0) != 0) continue;
      gathers += e.name == "gather the normals";
      resamples += e.name == "resample into the own UVs";
      encodes += e.name == "the tangent-space map";
    }
    // Both ways: one atlas gather each, and per tile of the 7 one resampling and one encoding.
    CHECK(gathers == 2);
    CHECK(resamples == 14);
    CHECK(encodes == 14);
  }
}

TEST_CASE("a frame goes one op at a time where one graph does not apply, having run nothing") {
  const auto faces = test::smile_onto_identity();
  if (!faces) return;
  const ops::Target target(test::cpu_runtime());
  const auto setup = faces->setup(target, 64);
  const pipeline::TransferOptions to = options_64();
  const pipeline::FrameOutputOptions out = output_on(target, to);
  const std::vector<float> w{0.5f};
  mesh::Mesh m = pipeline::deformed_mesh(setup.target, pipeline::frame_positions(setup, w));
  std::vector<mesh::Tangent> tangents = mesh::mikktspace_tangents(m);
  const auto kept = m.positions;
  const auto not_made = [&](const pipeline::TransferOptions& o,
                            const pipeline::FrameOutputOptions& fo, const ops::Target& on) {
    const auto r = pipeline::frame_in_one_graph(on, setup, w, o, fo, nullptr, m, tangents);
    CHECK_FALSE(r.has_value());
    CHECK(m.positions == kept);  // left as they were
    CHECK(tangents.size() == 3 * m.triangles.size());
  };
  auto reference = to;
  reference.reference = true;
  not_made(reference, out, target);
  auto host = to;
  host.host_gathers = true;
  not_made(host, out, target);
  auto no_device = out;
  no_device.device = nullptr;
  not_made(to, no_device, target);
  auto other_padding = out;
  other_padding.padding = 2;
  not_made(to, other_padding, target);
  // A device without the host's memory and a budget that holds no whole map's gather.
  const char* zero_copy = std::getenv("FURROW_ZERO_COPY");
  const std::string saved = zero_copy ? zero_copy : "";
  setenv("FURROW_ZERO_COPY", "0", 1);
  graph::Executor small({&test::cpu_runtime()}, {std::size_t(256) << 10});
  const ops::Target tight(small);
  not_made(to, out, tight);
  CHECK(small.totals().tasks_done == 0);
  if (zero_copy)
    setenv("FURROW_ZERO_COPY", saved.c_str(), 1);
  else
    unsetenv("FURROW_ZERO_COPY");
  // Bad weights are refused as transfer_frame refuses them.
  CHECK_THROWS_AS(
      pipeline::frame_in_one_graph(target, setup, {500.0f}, to, out, nullptr, m, tangents),
      InputError);
}
