#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "furrow/graph/executor.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/ops/quaternion.hpp"
#include "furrow/pipeline/detail_file.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/extract_files.hpp"
#include "test_support.hpp"

using namespace furrow;
namespace opencl = furrow::opencl;

namespace {

opencl::Runtime& runtime() {
  return furrow::test::cpu_runtime();
}

map::Map wavy_normals(int w, int h, float amplitude, float phase) {
  map::Map m(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float dx = amplitude * std::sin(0.37f * x + phase) + 0.002f * (x - w / 2);
      const float dy = amplitude * std::cos(0.23f * y + 0.5f * phase);
      const ops::Vec3 n = ops::normalize(ops::Vec3{-dx, -dy, 1.0f});
      m.set(x, y, 0, n.x);
      m.set(x, y, 1, n.y);
      m.set(x, y, 2, n.z);
    }
  return m;
}

// neutral.exr and smile.exr of `dir` extracted as whole maps, through a detail file written with
// `opt` (whole.exr) and read back.
pipeline::DetailMaps whole_map_file(graph::Executor& ex, const test::ScratchDir& dir,
                                    const pipeline::ExtractOptions& opt) {
  pipeline::write_detail_maps(
      dir.file("whole.exr"),
      pipeline::extract_expression(
          ex, pipeline::build_scales(ex, map::read_exr(dir.file("neutral.exr")), nullptr, opt),
          pipeline::build_scales(ex, map::read_exr(dir.file("smile.exr")), nullptr, opt), opt),
      opt);
  return pipeline::read_detail_maps(dir.file("whole.exr"));
}

}  // namespace

TEST_CASE("extraction in bands from files equals the whole-map extraction bit for bit") {
  test::ScratchDir dir;
  const int w = 90, h = 300;  // 5 bands of 64 rows, the last partial
  const map::Map neutral = wavy_normals(w, h, 0.2f, 0.0f);
  map::Map smile = wavy_normals(w, h, 0.35f, 1.0f);
  smile.set(10, 100, 0, NAN);  // a bad normal inside a band: masked and counted once
  map::write_exr(dir.file("neutral.exr"), neutral);
  map::write_exr(dir.file("smile.exr"), smile);

  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 3.0f, 8.0f};  // halo 24 rows
  pipeline::ExtractFiles job;
  job.neutral = dir.file("neutral.exr");
  job.expressions = {{"smile", dir.file("smile.exr")}};
  job.out_dir = dir.path().string();
  job.band_rows = 64;
  int last = 0;
  job.progress = [&](int done, int) { last = done; };
  graph::Executor ex({&runtime()});
  const auto report = pipeline::extract_files(ex, job, opt);
  CHECK(report.bands == 5);
  CHECK(report.halo == 24);
  CHECK(last == 5);
  CHECK(report.bad_normals.at(dir.file("smile.exr")).non_finite == 1);

  // The whole-map extraction through the same detail file format (logs, half): both files
  // read back the same, bit for bit.
  const auto whole = whole_map_file(ex, dir, opt);
  const auto banded = pipeline::read_detail_maps(report.outputs.at(0));
  CHECK(banded.attributes.at("furrow.expression") == "smile");
  for (std::size_t s = 0; s < 3; ++s) {
    for (std::size_t i = 0; i < whole.details[s].value_count(); ++i)
      if (banded.details[s].get(i) != whole.details[s].get(i)) {
        MESSAGE("scale " << s << " first difference at texel " << i / 4 << " (x " << (i / 4) % w
                         << ", y " << (i / 4) / w << ") channel " << i % 4 << ": "
                         << banded.details[s].get(i) << " vs " << whole.details[s].get(i));
        break;
      }
    CHECK(std::memcmp(banded.details[s].data(), whole.details[s].data(),
                      whole.details[s].byte_size()) == 0);
    CHECK(std::memcmp(banded.frames[s].data(), whole.frames[s].data(),
                      whole.frames[s].byte_size()) == 0);
  }
}

TEST_CASE("an input that is no normal map is refused naming the file before any band") {
  test::ScratchDir dir;
  map::write_exr(dir.file("neutral.exr"), wavy_normals(32, 31, 0.2f, 0.0f));
  map::write_exr(dir.file("grey.exr"), map::Map(32, 31, 1));
  pipeline::ExtractFiles job;
  job.neutral = dir.file("neutral.exr");
  job.expressions = {{"grey", dir.file("grey.exr")}};
  job.out_dir = dir.path().string();
  CHECK_THROWS_WITH_AS(pipeline::extract_files(runtime(), job, {}),
                       doctest::Contains("grey.exr has 1 channel(s); expected a normal map"),
                       InputError);
}

