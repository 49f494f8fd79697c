#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/quaternion.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/ops/support.hpp"
#include "furrow/ops/tile_chain.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {

map::Map random_supported(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  map::Map n(w, h, 3);
  for (std::size_t i = 0; i < n.value_count(); ++i)
    n.f32()[i] = 0.3f * g(rng) + (i % 3 == 2 ? 1.0f : 0);
  return ops::supported_normals(n).map;
}

bool same_bytes(const map::Map& a, const map::Map& b) {
  return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
         a.precision() == b.precision() && std::memcmp(a.data(), b.data(), a.byte_size()) == 0;
}

// A face's detail at one scale, cancelled against the neutral's, through one-call ops.
struct Reference {
  map::Map n_s, e_s, detail;
};
Reference one_call(const ops::Target& t, const map::Map& n0, const map::Map& e0, float sigma,
                   const ops::Numerics& nu) {
  Reference r;
  r.n_s = ops::blur(t, n0, sigma, true, nu);
  r.e_s = ops::blur(t, e0, sigma, true, nu);
  const map::Map q0 = ops::build_detail(t, r.n_s, n0.converted(nu.storage), 0.5f, nu);
  const map::Map qi = ops::build_detail(t, r.e_s, e0.converted(nu.storage), 0.5f, nu);
  r.detail = ops::cancel(t, qi, q0, ops::CancelForm::frame, &r.n_s, &r.e_s, nu);
  return r;
}

// The same on chains, one per band of `rows` rows (with the blur's halo): the maps stay on the
// device from the upload to the downloads.
Reference chained(const ops::Target& t, const map::Map& n0_host, const map::Map& e0_host,
                  float sigma, const ops::Numerics& nu, const ops::Schedule& sc, int rows) {
  const int W = n0_host.width(), H = n0_host.height();
  const map::Map n0 = n0_host.converted(nu.storage), e0 = e0_host.converted(nu.storage);
  Reference r{map::Map(W, H, 4, nu.storage), map::Map(W, H, 4, nu.storage),
              map::Map(W, H, 4, nu.storage)};
  const int halo = ops::blur_halo(sigma, nu);
  graph::TaskGraph g;
  for (int y0 = 0; y0 < H; y0 += rows) {
    const int y1 = std::min(H, y0 + rows), h0 = std::max(0, y0 - halo), h1 = std::min(H, y1 + halo);
    ops::TileChain chain(t, g, "band " + std::to_string(y0), nu, sc);
    const map::Rect with_halo{0, h0, W, h1 - h0}, core{0, y0, W, y1 - y0};
    const auto n = chain.upload(n0, with_halo, 4, W), e = chain.upload(e0, with_halo, 4, W);
    const auto n_core = chain.tile(core, 4), e_core = chain.tile(core, 4);
    chain.copy(n, core, n_core);
    chain.copy(e, core, e_core);
    const auto n_s = chain.host_tile(r.n_s, core, 4, W), e_s = chain.host_tile(r.e_s, core, 4, W);
    ops::blur(chain, n, n_s, sigma, true);
    ops::blur(chain, e, e_s, sigma, true);
    const auto q0 = chain.tile(core, 4), qi = chain.tile(core, 4);
    ops::build_detail(chain, n_s, n_core, q0, 0.5f);
    ops::build_detail(chain, e_s, e_core, qi, 0.5f);
    const auto d = chain.host_tile(r.detail, core, 4, W);
    ops::cancel(chain, qi, q0, ops::CancelForm::frame, &n_s, &e_s, d);
    chain.download(n_s, r.n_s, core);
    chain.download(e_s, r.e_s, core);
    chain.download(d, r.detail, core);
  }
  t.run(g);
  return r;
}

}  // namespace

