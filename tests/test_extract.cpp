#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <utility>

#include <algorithm>

#include "furrow/graph/executor.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/height_to_normals.hpp"
#include "furrow/ops/quaternion.hpp"
#include "furrow/ops/quaternion_log_maps.hpp"
#include "furrow/ops/support.hpp"
#include "furrow/pipeline/detail_file.hpp"
#include "furrow/pipeline/extract.hpp"
#include "test_support.hpp"

using namespace furrow;
namespace opencl = furrow::opencl;

namespace {

opencl::Runtime& runtime() {
  return furrow::test::cpu_runtime();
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

TEST_CASE("the extraction one scale at a time gives the whole-stack extraction's logs exactly") {
  // Byte for byte in both forms, with and without the stretch and a large scale, the logs in
  // half and in float (the device's storage then in half): the run's setup holds only what each
  // scale still needs (extract_expression_logs) and must not change a value.
  const map::Map n0 = bumpy_normals(37, 29, 0.2f, 4), n1 = bumpy_normals(37, 29, 0.35f, 5);
  map::Map stretch(37, 29, 1);
  for (int y = 0; y < 29; ++y)
    for (int x = 0; x < 37; ++x) stretch.set(x, y, 0, 0.6f + 0.02f * float((x + 3 * y) % 40));
  // A support with a hole, and a large scale of its own (the smoother bumps, support 1 but at
  // the hole) standing for the coarsest scale.
  map::Map support(37, 29, 1), smooth = bumpy_normals(37, 29, 0.05f, 6), large_map(37, 29, 4);
  for (int y = 0; y < 29; ++y)
    for (int x = 0; x < 37; ++x) {
      const bool hole = (x - 20) * (x - 20) + (y - 12) * (y - 12) < 16;
      support.set(x, y, 0, hole ? 0.0f : 1.0f);
      for (int c = 0; c < 3; ++c) large_map.set(x, y, c, smooth.get(x, y, c));
      large_map.set(x, y, 3, hole ? 0.0f : 1.0f);
    }
  for (auto form : {ops::CancelForm::object, ops::CancelForm::frame})
    for (auto precision : {map::Precision::f16, map::Precision::f32})
      for (const map::Map* large :
           {static_cast<const map::Map*>(nullptr), static_cast<const map::Map*>(&large_map)})
        for (const map::Map* f :
             {static_cast<const map::Map*>(nullptr), static_cast<const map::Map*>(&stretch)}) {
          pipeline::ExtractOptions opt;
          opt.sigmas = {1.0f, 2.5f, 5.0f};
          opt.form = form;
          opt.schedule.tile_size = 16;
          if (precision == map::Precision::f32) opt.numerics.storage = map::Precision::f16;
          const auto s0 = pipeline::build_scales(runtime(), n0, nullptr, opt);
          const auto si = pipeline::build_scales(runtime(), n1, &support, opt, large);
          const auto whole = pipeline::in_precision(
              pipeline::as_logs(pipeline::extract_expression(runtime(), s0, si, opt, f)),
              precision);
          const auto streamed = pipeline::extract_expression_logs(
              runtime(), s0, n1, support, large ? *large : map::Map(), opt, f, precision);
          CHECK(streamed.form == pipeline::DetailForm::logs);
          CHECK(streamed.sigmas == whole.sigmas);
          REQUIRE(streamed.details.size() == 3);
          REQUIRE(streamed.frames.size() == 3);
          for (std::size_t s = 0; s < 3; ++s)
            for (const auto& [a, b] : {std::pair{&streamed.details[s], &whole.details[s]},
                                       std::pair{&streamed.frames[s], &whole.frames[s]}}) {
              REQUIRE(a->precision() == precision);
              REQUIRE(a->channels() == b->channels());
              REQUIRE(a->byte_size() == b->byte_size());
              CHECK(std::memcmp(a->data(), b->data(), a->byte_size()) == 0);
            }
          CHECK(max_angle_deg(ops::exp_map(whole.details[0])) > 0.01f);  // there is detail
        }
}

TEST_CASE("detail maps round trip through one EXR with a log layer per scale and provenance") {
  test::ScratchDir dir;
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 2.0f};
  opt.file_precision = map::Precision::f32;
  const auto n0 = pipeline::build_scales(runtime(), bumpy_normals(20, 13, 0.2f, 2), nullptr, opt);
  const auto n1 = pipeline::build_scales(runtime(), bumpy_normals(20, 13, 0.3f, 3), nullptr, opt);
  const auto d = pipeline::extract_expression(runtime(), n0, n1, opt);
  const std::string path = dir.file("detail_smile.exr");
  pipeline::write_detail_maps(path, d, opt, {{"furrow.expression", "smile"}});
  const auto layers = map::list_exr_layers(path);
  CHECK(layers == std::vector<std::string>{"f1", "f2", "l1", "l2"});
  CHECK(pipeline::is_detail_file(layers));
  const auto back = pipeline::read_detail_maps(path);
  REQUIRE(back.details.size() == 2);
  CHECK(back.sigmas == std::vector<float>{1.0f, 2.0f});
  CHECK(back.attributes.at("furrow.expression") == "smile");
  CHECK(back.attributes.at("furrow.cancel") == "frame");
  CHECK(back.attributes.at("furrow.storage") == "float");
  CHECK(back.attributes.at("furrow.detail_format") == "2");
  // Stored as logs: the rotation comes back to float rounding; the frames bit for bit.
  for (std::size_t s = 0; s < 2; ++s) {
    REQUIRE(back.details[s].channels() == 4);
    for (std::size_t t = 0; t < d.details[s].texel_count(); ++t) {
      const ops::Quat a{d.details[s].get(4 * t), d.details[s].get(4 * t + 1),
                        d.details[s].get(4 * t + 2), d.details[s].get(4 * t + 3)};
      const ops::Quat b{back.details[s].get(4 * t), back.details[s].get(4 * t + 1),
                        back.details[s].get(4 * t + 2), back.details[s].get(4 * t + 3)};
      REQUIRE(ops::angle(ops::mul(a, ops::conj(b))) * 57.29578f < 1e-4f);
      REQUIRE(b.w >= 0.0f);  // the canonical sign
    }
    for (std::size_t i = 0; i < d.frames[s].value_count(); ++i)
      REQUIRE(back.frames[s].get(i) == d.frames[s].get(i));
  }
}

TEST_CASE("detail files of format 1 (quaternion layers s1..sn) are still read") {
  test::ScratchDir dir;
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 2.0f};
  const auto n0 = pipeline::build_scales(runtime(), bumpy_normals(20, 13, 0.2f, 2), nullptr, opt);
  const auto n1 = pipeline::build_scales(runtime(), bumpy_normals(20, 13, 0.3f, 3), nullptr, opt);
  const auto d = pipeline::extract_expression(runtime(), n0, n1, opt);
  // As furrow wrote them before format 2.
  map::ExrWriteOptions w;
  w.attributes = {{"furrow.sigmas", "1,2"}, {"furrow.cancel", "frame"}};
  const std::string path = dir.file("detail_old.exr");
  map::write_exr(
      path, {{"s1", d.details[0]}, {"s2", d.details[1]}, {"f1", d.frames[0]}, {"f2", d.frames[1]}},
      w);
  CHECK(pipeline::is_detail_file(map::list_exr_layers(path)));
  const auto back = pipeline::read_detail_maps(path);
  REQUIRE(back.details.size() == 2);
  CHECK(back.sigmas == std::vector<float>{1.0f, 2.0f});
  for (std::size_t s = 0; s < 2; ++s)
    for (std::size_t i = 0; i < d.details[s].value_count(); ++i) {
      REQUIRE(back.details[s].get(i) == d.details[s].get(i));
      REQUIRE(back.frames[s].get(i) == d.frames[s].get(i));
    }
}