TEST_CASE("a normal map stored as colour (0 to 1) is refused naming the file, not extracted") {
  test::ScratchDir dir;
  const map::Map neutral = wavy_normals(32, 200, 0.2f, 0.0f);
  map::Map colour = wavy_normals(32, 200, 0.3f, 1.0f);
  for (std::size_t i = 0; i < colour.value_count(); ++i) colour.set(i, 0.5f + 0.5f * colour.get(i));
  map::write_exr(dir.file("neutral.exr"), neutral);
  map::write_exr(dir.file("smile_colour.exr"), colour);
  pipeline::ExtractFiles job;
  job.neutral = dir.file("neutral.exr");
  job.expressions = {{"smile", dir.file("smile_colour.exr")}};
  job.out_dir = dir.path().string();
  CHECK_THROWS_WITH_AS(pipeline::extract_files(runtime(), job, {}),
                       doctest::Contains("smile_colour.exr': texel ("), InputError);
  CHECK_THROWS_WITH_AS(pipeline::extract_files(runtime(), job, {}),
                       doctest::Contains("expected unit normals"), InputError);
  CHECK_FALSE(std::filesystem::exists(dir.file("detail_smile.exr")));
}

TEST_CASE("a map in a face's own UVs mixed with atlas maps is refused by their furrow.space") {
  test::ScratchDir dir;
  map::ExrWriteOptions atlas, own;
  atlas.attributes["furrow.space"] = "atlas";
  own.attributes["furrow.space"] = "the face's own UVs";
  map::write_exr(dir.file("neutral_own.exr"), wavy_normals(32, 32, 0.1f, 0), own);
  map::write_exr(dir.file("smile.exr"), wavy_normals(32, 32, 0.2f, 0), atlas);
  pipeline::ExtractFiles job;
  job.neutral = dir.file("neutral_own.exr");
  job.expressions = {{"smile", dir.file("smile.exr")}};
  job.out_dir = dir.file("out");  // made where missing
  CHECK_THROWS_WITH_AS(
      pipeline::extract_files(runtime(), job, {}),
      doctest::Contains("smile.exr' is a map in another layout (furrow.space: atlas) than"),
      InputError);
  map::write_exr(dir.file("neutral.exr"), wavy_normals(32, 32, 0.1f, 0), atlas);
  job.neutral = dir.file("neutral.exr");
  CHECK_NOTHROW(pipeline::extract_files(runtime(), job, {}));
  CHECK(std::filesystem::exists(dir.file("out/detail_smile.exr")));
}

TEST_CASE("inputs of different sizes are refused naming both files") {
  test::ScratchDir dir;
  map::write_exr(dir.file("neutral.exr"), wavy_normals(32, 32, 0.1f, 0));
  map::write_exr(dir.file("brows.exr"), wavy_normals(32, 31, 0.1f, 0));
  pipeline::ExtractFiles job;
  job.neutral = dir.file("neutral.exr");
  job.expressions = {{"brows", dir.file("brows.exr")}};
  job.out_dir = dir.path().string();
  CHECK_THROWS_WITH_AS(pipeline::extract_files(runtime(), job, {}),
                       doctest::Contains("brows.exr is 32x31"), InputError);
}

