#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "furrow/map/exr_io.hpp"
#include "furrow/ops/quaternion.hpp"
#include "furrow/pipeline/extract.hpp"
#include "test_support.hpp"

using namespace furrow;
namespace fcl = furrow::cl;

namespace {

fcl::Runtime& runtime() {
  static fcl::Runtime rt(fcl::RuntimeOptions{"cpu", ""});
  return rt;
}

// A bumpy normal map: a smooth dome with fine ripples, so that every scale carries detail.
map::Map bumpy_normals(int w, int h, float ripple, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> phase(0.0f, 6.28f);
  const float p1 = phase(rng), p2 = phase(rng);
  map::Map m(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float u = (x + 0.5f) / w - 0.5f, v = (y + 0.5f) / h - 0.5f;
      const float dx = 0.6f * u + ripple * std::sin(0.9f * x + p1);
      const float dy = 0.6f * v + ripple * std::cos(0.7f * y + p2);
      const ops::Vec3 n = ops::normalize(ops::Vec3{-dx, -dy, 1.0f});
      m.set(x, y, 0, n.x);
      m.set(x, y, 1, n.y);
      m.set(x, y, 2, n.z);
    }
  return m;
}

float max_angle_deg(const map::Map& q) {
  float worst = 0.0f;
  for (std::size_t i = 0; i < q.texel_count(); ++i) {
    const ops::Quat v{q.get(4 * i), q.get(4 * i + 1), q.get(4 * i + 2), q.get(4 * i + 3)};
    worst = std::max(worst, ops::angle(ops::normalize(v)) * 57.29578f);
  }
  return worst;
}

}  // namespace

TEST_CASE("an expression equal to the neutral extracts identity details in both forms") {
  const map::Map n = bumpy_normals(48, 40, 0.3f, 1);
  for (auto form : {ops::CancelForm::object, ops::CancelForm::frame}) {
    pipeline::ExtractOptions opt;
    opt.sigmas = {1.0f, 3.0f, 6.0f};
    opt.form = form;
    opt.schedule.tile_size = 32;
    const auto stack = pipeline::build_scales(runtime(), n, nullptr, opt);
    REQUIRE(stack.normals.size() == 4);
    const auto raw = pipeline::raw_details(runtime(), stack, opt);
    CHECK(max_angle_deg(raw[0]) > 1.0f);  // the face has detail to cancel
    const auto d = pipeline::extract_expression(runtime(), stack, stack, opt);
    REQUIRE(d.details.size() == 3);
    for (const auto& s : d.details) CHECK(max_angle_deg(s) < 1e-3f);
  }
}

TEST_CASE("detail maps round trip through one EXR with a layer per scale and provenance") {
  test::ScratchDir dir;
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 2.0f};
  const auto n0 = pipeline::build_scales(runtime(), bumpy_normals(20, 13, 0.2f, 2), nullptr, opt);
  const auto n1 = pipeline::build_scales(runtime(), bumpy_normals(20, 13, 0.3f, 3), nullptr, opt);
  const auto d = pipeline::extract_expression(runtime(), n0, n1, opt);
  const std::string path = dir.file("detail_smile.exr");
  pipeline::write_detail_maps(path, d, opt, {{"furrow.expression", "smile"}});
  const auto layers = map::list_exr_layers(path);
  CHECK(layers == std::vector<std::string>{"f1", "f2", "s1", "s2"});
  const auto back = pipeline::read_detail_maps(path);
  REQUIRE(back.details.size() == 2);
  CHECK(back.sigmas == std::vector<float>{1.0f, 2.0f});
  CHECK(back.attributes.at("furrow.expression") == "smile");
  CHECK(back.attributes.at("furrow.cancel") == "frame");
  CHECK(back.attributes.at("furrow.storage") == "float");
  for (std::size_t s = 0; s < 2; ++s)
    for (std::size_t i = 0; i < d.details[s].value_count(); ++i) {
      REQUIRE(back.details[s].get(i) == d.details[s].get(i));
      REQUIRE(back.frames[s].get(i) == d.frames[s].get(i));
    }
}
