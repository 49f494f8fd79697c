#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/quaternion.hpp"
#include "furrow/ops/quaternion_log_ops.hpp"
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

TEST_CASE("box5 on chains gives the one-call blur's bytes, whatever the bands") {
  // box5's running sums are exact (fixed point), so a band's sums started at its first row give
  // the untiled bits.
  graph::Executor ex({&test::cpu_runtime()});
  const map::Map n0 = random_supported(64, 120, 3), e0 = random_supported(64, 120, 4);
  for (const auto storage : {map::Precision::f32, map::Precision::f16}) {
    const ops::Numerics nu{storage, ops::BlurAlgorithm::box5};
    const Reference want = one_call(ex, n0, e0, 6.0f, nu);
    for (const int rows : {120, 50, 23}) {
      CAPTURE(rows);
      const Reference got = chained(ex, n0, e0, 6.0f, nu, {}, rows);
      CHECK(same_bytes(got.e_s, want.e_s));
      CHECK(same_bytes(got.detail, want.detail));
    }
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

TEST_CASE("a frame's ops on one chain give the one-call ops' bytes") {
  // carry two expressions' logs into the target's frame, blend them by region with a gain,
  // apply to the target's normals: the transfer's chain, with nothing on the host in between.
  graph::Executor ex({&test::cpu_runtime()});
  const int W = 45, H = 38;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f), one(0.0f, 1.0f);
  auto logs = [&] {
    map::Map m(W, H, 3);
    for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, u(rng));
    return m;
  };
  map::Map region(W, H, 1);
  for (std::size_t i = 0; i < region.value_count(); ++i) region.set(i, one(rng));
  const map::Map l1 = logs(), l2 = logs();
  const map::Map n_from = random_supported(W, H, 8), n_to = random_supported(W, H, 9);
  const std::vector<std::vector<float>> weights{{0.7f}, {0.4f}};
  const float gain = 1.3f;

  const map::Map c1 = ops::frame_carry_log(ex, l1, n_from, n_to);
  const map::Map c2 = ops::frame_carry_log(ex, l2, n_from, n_to);
  ops::BlendLogsInput in;
  in.logs = {c1, c2};
  in.regions = {region};
  in.weights = weights;
  in.gain = gain;
  const map::Map want = ops::apply(ex, n_to, ops::blend_logs(ex, in));

  map::Map got(W, H, 4);
  graph::TaskGraph g;
  ops::TileChain chain(ex, g, "frame");
  const map::Rect all{0, 0, W, H};
  const auto t1 = chain.upload(l1, all, 3, W), t2 = chain.upload(l2, all, 3, W);
  const auto from = chain.upload(n_from, all, 4, W), to = chain.upload(n_to, all, 4, W);
  const auto reg = chain.upload(region, all, 1, W);
  const auto planes = chain.tile(all, 3, 2);
  for (int k = 0; k < 2; ++k) {
    const auto carried = chain.tile(all, 3);
    ops::frame_carry_log(chain, k == 0 ? t1 : t2, from, to, carried);
    chain.copy(carried, all, planes, k);
    chain.release(carried);
  }
  const auto Q = chain.tile(all, 4);
  ops::blend_logs(chain, planes, &reg, weights, ops::BlendMode::log, gain, Q);
  const auto out = chain.host_tile(got, all, 4, W);
  ops::apply(chain, to, Q, nullptr, out);
  chain.download(out, got, all);
  ex.run(g).wait();
  CHECK(same_bytes(got, want));
}

TEST_CASE("a map in the other precision is uploaded as map::Map::converted gives it") {
  graph::Executor ex({&test::cpu_runtime()});
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  for (auto held : {map::Precision::f16, map::Precision::f32}) {
    ops::Numerics nu;
    nu.storage = held == map::Precision::f16 ? map::Precision::f32 : map::Precision::f16;
    map::Map m(37, 23, 3);
    for (std::size_t i = 0; i < m.value_count(); ++i) m.f32()[i] = 3 * g(rng);
    if (held == map::Precision::f16) m = m.converted(held);
    const map::Map want = m.converted(nu.storage);
    // Full rows (in place on a zero-copy device) and a part of each row (copied).
    for (const map::Rect r : {map::Rect{0, 5, 37, 9}, map::Rect{4, 2, 20, 15}}) {
      CAPTURE(r.x);
      graph::TaskGraph gr;
      ops::TileChain chain(ex, gr, "convert", nu);
      const auto t = chain.upload(m, r, 3, m.width());
      map::Map out(r.width, r.height, 3, nu.storage);
      chain.download(t, out, {0, 0, r.width, r.height});
      ex.run(gr).wait();
      bool same = true;
      for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x)
          for (int c = 0; c < 3; ++c)
            same = same && out.get(x, y, c) == want.get(r.x + x, r.y + y, c);
      CHECK(same);
    }
  }
}
