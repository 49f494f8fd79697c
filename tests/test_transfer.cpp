#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/graph/trace.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/mesh/udim.hpp"
#include "furrow/pipeline/detail_file.hpp"
#include "furrow/pipeline/examples.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/render.hpp"
#include "furrow/pipeline/sparse_details.hpp"
#include "furrow/pipeline/transfer.hpp"
#include "ict_neutral.hpp"
#include "test_support.hpp"
#include "transfer_fixtures.hpp"

using namespace furrow;
using test::details_of;
using test::folder_bytes;
using test::smile_onto_identity;
using test::smile_take;

namespace {
// The largest angle in degrees between the normals (xyz) of two maps, over texels where both
// have a normal; and whether their 4th channels (supports) agree everywhere.
double angle_deg(const mesh::Vec3& u, const mesh::Vec3& v) {
  return std::atan2(mesh::length(mesh::cross(u, v)), mesh::dot(u, v)) * 180.0 / 3.14159265358979;
}
double max_normal_deg(const map::Map& a, const map::Map& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.texel_count(); ++i) {
    const mesh::Vec3 u{a.get(4 * i), a.get(4 * i + 1), a.get(4 * i + 2)},
        v{b.get(4 * i), b.get(4 * i + 1), b.get(4 * i + 2)};
    if (mesh::length(u) == 0 && mesh::length(v) == 0) continue;
    worst = std::max(worst, angle_deg(u, v));
  }
  return worst;
}
bool same_support(const map::Map& a, const map::Map& b) {
  for (std::size_t i = 0; i < a.texel_count(); ++i)
    if (a.get(4 * i + 3) != b.get(4 * i + 3)) return false;
  return true;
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
  // At weight 0 the own-UV map is the own normals bit for bit (docs/method.md 4.2: the details'
  // rotation is resampled, not the normals), through the binding and corresponding anew.
  CHECK(test::max_abs_diff(still.normal_own, still.large_scale_own) == 0.0);
  {
    pipeline::TransferOptions anew;
    anew.reference = true;
    const auto ref = pipeline::transfer_frame(target, setup, {0.0f}, anew);
    CHECK(test::max_abs_diff(ref.normal_own, ref.large_scale_own) == 0.0);
    CHECK(max_normal_deg(ref.normal_own, still.normal_own) < 1e-4);
  }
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
  {
    // An active expression whose details turn nothing (a gain of 0 at every scale: its rotation
    // is the identity wherever the atlas has the surface): the rotation is made, resampled and
    // applied, and the own-UV map is still the own normals bit for bit, the frame's own shading
    // at folds too (docs/method.md 4.2). Through the binding on the device, on the host, and
    // corresponding anew.
    pipeline::TransferOptions still_gain;
    still_gain.gains.assign(d.scale_count(), 0.0f);
    graph::ExecutorOptions traced;
    traced.trace = true;
    graph::Executor ex({&test::cpu_runtime()}, traced);
    const auto turned_none = pipeline::transfer_frame(ex, setup, {1.0f}, still_gain);
    const auto& trace = ex.totals().trace;
    CHECK(std::any_of(trace.begin(), trace.end(), [](const graph::TraceEvent& e) {
      return e.name == "resample into the own UVs";
    }));
    CHECK(test::max_abs_diff(turned_none.normal_own, turned_none.large_scale_own) == 0.0);
    CHECK(test::max_abs_diff(turned_none.normal_atlas, turned_none.large_scale_atlas) < 1e-6);
    for (const bool host : {true, false}) {
      pipeline::TransferOptions other = still_gain;
      (host ? other.host_gathers : other.reference) = true;
      const auto r = pipeline::transfer_frame(target, setup, {1.0f}, other);
      CHECK(test::max_abs_diff(r.normal_own, r.large_scale_own) == 0.0);
    }
  }
  {
    // In the own UVs the details turn the own normals by no more than they turn the atlas's:
    // the large scale stays the own bake's.
    const auto turned = [](const map::Map& a, const map::Map& b) {
      double worst = 0;
      for (std::size_t i = 0; i < a.texel_count(); ++i) {
        if (!(b.get(4 * i + 3) > 0)) continue;
        const mesh::Vec3 u{a.get(4 * i), a.get(4 * i + 1), a.get(4 * i + 2)},
            v{b.get(4 * i), b.get(4 * i + 1), b.get(4 * i + 2)};
        if (mesh::length(u) > 0 && mesh::length(v) > 0) worst = std::max(worst, angle_deg(u, v));
      }
      return worst;
    };
    const double atlas_deg = turned(smiling.normal_atlas, smiling.large_scale_atlas);
    const double own_deg = turned(smiling.normal_own, smiling.large_scale_own);
    MESSAGE("smile: the details turn the atlas normals by up to "
            << atlas_deg << " degrees, the own ones by " << own_deg);
    CHECK(atlas_deg > 1.0);
    CHECK(own_deg > 0.5 * atlas_deg);
    CHECK(own_deg <= atlas_deg + 1e-3);
  }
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

TEST_CASE("frames through the target's binding agree with corresponding and baking it anew") {
  const auto ict_neutral = test::ict_neutral_or_skip();
  if (!ict_neutral) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const std::string& ict = ict_neutral->dir;
  const mesh::Mesh& e0 = ict_neutral->mesh;
  const auto& c0 = ict_neutral->atlas;
  const mesh::Mesh smile = mesh::read_mesh(ict + "/mouthSmile_L.obj");
  const mesh::Mesh blink = mesh::read_mesh(ict + "/eyeBlink_L.obj");
  const ops::Target target(test::cpu_runtime());
  const mesh::Mesh id0 = mesh::read_mesh(ict + "/identity000.obj");
  const auto c1 = mesh::correspond_like(id0, c0, "identity000");
  const auto setup = pipeline::prepare_transfer(
      {&t,
       &e0,
       &c0,
       {{"smile", details_of(target, c0, smile, t, 128), "smile.exr", smile},
        {"blink", details_of(target, c0, blink, t, 128), "blink.exr", blink}},
       &id0,
       &c1});
  pipeline::TransferOptions bound, anew;
  bound.own_size = anew.own_size = 96;
  anew.reference = true;
  for (const auto& weights : {std::vector<float>{1.0f, 0.0f}, std::vector<float>{0.6f, 0.9f}}) {
    const auto a = pipeline::transfer_frame(target, setup, weights, bound);
    const auto b = pipeline::transfer_frame(target, setup, weights, anew);
    CAPTURE(weights[0]);
    MESSAGE("bound vs anew: atlas " << max_normal_deg(a.normal_atlas, b.normal_atlas)
                                    << " deg, own UVs "
                                    << max_normal_deg(a.normal_own, b.normal_own) << " deg");
    CHECK(max_normal_deg(a.large_scale_atlas, b.large_scale_atlas) < 1e-4);
    CHECK(max_normal_deg(a.normal_atlas, b.normal_atlas) < 1e-4);
    CHECK(max_normal_deg(a.large_scale_own, b.large_scale_own) < 1e-4);
    CHECK(max_normal_deg(a.normal_own, b.normal_own) < 1e-4);
    CHECK(same_support(a.normal_atlas, b.normal_atlas));
    CHECK(same_support(a.normal_own, b.normal_own));
    CHECK(a.deformed == b.deformed);
  }
  // Region weights and gains, through the chains and through the ops one by one.
  pipeline::TransferOptions regional = bound;
  regional.region_weights["mouth"]["smile"] = 0.3f;
  regional.region_weights["brow"]["blink"] = 1.2f;
  regional.gains = {1.0f, 1.5f, 0.7f};
  pipeline::TransferOptions regional_anew = regional;
  regional_anew.reference = true;
  const std::vector<float> w{0.8f, 0.4f};
  const auto a = pipeline::transfer_frame(target, setup, w, regional);
  const auto b = pipeline::transfer_frame(target, setup, w, regional_anew);
  CHECK(max_normal_deg(a.normal_atlas, b.normal_atlas) < 1e-4);
  CHECK(max_normal_deg(a.normal_own, b.normal_own) < 1e-4);
  // Details taken against the large scale (the coarsest scale carried by N_0, so that the
  // frame does not blur for it) beside details that are not: the bound frame still agrees with
  // the reference, alone and mixed.
  {
    auto against = details_of(target, c0, smile, t, 128);
    against.attributes["furrow.large_scale"] = "smoothed";
    const auto mixed = pipeline::prepare_transfer(
        {&t,
         &e0,
         &c0,
         {{"smile", std::move(against), "smile.exr", smile},
          {"blink", details_of(target, c0, blink, t, 128), "blink.exr", blink}},
         &id0,
         &c1});
    for (const auto& weights : {std::vector<float>{1.0f, 0.0f}, std::vector<float>{0.6f, 0.9f}}) {
      CAPTURE(weights[1]);
      const auto a = pipeline::transfer_frame(target, mixed, weights, bound);
      const auto b = pipeline::transfer_frame(target, mixed, weights, anew);
      CHECK(max_normal_deg(a.normal_atlas, b.normal_atlas) < 1e-4);
      CHECK(max_normal_deg(a.normal_own, b.normal_own) < 1e-4);
      // The large scale's carry differs from the blurred normals' where the details move.
      const auto plain = pipeline::transfer_frame(target, setup, weights, bound);
      CHECK(max_normal_deg(a.normal_atlas, plain.normal_atlas) > 1e-3);
    }
  }
  // Bound once, by the first frame, for every later one with the same sizes: one binding
  // without the region weights, one with them.
  CHECK(setup.bindings->by_key.size() == 2);
  // The details' chains in bands under a small memory budget: the same bytes.
  graph::Executor small({&test::cpu_runtime()}, {std::size_t(2) << 20});
  const auto banded = pipeline::transfer_frame(small, setup, w, regional);
  CHECK(test::max_abs_diff(banded.normal_atlas, a.normal_atlas) == 0.0);
  CHECK(test::max_abs_diff(banded.normal_own, a.normal_own) == 0.0);
  CHECK(small.totals().max_groups_in_flight >= 1);
  CHECK(small.totals().groups_per_device.at(0) > 1);
  // Where a device's memory budget holds the chains and the atlas's gather but not the whole
  // own-UV maps (zero copy off: the tables and maps are the device's own; own maps of 256), the
  // host completes the own-UV map instead; with the default budget the device does.
  {
    const char* zero_copy = std::getenv("FURROW_ZERO_COPY");
    const std::string saved = zero_copy ? zero_copy : "";
    setenv("FURROW_ZERO_COPY", "0", 1);
    const auto on_device = [](const graph::Executor& ex, const char* task) {
      const auto& trace = ex.totals().trace;
      return std::any_of(trace.begin(), trace.end(), [&](const graph::TraceEvent& e) {
        return e.name == task && e.track.rfind("device", 0) == 0;
      });
    };
    pipeline::TransferOptions large_own = regional;
    large_own.own_size = 256;
    pipeline::TransferOptions on_host = large_own;
    on_host.host_gathers = true;
    graph::ExecutorOptions tight;
    tight.memory_budget = std::size_t(2) << 20;
    tight.trace = true;
    graph::Executor small_budget({&test::cpu_runtime()}, tight);
    const auto fallback = pipeline::transfer_frame(small_budget, setup, w, large_own);
    CHECK(on_device(small_budget, "gather the normals"));
    // (The resampling alone, one own-UV map and its table, may fit.)
    CHECK_FALSE(on_device(small_budget, "the own normals turned by the details"));
    graph::ExecutorOptions roomy;
    roomy.trace = true;
    graph::Executor default_budget({&test::cpu_runtime()}, roomy);
    const auto device = pipeline::transfer_frame(default_budget, setup, w, large_own);
    CHECK(on_device(default_budget, "resample into the own UVs"));
    CHECK(on_device(default_budget, "the own normals turned by the details"));
    const auto host = pipeline::transfer_frame(default_budget, setup, w, on_host);
    CHECK(max_normal_deg(fallback.normal_own, host.normal_own) < 1e-4);
    CHECK(max_normal_deg(device.normal_own, host.normal_own) < 1e-4);
    CHECK(same_support(fallback.normal_own, device.normal_own));
    if (zero_copy)
      setenv("FURROW_ZERO_COPY", saved.c_str(), 1);
    else
      unsetenv("FURROW_ZERO_COPY");
  }
  // Nor does the schedule change a bit: small tiles (bands of 32 rows), other work-groups.
  for (const ops::Schedule sc : {ops::Schedule{64, 16, 1}, ops::Schedule{128, 0, 16}}) {
    pipeline::TransferOptions scheduled = regional;
    scheduled.schedule = sc;
    const auto other = pipeline::transfer_frame(target, setup, w, scheduled);
    CHECK(test::max_abs_diff(other.normal_atlas, a.normal_atlas) == 0.0);
    CHECK(test::max_abs_diff(other.normal_own, a.normal_own) == 0.0);
  }
}

// Run by ctest with POCL_DEVICES="pthread pthread" (tests/CMakeLists.txt).
TEST_CASE("two devices make a bound frame's bytes and a take's files as one") {
  const auto cpus = test::two_cpu_devices();
  if (cpus.empty()) return;
  const auto faces = smile_onto_identity();
  if (!faces) return;
  const mesh::FaceTemplate& t = faces->t;
  const mesh::Mesh &e0 = faces->ict->mesh, &smile = faces->smile, &id0 = faces->id0;
  const mesh::Correspondence &c0 = faces->ict->atlas, &c1 = faces->c1;
  opencl::Runtime a(cpus[0], ""), b(cpus[1], "");
  // Bands of a few rows each, so that both devices take some.
  graph::Executor one({&a}, {std::size_t(1) << 20}), two({&a, &b}, {std::size_t(1) << 20});
  const auto setup = pipeline::prepare_transfer(
      {&t,
       &e0,
       &c0,
       {{"smile", details_of(one, c0, smile, t, 128), "smile.exr", smile}},
       &id0,
       &c1});
  pipeline::TransferOptions o;
  o.own_size = 96;
  const auto x = pipeline::transfer_frame(one, setup, {0.7f}, o);
  const auto y = pipeline::transfer_frame(two, setup, {0.7f}, o);
  CHECK(two.totals().groups_per_device.at(1) > 0);
  CHECK(test::max_abs_diff(x.normal_atlas, y.normal_atlas) == 0.0);
  CHECK(test::max_abs_diff(x.normal_own, y.normal_own) == 0.0);
  // A take: its frames spread over both devices, each frame wholly on one (frame i on device
  // i mod 2, two computed at once), the files the same bytes.
  const auto take = smile_take(4, 0.25f);
  const test::ScratchDir dir;
  pipeline::RenderOptions ro;
  ro.transfer.own_size = 96;
  ro.out_dir = dir.file("one");
  pipeline::render_sequence(one, setup, take, ro);
  ro.out_dir = dir.file("two");
  const auto before = two.totals().groups_per_device;
  pipeline::render_sequence(two, setup, take, ro);
  CHECK(folder_bytes(dir.file("one")) == folder_bytes(dir.file("two")));
  CHECK(two.totals().groups_per_device.at(0) > before.at(0));
  CHECK(two.totals().groups_per_device.at(1) > before.at(1));
  // A take of one frame stays on device 0, though its bands would fit both devices' budgets.
  const auto first = two.totals().groups_per_device;
  ro.out_dir = dir.file("single");
  pipeline::render_sequence(two, setup, smile_take(1, 0.7f), ro);
  CHECK(two.totals().groups_per_device.at(0) > first.at(0) + 1);
  CHECK(two.totals().groups_per_device.at(1) == first.at(1));
}

TEST_CASE("a take's files are the same bytes for any frames in flight, a cancelled take says so") {
  const auto faces = smile_onto_identity();
  if (!faces) return;
  const ops::Target target(test::cpu_runtime());
  const auto setup = faces->setup(target, 64);
  const auto take = smile_take(5, 0.2f);
  const test::ScratchDir dir;
  std::vector<std::map<std::string, std::string>> made;
  for (int in_flight : {1, 2, 4}) {
    pipeline::RenderOptions ro;
    ro.transfer.own_size = 64;
    ro.output.previews = true;
    ro.frames_in_flight = in_flight;
    ro.out_dir = dir.file("k" + std::to_string(in_flight));
    std::vector<std::size_t> progress;
    pipeline::render_sequence(
        target, setup, take, ro,
        {[&](std::size_t done, std::size_t, const std::string&) { progress.push_back(done); },
         {},
         {}});
    CHECK(progress == std::vector<std::size_t>{0, 1, 2, 3, 4, 5});  // in order
    made.push_back(folder_bytes(ro.out_dir));
  }
  // weights.csv; per frame the mesh, and per UDIM tile of identity000 (7) 2 EXRs and 2 PNGs.
  CHECK(made[0].size() == 1 + 5 * (1 + 7 * 4));
  CHECK(made[0] == made[1]);
  CHECK(made[0] == made[2]);
  // Cancelled before the third frame's compute: exit code 6, frames 1 and 2 are written whole.
  pipeline::RenderOptions ro;
  ro.transfer.own_size = 64;
  ro.out_dir = dir.file("cancelled");
  int asked = 0;
  try {
    pipeline::render_sequence(target, setup, take, ro, {{}, [&] { return ++asked > 2; }, {}});
    FAIL("not cancelled");
  } catch (const Error& e) {
    CHECK(e.code() == ExitCode::cancelled);
    CHECK(std::string(e.what()).find("cancelled after") != std::string::npos);
  }
  const auto left = folder_bytes(ro.out_dir);
  CHECK(left.count("normal.1001.0002.exr") == 1);
  CHECK(left.count("normal.1001.0003.exr") == 0);
  CHECK(left.at("normal.1001.0002.exr") == folder_bytes(dir.file("k1")).at("normal.1001.0002.exr"));
}

TEST_CASE("a take onto a target without UVs writes its normal maps in the atlas layout") {
  // A take that wrote only meshes for such a target had lost its maps without a word.
  auto faces = smile_onto_identity();
  if (!faces) return;
  faces->id0.uvs.clear();
  faces->id0.triangle_uvs.clear();
  faces->c1 = mesh::correspond_like(faces->id0, faces->ict->atlas, "identity000 without UVs");
  const ops::Target target(test::cpu_runtime());
  const auto setup = faces->setup(target, 64);
  const test::ScratchDir dir;
  pipeline::RenderOptions ro;
  ro.transfer.own_size = 64;
  ro.out_dir = dir.file("take");
  std::vector<std::string> said;
  pipeline::render_sequence(target, setup, smile_take(2, 0.5f), ro,
                            {{}, {}, [&](const std::string& line) { said.push_back(line); }});
  const auto files = folder_bytes(ro.out_dir);
  CHECK(files.count("normal_atlas.0001.exr") == 1);
  CHECK(files.count("normal_atlas.0002.exr") == 1);
  CHECK(files.count("mesh.0002.obj") == 1);
  CHECK(std::none_of(files.begin(), files.end(),
                     [](const auto& f) { return f.first.rfind("normal.", 0) == 0; }));
  CHECK(std::any_of(said.begin(), said.end(), [](const std::string& l) {
    return l.find("the target has no UVs") != std::string::npos;
  }));
  // The frame's atlas map, as transfer_frame makes it, to the half file's rounding.
  const auto r = pipeline::transfer_frame(target, setup, {1.0f}, ro.transfer);
  const map::Map written = map::read_exr(dir.file("take/normal_atlas.0002.exr"));
  CHECK(written.width() == r.normal_atlas.width());
  CHECK(test::max_abs_diff(
            written,
            r.normal_atlas.converted(map::Precision::f16).converted(map::Precision::f32)) == 0.0);
}

TEST_CASE("tangent-space maps against the bind pose's tangents decode to the frame's normals") {
  const auto faces = smile_onto_identity();
  if (!faces) return;
  const ops::Target target(test::cpu_runtime());
  const auto setup = faces->setup(target, 128);
  pipeline::TransferOptions o;
  o.own_size = 128;
  const auto r = pipeline::transfer_frame(target, setup, {1.0f}, o);
  REQUIRE(r.binding);
  const test::ScratchDir dir;
  pipeline::FrameOutputOptions fo;
  fo.padding = o.padding;
  std::map<pipeline::TangentBasis, map::Map> maps;
  for (auto basis : {pipeline::TangentBasis::frame, pipeline::TangentBasis::bind_pose}) {
    fo.tangents = basis;
    const std::string out = dir.file(pipeline::tangent_basis_name(basis));
    pipeline::write_frame(out, 1, setup.target, r, fo, &setup.skin);
    maps[basis] = map::read_exr(out + "/normal_ts.1001.0001.exr");
  }
  // Decoded as an engine does, the bind pose's T with the frame's N (written with its mesh),
  // B = sign * cross(N, T): the frame's object-space normals, to half precision.
  const mesh::Mesh m = pipeline::deformed_mesh(setup.target, r.deformed);
  const auto bind = pipeline::bind_pose_tangents(setup.target);
  const auto& b = r.binding->own;
  double worst = 0, moved = 0;
  for (std::size_t k = 0; k < b.texel.size(); ++k) {
    const std::size_t i = b.texel[k];
    const auto& ts = maps[pipeline::TangentBasis::bind_pose];
    const auto& w = b.weight[k];
    const mesh::Vec3 n = mesh::decode_tangent_space(
        m, bind, b.triangle[k], {w[0], w[1], w[2]},
        {ts.get(4 * i), ts.get(4 * i + 1), ts.get(4 * i + 2)}, mesh::GreenAxis::y_up);
    const mesh::Vec3 want{r.normal_own.get(4 * i), r.normal_own.get(4 * i + 1),
                          r.normal_own.get(4 * i + 2)};
    worst = std::max(worst, std::atan2(mesh::length(mesh::cross(n, want)), mesh::dot(n, want)));
    const auto& f = maps[pipeline::TangentBasis::frame];
    moved = std::max(moved, double(std::abs(f.get(4 * i) - ts.get(4 * i))));
  }
  MESSAGE("bind pose: worst decoded angle " << worst * 180 / 3.14159265 << " deg; the maps differ "
                                            << "by up to " << moved);
  CHECK(worst * 180 / 3.14159265 < 0.1);
  CHECK(moved > 1e-3);  // the smile turns the mouth's tangents: the two bases differ there
  CHECK(pipeline::parse_tangent_basis("bind-pose") == pipeline::TangentBasis::bind_pose);
  CHECK_THROWS_AS(pipeline::parse_tangent_basis("rest"), InputError);
}

TEST_CASE("examples baked and extracted one at a time give the details of baking them all first") {
  const auto ict_neutral = test::ict_neutral_or_skip();
  if (!ict_neutral) return;
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const mesh::Mesh& e0 = ict_neutral->mesh;
  const auto& c0 = ict_neutral->atlas;
  const std::vector<std::string> names{"smile", "jaw"};
  const std::vector<mesh::Mesh> meshes{mesh::read_mesh(ict_neutral->dir + "/mouthSmile_L.obj"),
                                       mesh::read_mesh(ict_neutral->dir + "/jawOpen.obj")};
  const ops::Target target(test::cpu_runtime());
  mesh::BakeOptions bo;
  bo.size = 64;
  pipeline::ExtractOptions eo;
  const auto split = [&](double sigma) {
    return pipeline::split_examples(e0, c0, names, meshes, sigma, {});
  };
  auto baked = pipeline::bake_examples(t, c0, names, meshes, bo);
  CHECK(baked.neutral.region_weights.empty());  // baked for extraction only
  CHECK(baked.neutral.transfer.empty());
  const auto large = split(pipeline::coarsest_sigma(baked, eo));
  pipeline::bake_large_scale(baked, large, t, c0, bo);
  const auto all = pipeline::extract_details(target, baked, t, eo);
  const auto streamed = pipeline::bake_and_extract(target, t, c0, names, meshes, bo, eo, split);
  CHECK(streamed.large.record.attribute() == large.record.attribute());
  REQUIRE(streamed.details.size() == all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    // Held as the files hold them: logs, in half.
    const auto want = pipeline::in_precision(pipeline::as_logs(all[i]), map::Precision::f16);
    REQUIRE(streamed.details[i].details.size() == want.details.size());
    CHECK(streamed.details[i].form == pipeline::DetailForm::logs);
    for (std::size_t s = 0; s < want.details.size(); ++s) {
      CHECK(streamed.details[i].details[s].precision() == map::Precision::f16);
      CHECK(test::max_abs_diff(streamed.details[i].details[s], want.details[s]) == 0.0);
      CHECK(test::max_abs_diff(streamed.details[i].frames[s], want.frames[s]) == 0.0);
    }
    CHECK(streamed.details[i].attributes == want.attributes);
  }
}

TEST_CASE("a frame is the same from details extracted in the run as from their detail files") {
  const auto faces = smile_onto_identity();
  if (!faces) return;
  const mesh::FaceTemplate& t = faces->t;
  const mesh::Mesh &e0 = faces->ict->mesh, &smile = faces->smile, &id0 = faces->id0;
  const mesh::Correspondence &c0 = faces->ict->atlas, &c1 = faces->c1;
  const ops::Target target(test::cpu_runtime());
  const auto d = details_of(target, c0, smile, t, 64);
  const test::ScratchDir dir;
  pipeline::ExtractOptions eo;  // half files, as by default
  pipeline::write_detail_maps(dir.file("smile.exr"), d, eo);
  const auto read = pipeline::read_detail_maps(dir.file("smile.exr"), pipeline::DetailForm::logs);
  CHECK(read.stored_half);
  pipeline::TransferOptions o;
  o.own_size = 64;
  std::vector<pipeline::TransferResult> frames;
  for (auto* details : {&d, &read}) {
    pipeline::TransferSources s{&t, &e0, &c0, {{"smile", *details, "smile", smile}}, &id0, &c1};
    const auto setup = pipeline::prepare_transfer(std::move(s));
    CHECK(setup.details[0].sparse_details[0].precision() == map::Precision::f16);  // as the files
    frames.push_back(pipeline::transfer_frame(target, setup, {0.8f}, o));
  }
  CHECK(test::max_abs_diff(frames[0].normal_atlas, frames[1].normal_atlas) == 0.0);
  CHECK(test::max_abs_diff(frames[0].normal_own, frames[1].normal_own) == 0.0);
}

namespace {
// The largest angle in degrees between the normals (first 3 channels) of two maps, from the
// cross and dot products in double: exact near zero.
double max_normal_angle_deg(const map::Map& a, const map::Map& b) {
  double worst = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const double ax = a.get(x, y, 0), ay = a.get(x, y, 1), az = a.get(x, y, 2);
      const double bx = b.get(x, y, 0), by = b.get(x, y, 1), bz = b.get(x, y, 2);
      const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
      const double dot = ax * bx + ay * by + az * bz;
      if (ax * ax + ay * ay + az * az == 0 && bx * bx + by * by + bz * bz == 0) continue;
      worst = std::max(worst, std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), dot) * 180 / M_PI);
    }
  return worst;
}
}  // namespace