TEST_CASE("a detail file whose values furrow would never write is refused naming the texel") {
  test::ScratchDir dir;
  map::Map logs(8, 8, 3), frames(8, 8, 4);
  for (std::size_t i = 0; i < frames.texel_count(); ++i) {
    frames.set(4 * i + 2, 1.0f);
    frames.set(4 * i + 3, 1.0f);
  }
  map::ExrWriteOptions w;
  w.attributes = {{"furrow.sigmas", "1"}};
  const std::string good = dir.file("good.exr");
  map::write_exr(good, {{"l1", logs}, {"f1", frames}}, w);
  CHECK(pipeline::read_detail_maps(good).details.size() == 1);
  map::Map bad = logs;
  bad.set(3, 2, 1, NAN);
  const std::string nan = dir.file("nan.exr");
  map::write_exr(nan, {{"l1", bad}, {"f1", frames}}, w);
  CHECK_THROWS_WITH_AS(pipeline::read_detail_maps(nan),
                       doctest::Contains("nan.exr layer l1 at texel (3, 2)"), InputError);
  bad = logs;
  bad.set(0, 0, 0, 2.0f);  // a rotation of 229 degrees: no log furrow writes
  const std::string wide = dir.file("wide.exr");
  map::write_exr(wide, {{"l1", bad}, {"f1", frames}}, w);
  CHECK_THROWS_WITH_AS(pipeline::read_detail_maps(wide),
                       doctest::Contains("expected a log of at most pi/2"), InputError);
  map::Map bad_frames = frames;
  bad_frames.set(5, 5, 3, 7.0f);
  const std::string conf = dir.file("confidence.exr");
  map::write_exr(conf, {{"l1", logs}, {"f1", bad_frames}}, w);
  CHECK_THROWS_WITH_AS(pipeline::read_detail_maps(conf),
                       doctest::Contains("layer f1 at texel (5, 5)"), InputError);
}