TEST_CASE("a rerun writes the same bytes, whatever the band rows, bands in flight and threads") {
  test::ScratchDir dir;
  map::write_exr(dir.file("neutral.exr"), wavy_normals(64, 130, 0.2f, 0.3f));
  map::write_exr(dir.file("frown.exr"), wavy_normals(64, 130, 0.3f, 0.9f));
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 4.0f};
  auto run = [&](const std::string& out, int band_rows, int in_flight, int threads) {
    std::filesystem::create_directories(dir.path() / out);
    pipeline::ExtractFiles job;
    job.neutral = dir.file("neutral.exr");
    job.expressions = {{"frown", dir.file("frown.exr")}};
    job.out_dir = (dir.path() / out).string();
    job.band_rows = band_rows;
    job.bands_in_flight = in_flight;
    graph::Executor ex({&runtime()}, {0, threads});
    pipeline::extract_files(ex, job, opt);
    std::ifstream in(dir.path() / out / "detail_frown.exr", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string first = run("a", 64, 2, 2), second = run("b", 64, 2, 2);
  CHECK(!first.empty());
  CHECK(first == second);
  // The same bytes whatever the bands' rows, how many are in flight and the host threads: the
  // halo makes every band exact and the bands are encoded in order.
  CHECK(run("c", 128, 1, 1) == first);
  CHECK(run("d", 64, 3, 3) == first);
}

TEST_CASE("host memory is bounded by the bands in flight and not by the map size") {
  test::ScratchDir dir;
  const int w = 128, h = 8192;  // one float4 map of it is 16 MiB
  map::write_exr(dir.file("neutral.exr"), wavy_normals(w, h, 0.2f, 0.1f));
  map::write_exr(dir.file("smile.exr"), wavy_normals(w, h, 0.3f, 0.7f));
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 2.0f, 4.0f};
  pipeline::ExtractFiles job;
  job.neutral = dir.file("neutral.exr");
  job.expressions = {{"smile", dir.file("smile.exr")}};
  job.out_dir = dir.path().string();
  job.band_rows = 64;
  job.bands_in_flight = 2;
  const std::size_t before = map::MapMemory::live_bytes();
  map::MapMemory::reset_peak();
  const auto report = pipeline::extract_files(runtime(), job, opt);
  const std::size_t peak = map::MapMemory::peak_bytes() - before;
  const std::size_t one_map = std::size_t(w) * h * 16;
  MESSAGE("peak host map memory " << peak / 1024 << " KiB for " << report.bands
                                  << " bands; one whole float4 map is " << one_map / 1024
                                  << " KiB");
  CHECK(report.bands == 128);
  CHECK(peak < one_map / 2);  // a whole-map extraction holds over 20 such maps
}

TEST_CASE("bands shrink to fit the device memory budget and give the same bytes") {
  test::ScratchDir dir;
  map::write_exr(dir.file("neutral.exr"), wavy_normals(64, 600, 0.2f, 0.3f));
  map::write_exr(dir.file("frown.exr"), wavy_normals(64, 600, 0.3f, 0.9f));
  pipeline::ExtractOptions opt;
  opt.sigmas = {1.0f, 4.0f};
  auto run = [&](const std::string& out, std::size_t budget, pipeline::ExtractFilesReport* r) {
    std::filesystem::create_directories(dir.path() / out);
    pipeline::ExtractFiles job;
    job.neutral = dir.file("neutral.exr");
    job.expressions = {{"frown", dir.file("frown.exr")}};
    job.out_dir = (dir.path() / out).string();
    graph::Executor ex({&runtime()}, {budget});
    *r = pipeline::extract_files(ex, job, opt);
    std::ifstream in(dir.path() / out / "detail_frown.exr", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  pipeline::ExtractFilesReport roomy, tight;
  const std::string want = run("roomy", 0, &roomy);
  CHECK(roomy.bands == 1);  // the default band holds the whole map
  const std::string got = run("tight", 1 << 20, &tight);
  CHECK(tight.bands > 1);
  CHECK(tight.band_rows >= 64);
  CHECK(tight.band_rows < 600);
  CHECK(got == want);
  CHECK_THROWS_WITH_AS(run("tiny", 64 << 10, &tight),
                       doctest::Contains("expected a larger --memory-budget"), graph::BudgetError);
}

TEST_CASE("box5 extraction in bands equals the whole-map extraction bit for bit") {
  test::ScratchDir dir;
  const int w = 96, h = 260;
  map::write_exr(dir.file("neutral.exr"), wavy_normals(w, h, 0.2f, 0.0f));
  map::write_exr(dir.file("smile.exr"), wavy_normals(w, h, 0.35f, 1.0f));
  pipeline::ExtractOptions opt;
  opt.sigmas = {2.0f, 6.0f};
  opt.numerics.blur = ops::BlurAlgorithm::box5;
  opt.file_precision = map::Precision::f32;
  pipeline::ExtractFiles job;
  job.neutral = dir.file("neutral.exr");
  job.expressions = {{"smile", dir.file("smile.exr")}};
  job.out_dir = dir.path().string();
  job.band_rows = 64;
  graph::Executor ex({&runtime()});
  const auto report = pipeline::extract_files(ex, job, opt);
  CHECK(report.bands == 5);
  // Both through the same file format (float logs), so that only the banding differs.
  const auto whole = whole_map_file(ex, dir, opt);
  const auto banded = pipeline::read_detail_maps(report.outputs.at(0));
  for (std::size_t s = 0; s < 2; ++s) {
    CAPTURE(s);
    CHECK(std::memcmp(banded.details[s].data(), whole.details[s].data(),
                      whole.details[s].byte_size()) == 0);
    CHECK(std::memcmp(banded.frames[s].data(), whole.frames[s].data(),
                      whole.frames[s].byte_size()) == 0);
  }
}