TEST_CASE("details held by tiles: bound 0 gives the same bytes, 1e-3 degrees stays within it") {
  const auto faces = smile_onto_identity();
  if (!faces) return;
  const ops::Target target(test::cpu_runtime());
  const auto d = details_of(target, faces->ict->atlas, faces->smile, faces->t, 128);
  auto setup_with = [&](double bound) {
    pipeline::TransferSources s{&faces->t,          &faces->ict->mesh,
                                &faces->ict->atlas, {{"smile", d, "smile.exr", faces->smile}},
                                &faces->id0,        &faces->c1};
    s.sparse_bound_degrees = bound;
    return pipeline::prepare_transfer(std::move(s));
  };
  const auto dense = setup_with(-1);
  auto exact = setup_with(0);
  CHECK(!dense.details[0].sparse());
  REQUIRE(exact.details[0].sparse());
  CHECK(exact.details[0].sparse_frames.size() == exact.details[0].sparse_details.size());
  // Tiles of 16 at 128 (64 a scale), so that the bound has tiles to drop.
  exact.details[0] = pipeline::sparse_details(pipeline::dense_details(dense.details[0]), 0.0, 16);
  auto bounded = dense;
  bounded.details[0] =
      pipeline::sparse_details(pipeline::dense_details(dense.details[0]), 1e-3, 16);
  const auto exact_tiles = pipeline::tile_count(exact.details[0]),
             bounded_tiles = pipeline::tile_count(bounded.details[0]);
  MESSAGE("tiles stored: exact zeros dropped ", exact_tiles.kept, " of ", exact_tiles.total,
          ", within 1e-3 degrees ", bounded_tiles.kept);
  CHECK(exact_tiles.kept < exact_tiles.total);  // off the support the details are zero
  CHECK(bounded_tiles.kept < exact_tiles.kept);
  CHECK(bounded.details[0].bytes() < exact.details[0].bytes());
  CHECK(exact.details[0].bytes() < dense.details[0].bytes());
  pipeline::TransferOptions o;
  o.own_size = 96;
  const float w = 0.8f;
  const auto a = pipeline::transfer_frame(target, dense, {w}, o);
  const auto b = pipeline::transfer_frame(target, exact, {w}, o);
  CHECK(test::max_abs_diff(a.normal_atlas, b.normal_atlas) == 0.0);
  CHECK(test::max_abs_diff(a.normal_own, b.normal_own) == 0.0);
  // Each of the 3 scales' detail moves by at most the bound where a tile was dropped, times the
  // weight; the frame's normals by at most their sum.
  const auto c = pipeline::transfer_frame(target, bounded, {w}, o);
  const double moved = max_normal_angle_deg(a.normal_atlas, c.normal_atlas);
  MESSAGE("within 1e-3 degrees a scale: the normals moved by at most ", moved, " degrees");
  CHECK(moved > 0);
  CHECK(moved <= 3 * w * 1e-3 + 1e-5);
  CHECK(max_normal_angle_deg(a.normal_own, c.normal_own) <= 3 * w * 1e-3 + 2e-4);
  // The reference path (the one-call ops on the details made dense) agrees with the bound one.
  o.reference = true;
  const auto r = pipeline::transfer_frame(target, bounded, {w}, o);
  CHECK(max_normal_angle_deg(r.normal_atlas, c.normal_atlas) <= 1e-4);
}