TEST_CASE("a detail file without its frames or with the wrong sigma count is refused by name") {
  test::ScratchDir dir;
  map::Map logs(8, 8, 3), frames(8, 8, 4);
  map::ExrWriteOptions w;
  w.attributes = {{"furrow.sigmas", "1"}};
  const std::string no_frames = dir.file("no_frames.exr");
  map::write_exr(no_frames, {{"l1", logs}}, w);
  CHECK_THROWS_WITH_AS(pipeline::read_detail_maps(no_frames),
                       doctest::Contains("no_frames.exr has l1 but no frame layer f1"), InputError);
  w.attributes = {{"furrow.sigmas", "1,2"}};
  const std::string sigmas = dir.file("sigmas.exr");
  map::write_exr(sigmas, {{"l1", logs}, {"f1", frames}}, w);
  CHECK_THROWS_WITH_AS(pipeline::read_detail_maps(sigmas),
                       doctest::Contains("lists 2 sigmas in furrow.sigmas for 1 scales"),
                       InputError);
  const std::string none = dir.file("none.exr");
  map::write_exr(none, {{"n", frames}}, w);
  CHECK_THROWS_WITH_AS(pipeline::read_detail_maps(none), doctest::Contains("has no layer l1"),
                       InputError);
}

namespace {

// A crop of the real 4K Lee Perry-Smith displacement turned into normals: real skin (pores,
// creases) for the bounds below. Empty, after the skip MESSAGE, when the shared data is absent.
map::Map real_face_crop(int x0, int y0, int size) {
  const auto path =
      test::shared_data_or_skip("leeperrysmith/Infinite-Level_02_Disp_NoSmoothUV-4096.jpg");
  if (path.empty()) return {};
  static const map::Map disp = map::read_image(path.string());
  map::Map crop(size, size, 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) crop.set(x, y, 0, disp.get(x0 + x, y0 + y, 0));
  return ops::height_to_normals(crop, 8.0f);
}

// Angle in degrees between the rotations of two quaternion maps, per texel.
std::vector<float> angle_errors(const map::Map& a, const map::Map& b) {
  std::vector<float> out(a.texel_count());
  for (std::size_t i = 0; i < a.texel_count(); ++i) {
    const ops::Quat p{a.get(4 * i), a.get(4 * i + 1), a.get(4 * i + 2), a.get(4 * i + 3)};
    const ops::Quat q{b.get(4 * i), b.get(4 * i + 1), b.get(4 * i + 2), b.get(4 * i + 3)};
    out[i] = ops::angle(ops::mul(ops::normalize(p), ops::conj(ops::normalize(q)))) * 57.29578f;
  }
  return out;
}

float percentile(std::vector<float> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(p * double(v.size())))];
}

// The whole extraction on the host, from the ops' CPU references alone.
std::vector<map::Map> reference_extract(const map::Map& neutral, const map::Map& expression,
                                        const pipeline::ExtractOptions& opt) {
  auto scales = [&](const map::Map& n) {
    std::vector<map::Map> s{ops::supported_normals(n).map};
    for (float sigma : opt.sigmas) s.push_back(ops::blur_reference(s[0], sigma, true));
    return s;
  };
  const auto a = scales(neutral), b = scales(expression);
  std::vector<map::Map> out;
  for (std::size_t s = 1; s < a.size(); ++s) {
    const auto q0 = ops::build_detail_reference(a[s], a[s - 1], opt.confidence_threshold);
    const auto qi = ops::build_detail_reference(b[s], b[s - 1], opt.confidence_threshold);
    out.push_back(ops::cancel_reference(qi, q0, opt.form, &a[s], &b[s]));
  }
  return out;
}

}  // namespace