TEST_CASE("ops composed on chains give the one-call ops' bytes, whatever the bands and schedule") {
  graph::Executor ex({&test::cpu_runtime()});
  const map::Map n0 = random_supported(77, 93, 1), e0 = random_supported(77, 93, 2);
  for (const auto storage : {map::Precision::f32, map::Precision::f16}) {
    const ops::Numerics nu{storage, ops::BlurAlgorithm::direct};
    const Reference want = one_call(ex, n0, e0, 2.5f, nu);
    for (const int rows : {93, 40, 17}) {
      for (const ops::Schedule sc :
           {ops::Schedule{}, ops::Schedule{64, 16, 1}, ops::Schedule{2048, 0, 16}}) {
        CAPTURE(rows);
        CAPTURE(sc.work_group_size);
        CAPTURE(sc.texels_per_item);
        const Reference got = chained(ex, n0, e0, 2.5f, nu, sc, rows);
        CHECK(same_bytes(got.n_s, want.n_s));
        CHECK(same_bytes(got.e_s, want.e_s));
        CHECK(same_bytes(got.detail, want.detail));
      }
    }
  }
}

TEST_CASE("box5 on chains agrees with the one-call blur within 1e-4 degrees") {
  // box5's running sums start at the first row a tile holds, so bands round differently; the
  // details they give stay within the composed paths' bound.
  graph::Executor ex({&test::cpu_runtime()});
  const map::Map n0 = random_supported(64, 120, 3), e0 = random_supported(64, 120, 4);
  const ops::Numerics nu{map::Precision::f32, ops::BlurAlgorithm::box5};
  const Reference want = one_call(ex, n0, e0, 6.0f, nu);
  for (const int rows : {120, 50, 23}) {
    CAPTURE(rows);
    const Reference got = chained(ex, n0, e0, 6.0f, nu, {}, rows);
    CHECK(test::max_rotation_deg(got.detail, want.detail) < 1e-4);
    CHECK(test::max_abs_diff(got.e_s, want.e_s) < 1e-5);
  }
}

TEST_CASE("a chain reuses released buffers and declares the bytes of the rest") {
  graph::Executor ex({&test::cpu_runtime()});
  graph::TaskGraph g;
  ops::TileChain chain(ex, g, "test");
  const map::Rect r{0, 0, 16, 8};
  const std::size_t bytes = r.area() * 4 * sizeof(float);
  const auto a = chain.tile(r, 4);
  CHECK(chain.device_bytes() == bytes);
  CHECK(g.groups().at(chain.group().index).bytes == bytes);
  chain.release(a);
  const auto b = chain.tile({0, 0, 16, 4}, 4);  // fits the released buffer
  CHECK(b.slot == a.slot);
  CHECK(chain.device_bytes() == bytes);
  const auto c = chain.tile(r, 4);  // b holds it: a new one
  CHECK(c.slot != a.slot);
  CHECK(chain.device_bytes() == 2 * bytes);
}

TEST_CASE("a chain orders each task after the writer it reads and the readers it overwrites") {
  graph::Executor ex({&test::cpu_runtime()});
  graph::TaskGraph g;
  ops::TileChain chain(ex, g, "test");
  const map::Rect r{0, 0, 8, 8};
  const auto a = chain.tile(r, 4), b = chain.tile(r, 4);
  auto none = [](graph::DeviceCall&, const ops::TileBufferAccess&) { return cl::Event(); };
  const auto write_a = chain.task("write a", {}, {a}, none);
  const auto read_a = chain.task("read a", {a}, {b}, none);
  chain.release(a);
  const auto c = chain.tile(r, 4);
  REQUIRE(c.slot == a.slot);
  const auto write_c = chain.task("write c", {}, {c}, none);
  auto preds = [&](const graph::Task& t) { return g.nodes()[t.id()].predecessors; };
  CHECK(preds(read_a) == std::vector<std::size_t>{write_a.id()});
  // c reuses a's buffer: it is written only once a's reader and writer are done.
  CHECK(preds(write_c) == std::vector<std::size_t>{write_a.id(), read_a.id()});
  CHECK(chain.writer(c).id() == write_c.id());
  const auto d = chain.tile(r, 4);
  CHECK_THROWS_AS(chain.task("read d", {d}, {}, none), InternalError);
  CHECK_THROWS_AS(chain.writer(d), InternalError);
}