TEST_CASE("a target over several UDIM tiles: each tile's maps are its pieces' in the 0-1 tile") {
  auto f = smile_onto_identity();
  if (!f) return;
  const ops::Target target(test::cpu_runtime());
  const std::vector<int> tiles = mesh::udim_tiles(f->id0);
  REQUIRE(tiles.size() == 7);  // identity000: the skin, eyes, teeth, lashes, ...
  CHECK(tiles.front() == 1001);
  auto setup = f->setup(target, 64);
  const test::ScratchDir dir;
  setup.binding_folder = dir.file("bindings");
  pipeline::TransferOptions bound, anew;
  bound.own_size = anew.own_size = 64;
  anew.reference = true;
  const std::vector<float> w{0.8f};
  const auto a = pipeline::transfer_frame(target, setup, w, bound);
  const auto b = pipeline::transfer_frame(target, setup, w, anew);
  REQUIRE(a.other_tiles.size() == 6);
  REQUIRE(b.other_tiles.size() == 6);
  for (std::size_t k = 0; k < 6; ++k) {
    CAPTURE(a.other_tiles[k].tile);
    CHECK(a.other_tiles[k].tile == tiles[k + 1]);
    CHECK(b.other_tiles[k].tile == tiles[k + 1]);
    CHECK(max_normal_deg(a.other_tiles[k].normal, b.other_tiles[k].normal) < 1e-4);
    CHECK(same_support(a.other_tiles[k].normal, b.other_tiles[k].normal));
    // Each tile covers texels of its own: not 1001's map again.
    CHECK(test::max_abs_diff(a.other_tiles[k].normal, a.normal_own) > 0.1);
  }
  // A tile's map is the 1001 map of the same face with that tile moved into 0-1 (its UVs less
  // the tile's corner; the other tiles then lie outside and are not drawn).
  for (const int tile : {1004, 1007}) {
    CAPTURE(tile);
    mesh::Mesh moved = f->id0;
    const mesh::Vec2 o = mesh::udim_origin(tile);
    for (auto& uv : moved.uvs) uv = {uv[0] - o[0], uv[1] - o[1]};
    // The correspondence follows the face's own UVs, not the reference's it was made like.
    const auto c_moved = mesh::correspond_like(moved, f->ict->atlas, "identity000 moved");
    REQUIRE(c_moved.mesh.triangle_uvs.size() == f->c1.mesh.triangle_uvs.size());
    double off = 0;
    for (std::size_t t = 0; t < c_moved.mesh.triangles.size(); ++t)
      if (c_moved.input_triangle[t] >= 0)  // the closed holes' have no input triangle
        for (std::size_t k = 0; k < 3; ++k)
          for (std::size_t e = 0; e < 2; ++e)
            off = std::max(off, std::abs(c_moved.mesh.uvs[c_moved.mesh.triangle_uvs[t][k]][e] +
                                         o[e] - f->c1.mesh.uvs[f->c1.mesh.triangle_uvs[t][k]][e]));
    // Exact where a corner's vertex weights name its input triangle's corners; from the
    // positions where they name a neighbour's (within 0.002 of a tile here).
    CHECK(off < 5e-3);
    auto moved_setup = setup;  // the same details and shapes; bound anew for the moved UVs
    moved_setup.target = moved;
    moved_setup.target_atlas = c_moved;
    moved_setup.bindings = std::make_shared<pipeline::TransferSetup::BindingCache>();
    moved_setup.binding_folder.clear();
    const auto m = pipeline::transfer_frame(target, moved_setup, w, bound);
    const auto it = std::find_if(a.other_tiles.begin(), a.other_tiles.end(),
                                 [&](const auto& t) { return t.tile == tile; });
    REQUIRE(it != a.other_tiles.end());
    CHECK(test::max_abs_diff(it->normal, m.normal_own) < 1e-6);
  }
  // The tiles' tables are kept with the binding in the setup cache and read back.
  auto again = setup;
  again.bindings = std::make_shared<pipeline::TransferSetup::BindingCache>();
  const auto read = pipeline::transfer_frame(target, again, w, bound);
  REQUIRE(read.other_tiles.size() == 6);
  for (std::size_t k = 0; k < 6; ++k)
    CHECK(test::max_abs_diff(read.other_tiles[k].normal, a.other_tiles[k].normal) == 0.0);
  // A frame's files: every tile's, named with its number, the tile in the EXR's attributes.
  pipeline::FrameOutputOptions fo;
  const auto written =
      pipeline::write_frame(dir.file("frame"), 3, setup.target, a, fo, &setup.skin);
  for (const int tile : tiles) {
    const std::string n = dir.file("frame/normal." + std::to_string(tile) + ".0003.exr");
    const std::string ts = dir.file("frame/normal_ts." + std::to_string(tile) + ".0003.exr");
    CHECK(std::count(written.begin(), written.end(), n) == 1);
    CHECK(std::count(written.begin(), written.end(), ts) == 1);
    map::ExrLayout layout;
    map::read_exr(ts, "", map::Precision::f32, &layout);
    CHECK(layout.attributes.at("furrow.udim") == std::to_string(tile));
  }
  CHECK_FALSE(std::filesystem::exists(dir.file("frame/normal.0003.exr")));
  // Only the tiles asked for (output.udim_tiles): tile 1004's, the same map, its name the same.
  pipeline::TransferOptions some = bound;
  some.udim_tiles = {1004};
  const auto one = pipeline::transfer_frame(target, setup, w, some);
  CHECK(one.udim);
  CHECK_FALSE(one.first_tile);
  REQUIRE(one.other_tiles.size() == 1);
  CHECK(one.other_tiles[0].tile == 1004);
  const auto at_1004 = std::find_if(a.other_tiles.begin(), a.other_tiles.end(),
                                    [](const auto& t) { return t.tile == 1004; });
  CHECK(test::max_abs_diff(one.other_tiles[0].normal, at_1004->normal) == 0.0);
  // Bound for those tiles alone (1001's tables and 1004's), apart from the binding of every
  // tile, in memory and in the setup cache: the other five tiles' tables are not made.
  std::shared_ptr<const pipeline::TransferSetup::Binding> all_tiles, some_tiles;
  for (const auto& [k, b] : setup.bindings->by_key)
    (std::get<5>(k).empty() ? all_tiles : some_tiles) = b;
  REQUIRE(all_tiles);
  REQUIRE(some_tiles);
  CHECK(all_tiles->other_tiles.size() == 6);
  REQUIRE(some_tiles->other_tiles.size() == 1);
  CHECK(some_tiles->other_tiles[0].tile == 1004);
  CHECK(some_tiles->bytes() < all_tiles->bytes());
  auto fresh = setup;
  fresh.bindings = std::make_shared<pipeline::TransferSetup::BindingCache>();
  const auto one_read = pipeline::transfer_frame(target, fresh, w, some);
  REQUIRE(one_read.other_tiles.size() == 1);
  CHECK(test::max_abs_diff(one_read.other_tiles[0].normal, one.other_tiles[0].normal) == 0.0);
  REQUIRE(fresh.bindings->by_key.size() == 1);
  CHECK(fresh.bindings->by_key.begin()->second->other_tiles.size() == 1);
  const auto only = pipeline::write_frame(dir.file("one"), 3, setup.target, one, fo, &setup.skin);
  CHECK(only == std::vector<std::string>{dir.file("one/normal.1004.0003.exr"),
                                         dir.file("one/normal_ts.1004.0003.exr"),
                                         dir.file("one/mesh.0003.obj")});
  // zlib's level (output.zip_level): the same pixels, no fewer bytes at level 1 than at 9; a
  // level out of range, or with a codec that is not zip, is refused.
  pipeline::FrameOutputOptions fast = fo, small = fo;
  fast.zip_level = 1;
  small.zip_level = 9;
  pipeline::write_frame(dir.file("fast"), 3, setup.target, one, fast, &setup.skin);
  pipeline::write_frame(dir.file("small"), 3, setup.target, one, small, &setup.skin);
  for (const char* f : {"normal.1004.0003.exr", "normal_ts.1004.0003.exr"}) {
    const std::string a1 = dir.file(std::string("fast/") + f),
                      a9 = dir.file(std::string("small/") + f);
    CHECK(test::max_abs_diff(map::read_exr(a1), map::read_exr(a9)) == 0.0);
    CHECK(test::max_abs_diff(map::read_exr(a1), map::read_exr(dir.file(std::string("one/") + f))) ==
          0.0);
    CHECK(std::filesystem::file_size(a1) >= std::filesystem::file_size(a9));
  }
  CHECK_NOTHROW(pipeline::check_frame_zip_level(0, map::ExrCompression::rle));
  CHECK_NOTHROW(pipeline::check_frame_zip_level(9, map::ExrCompression::zips));
  CHECK_THROWS_AS(pipeline::check_frame_zip_level(10, map::ExrCompression::zip), InputError);
  CHECK_THROWS_WITH_AS(pipeline::check_frame_zip_level(1, map::ExrCompression::rle),
                       "zip level 1 is for the zip and zips codecs, not rle", InputError);
}