TEST_CASE("device extraction matches the CPU reference pipeline on real skin") {
  const map::Map neutral = real_face_crop(1800, 1200, 96);
  if (neutral.empty()) return;
  const map::Map expression = real_face_crop(1830, 1190, 96);  // another patch of skin
  for (auto form : {ops::CancelForm::object, ops::CancelForm::frame}) {
    pipeline::ExtractOptions opt;
    opt.sigmas = {1.5f, 4.0f, 10.0f};
    opt.form = form;
    opt.schedule.tile_size = 40;  // several tiles with halos
    const auto ref = reference_extract(neutral, expression, opt);
    const auto dev = pipeline::extract_expression(
        runtime(), pipeline::build_scales(runtime(), neutral, nullptr, opt),
        pipeline::build_scales(runtime(), expression, nullptr, opt), opt);
    for (std::size_t s = 0; s < ref.size(); ++s) {
      const auto err = angle_errors(dev.details[s], ref[s]);
      CHECK(*std::max_element(err.begin(), err.end()) < 0.001f);
    }
  }
}

// The stated bound of half storage against float (README, "Numerics and schedule"): 0.02
// degrees at the 99.9th percentile of the detail angle, per scale, on real skin.
TEST_CASE("half storage details stay within the stated bound of float on real skin") {
  const map::Map neutral = real_face_crop(2000, 1500, 128);
  if (neutral.empty()) return;
  const map::Map expression = real_face_crop(2040, 1480, 128);
  pipeline::ExtractOptions f32, f16;
  f32.sigmas = f16.sigmas = {2.0f, 8.0f, 32.0f};
  f16.numerics.storage = map::Precision::f16;
  auto run = [&](const pipeline::ExtractOptions& o) {
    return pipeline::extract_expression(
        runtime(), pipeline::build_scales(runtime(), neutral, nullptr, o),
        pipeline::build_scales(runtime(), expression, nullptr, o), o);
  };
  const auto a = run(f32), b = run(f16);
  for (std::size_t s = 0; s < 3; ++s) {
    const auto err = angle_errors(a.details[s], b.details[s]);
    const float p999 = percentile(err, 0.999);
    MESSAGE("scale " << s + 1 << ": half vs float, 99.9th percentile " << p999 << " degrees");
    CHECK(p999 < 0.02f);
  }
}

// The stated bound of half detail files (README "Detail files"): the details read back from a
// half file stay within 0.02 degrees of the float ones at the 99.9th percentile per scale, and
// within 0.1 everywhere, on real skin; the frames within 0.03 degrees (the rounding of a stored
// unit vector).
TEST_CASE("half detail files stay within the stated bound of float on real skin") {
  const map::Map neutral = real_face_crop(2000, 1500, 128);
  if (neutral.empty()) return;
  const map::Map expression = real_face_crop(2040, 1480, 128);
  pipeline::ExtractOptions opt;
  opt.sigmas = {2.0f, 8.0f, 32.0f};
  REQUIRE(opt.file_precision == map::Precision::f16);  // the default
  const auto d = pipeline::extract_expression(
      runtime(), pipeline::build_scales(runtime(), neutral, nullptr, opt),
      pipeline::build_scales(runtime(), expression, nullptr, opt), opt);
  test::ScratchDir dir;
  const std::string path = dir.file("detail_half.exr");
  pipeline::write_detail_maps(path, d, opt);
  const auto back = pipeline::read_detail_maps(path);
  REQUIRE(back.details.size() == 3);
  for (std::size_t s = 0; s < 3; ++s) {
    const auto err = angle_errors(d.details[s], back.details[s]);
    const float p999 = percentile(err, 0.999), worst = *std::max_element(err.begin(), err.end());
    MESSAGE("scale " << s + 1 << ": half file vs float, 99.9th percentile " << p999
                     << " degrees, worst " << worst);
    CHECK(p999 < 0.02f);
    CHECK(worst < 0.1f);
    float frame_worst = 0;
    for (std::size_t t = 0; t < d.frames[s].texel_count(); ++t) {
      const ops::Vec3 a{d.frames[s].get(4 * t), d.frames[s].get(4 * t + 1),
                        d.frames[s].get(4 * t + 2)};
      const ops::Vec3 b{back.frames[s].get(4 * t), back.frames[s].get(4 * t + 1),
                        back.frames[s].get(4 * t + 2)};
      if (ops::length(a) == 0.0f) continue;
      frame_worst =
          std::max(frame_worst,
                   ops::angle(ops::shortest_arc(ops::normalize(a), ops::normalize(b))) * 57.29578f);
    }
    CHECK(frame_worst < 0.03f);
  }
}

TEST_CASE(
    "with the large scale's normals as the coarsest scale, large scale and details add up "
    "to the face exactly") {
  // The face: ripples on a dome; its large scale: the dome alone (another map, as a smoothed
  // mesh's normals are).
  const map::Map face = bumpy_normals(48, 40, 0.3f, 4);
  const map::Map dome = bumpy_normals(48, 40, 0.0f, 4);
  map::Map large(48, 40, 4);
  for (std::size_t i = 0; i < large.texel_count(); ++i) {
    for (int c = 0; c < 3; ++c) large.set(4 * i + std::size_t(c), dome.get(3 * i + std::size_t(c)));
    large.set(4 * i + 3, 1.0f);
  }
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 3.0f, 6.0f};
  opt.schedule.tile_size = 32;
  const auto stack = pipeline::build_scales(runtime(), face, nullptr, opt, &large);
  REQUIRE(stack.normals.size() == 4);
  CHECK(test::max_abs_diff(stack.normals.back(), large) < 1e-6);
  const auto raw = pipeline::raw_details(runtime(), stack, opt);
  // Q = q_1 (x) q_2 (x) q_3 takes the large scale's normal to the face's: nothing lost, nothing
  // twice (the blur's coarsest scale would leave out what lies between it and the dome).
  const map::Map Q = ops::compose(runtime(), raw);
  const map::Map out = ops::apply(runtime(), large, Q);
  // Measured away from the map's edges, where the blurred scales lose confidence (the kernel's
  // share on the map falls under the threshold) and those scales give no detail.
  const auto worst_angle = [&](const map::Map& m) {
    float worst = 0;
    for (int y = 8; y < 40 - 8; ++y)
      for (int x = 8; x < 48 - 8; ++x) {
        const ops::Vec3 a{m.get(x, y, 0), m.get(x, y, 1), m.get(x, y, 2)};
        const ops::Vec3 b{face.get(x, y, 0), face.get(x, y, 1), face.get(x, y, 2)};
        worst =
            std::max(worst, std::acos(std::min(1.0f, ops::dot(ops::normalize(a), b))) * 57.29578f);
      }
    return worst;
  };
  const float worst = worst_angle(out);
  CHECK(worst < 0.05f);
  // The blur's coarsest scale instead: the composition ends at the blurred face, not at the dome.
  const auto blurred = pipeline::build_scales(runtime(), face, nullptr, opt);
  const map::Map Qb = ops::compose(runtime(), pipeline::raw_details(runtime(), blurred, opt));
  const map::Map off = ops::apply(runtime(), large, Qb);
  CHECK(worst_angle(off) > 1.0f);
}

TEST_CASE("the neutral's details follow the expression's stretch: a unit scale changes nothing") {
  const map::Map n0 = bumpy_normals(32, 24, 0.3f, 5), ni = bumpy_normals(32, 24, 0.2f, 6);
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 3.0f};
  opt.schedule.tile_size = 32;
  const auto s0 = pipeline::build_scales(runtime(), n0, nullptr, opt);
  const auto si = pipeline::build_scales(runtime(), ni, nullptr, opt);
  map::Map ones(32, 24, 1), zeros(32, 24, 1);
  for (std::size_t k = 0; k < ones.texel_count(); ++k) ones.set(k, 1.0f);
  const auto plain = pipeline::extract_expression(runtime(), s0, si, opt);
  const auto same = pipeline::extract_expression(runtime(), s0, si, opt, &ones);
  for (std::size_t s = 0; s < plain.details.size(); ++s)
    CHECK(test::max_abs_diff(plain.details[s], same.details[s]) < 1e-5);
  // A scale of 0: nothing of the neutral is cancelled, the expression's raw details stay.
  const auto none = pipeline::extract_expression(runtime(), s0, si, opt, &zeros);
  const auto raw = pipeline::raw_details(runtime(), si, opt);
  for (std::size_t s = 0; s < raw.size(); ++s)
    CHECK(test::max_abs_diff(none.details[s], raw[s]) < 1e-5);
}
