// furrow_bench_ops [--size N] [--repeats R] [--device SEL] [--json FILE] [--skip-extract]
//                  [--tile-size T] [--work-group W] [--texels-per-item P]   (the ops' schedule)
//
// The schedule is the device's tuning profile (`furrow tune`), else the built-in one, unless
// given; the first line says which. The last lines hold the measured ratios to the targets of
// README.md ("Benchmarks"), each met or missed by how much.
// Median, min and max milliseconds of the blur per sigma (float and half storage) and of each
// elementwise quaternion op on an N x N float4 map (default 4096), with Mpix/s, effective GB/s
// and two ratios measured in the same run: to a device copy of the same bytes
// (clEnqueueCopyBuffer, the bandwidth limit; a blur moves its map twice) and, for the blur, to
// OpenCV's cv::GaussianBlur on the same image (zero borders), the faster of one call (which runs
// on one thread) and row bands on all cores. Host-device transfers are included: these are the
// ops as the pipeline calls them.
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "furrow/graph/executor.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/quaternion_log_maps.hpp"
#include "furrow/ops/quaternion_log_ops.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "furrow/pipeline/extract_files.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

using namespace furrow;
namespace opencl = furrow::opencl;

namespace {

struct Stats {
  double median, min, max;
};

Stats time_it(int repeats, const std::function<void()>& f) {
  f();  // warm-up: program builds, first-touch of buffers
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms.front(), ms.back()};
}

map::Map random_quats(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  map::Map m(n, n, 4);
  for (std::size_t i = 0; i < m.texel_count(); ++i) {
    float q[4] = {0.1f * g(rng), 0.1f * g(rng), 0.1f * g(rng), 1.0f};
    const float l = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int c = 0; c < 4; ++c) m.f32()[4 * i + std::size_t(c)] = q[c] / l;
  }
  return m;
}

// OpenCV's blur of the same float4 image: one call, and row bands (each with a halo of the
// radius) on every core; the faster is the anchor. Large sigmas get one timed run.
Stats opencv_blur(const cv::Mat& img, float sigma, int repeats) {
  const int r = ops::blur_radius(sigma), k = 2 * r + 1;
  const int runs = sigma >= 16 ? 1 : repeats;
  cv::Mat dst(img.size(), img.type());
  const Stats one = time_it(
      runs, [&] { cv::GaussianBlur(img, dst, cv::Size(k, k), sigma, sigma, cv::BORDER_CONSTANT); });
  const int threads = int(std::max(1u, std::thread::hardware_concurrency()));
  const int bands = 2 * threads, rows = (img.rows + bands - 1) / bands;
  const Stats banded = time_it(runs, [&] {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        for (int b = t; b < bands; b += threads) {
          const int y0 = b * rows, y1 = std::min(img.rows, y0 + rows);
          if (y0 >= y1) continue;
          const int h0 = std::max(0, y0 - r), h1 = std::min(img.rows, y1 + r);
          cv::Mat part;
          cv::GaussianBlur(img.rowRange(h0, h1), part, cv::Size(k, k), sigma, sigma,
                           cv::BORDER_CONSTANT | cv::BORDER_ISOLATED);
          part.rowRange(y0 - h0, y1 - h0).copyTo(dst.rowRange(y0, y1));
        }
      });
    for (auto& p : pool) p.join();
  });
  return one.median < banded.median ? one : banded;
}

// The targets of README.md ("Benchmarks"), from the rows measured in this run: each ratio, its
// limit, and met or missed by how much.
void print_targets(const std::map<std::string, std::pair<double, double>>& rows) {
  std::printf("\ntargets (ratios measured in this run):\n");
  auto line = [](const std::string& what, double ratio, double limit) {
    std::printf(
        "  %-58s %6.2f  (target <= %.2f: %s)\n", what.c_str(), ratio, limit,
        ratio <= limit
            ? "met"
            : ("missed by " + std::to_string(int(100 * (ratio / limit - 1) + 0.5)) + " %").c_str());
  };
  auto get = [&](const std::string& name) {
    const auto it = rows.find(name);
    return it == rows.end() ? std::pair<double, double>{0, 0} : it->second;
  };
  for (const char* s : {"direct float sigma 2", "direct float sigma 4"})
    line(std::string(s) + ": x the two-pass floor (2 copies)", get(s).second, 1.5);
  for (const char* st : {"float", "half"}) {
    const std::string base = std::string("auto ") + st;
    line(base + " (the default): sigma 64 / sigma 8",
         get(base + " sigma 64").first / get(base + " sigma 8").first, 1.5);
  }
  for (const char* op :
       {"build_detail", "cancel object", "cancel frame", "frame_carry", "gain", "compose 3",
        "blend 2 log", "apply", "frame_carry_log", "blend_logs 2 + gain"})
    line(std::string(op) + ": x a copy of its bytes", get(op).second, 1.5);
}

}  // namespace

int main(int argc, char** argv) {
  // As tools/furrow/main.cpp: keep freed maps in the process instead of faulting them in anew.
  int size = 4096, repeats = 3;
  int tile_size = 0, work_group = -1, texels_per_item = 0;
  bool skip_extract = false;
  std::string device, json;
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--skip-extract") {
      skip_extract = true;
      --i;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "missing value for %s\n", argv[i]);
      return 2;
    }
    if (a == "--size")
      size = std::atoi(argv[i + 1]);
    else if (a == "--repeats")
      repeats = std::atoi(argv[i + 1]);
    else if (a == "--device")
      device = argv[i + 1];
    else if (a == "--json")
      json = argv[i + 1];
    else if (a == "--texels-per-item")
      texels_per_item = std::atoi(argv[i + 1]);
    else if (a == "--work-group")
      work_group = std::atoi(argv[i + 1]);
    else if (a == "--tile-size")
      tile_size = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  // As tools/furrow/main.cpp: freed maps stay in the process, so that no output is faulted in
  // anew (without it, 8192 runs took 5x as long, in page faults).
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  opencl::Runtime rt(opencl::RuntimeOptions{device, ""});
  graph::Executor ex({&rt});  // one executor: buffer pools reused across calls, as in a pipeline
  const ops::ProfileChoice profile = ops::load_profile(rt.info());
  ops::Schedule schedule = profile.profile.schedule;
  if (tile_size) schedule.tile_size = tile_size;
  if (work_group != -1) schedule.work_group_size = work_group;
  if (texels_per_item) schedule.texels_per_item = texels_per_item;
  ops::validate(schedule);
  std::printf("device: %s, map %dx%d float4, %d repeats\n", rt.info().name.c_str(), size, size,
              repeats);
  std::printf("schedule: tile %d, work-group %d, texels per item %d (tuning profile: %s%s)\n",
              schedule.tile_size, schedule.work_group_size, schedule.texels_per_item,
              ops::to_string(profile.match),
              profile.path.empty() ? "" : (", " + profile.path).c_str());
  const map::Map a = random_quats(size, 1), b = random_quats(size, 2);
  const std::size_t bytes = a.byte_size();
  const Stats copy = [&] {  // the two buffers are released after (2 GB at 8192)
    cl::Buffer src(rt.context(), CL_MEM_READ_WRITE, bytes),
        dst(rt.context(), CL_MEM_READ_WRITE, bytes);
    rt.queue().enqueueFillBuffer(src, 0.0f, 0, bytes);
    rt.queue().finish();
    return time_it(repeats, [&] {
      rt.queue().enqueueCopyBuffer(src, dst, 0, 0, bytes);
      rt.queue().finish();
    });
  }();
  const double mpix = double(size) * size / 1e6;
  std::ofstream out;
  if (!json.empty()) out.open(json, std::ios::app);
  std::printf("%-22s %10s %9s %9s %9s %8s %8s %9s\n", "op", "median ms", "min", "max", "Mpix/s",
              "GB/s", "x copy", "x OpenCV");
  // `maps`: how many maps of the size of `a` the op reads plus writes (a copy moves 2).
  std::map<std::string, std::pair<double, double>> rows;  // name -> (median ms, x copy)
  auto report = [&](const std::string& name, const Stats& s, double maps, double opencv_ms) {
    const double ratio = s.median / (copy.median * maps / 2);
    const double gbs = maps * double(bytes) / (s.median / 1e3) / 1e9;
    rows[name] = {s.median, maps > 0 ? ratio : 0.0};
    std::printf("%-22s %10.1f %9.1f %9.1f %9.1f", name.c_str(), s.median, s.min, s.max,
                mpix / (s.median / 1e3));
    if (maps > 0)
      std::printf(" %8.1f %8.2f", gbs, ratio);
    else
      std::printf(" %8s %8s", "-", "-");  // not a bandwidth-bound op: no copy ratio
    if (opencv_ms > 0) std::printf(" %9.2f", s.median / opencv_ms);
    std::printf("\n");
    std::fflush(stdout);
    if (out) {
      out << "{\"op\":\"" << name << "\",\"size\":" << size << ",\"median_ms\":" << s.median
          << ",\"min_ms\":" << s.min << ",\"max_ms\":" << s.max
          << ",\"mpix_s\":" << mpix / (s.median / 1e3) << ",\"tile_size\":" << schedule.tile_size
          << ",\"work_group\":" << schedule.work_group_size
          << ",\"texels_per_item\":" << schedule.texels_per_item;
      if (maps > 0) out << ",\"gb_s\":" << gbs << ",\"ratio_to_copy\":" << ratio;
      if (opencv_ms > 0) out << ",\"ratio_to_opencv\":" << s.median / opencv_ms;
      out << "}\n";
    }
  };
  report("device copy", copy, 2, 0);
  const cv::Mat img(size, size, CV_32FC4, const_cast<float*>(a.f32()));
  const std::vector<float> sigmas{2.0f, 4.0f, 8.0f, 16.0f, 32.0f, 64.0f};
  for (float sigma : sigmas) {
    const Stats cv_stats = opencv_blur(img, sigma, repeats);
    report("opencv sigma " + std::to_string(int(sigma)), cv_stats, 4, 0);
    for (auto storage : {map::Precision::f32, map::Precision::f16}) {
      const map::Map in = a.converted(storage);
      const double maps = storage == map::Precision::f32 ? 4 : 2;  // half moves half the bytes
      // direct and box5 as such; auto (the default) is one of them per sigma, so its line is
      // the one it picks, under its own name.
      for (auto algorithm : {ops::BlurAlgorithm::direct, ops::BlurAlgorithm::box5}) {
        const ops::Numerics nu{storage, algorithm};
        const std::string name = std::string(ops::to_string(algorithm)) + " " +
                                 map::to_string(storage) + " sigma " + std::to_string(int(sigma));
        report(name, time_it(repeats, [&] { ops::blur(ex, in, sigma, true, nu, schedule); }), maps,
               cv_stats.median);
        if (ops::blur_algorithm_for(ops::BlurAlgorithm::automatic, sigma) == algorithm)
          rows["auto " + std::string(map::to_string(storage)) + " sigma " +
               std::to_string(int(sigma))] = rows[name];
      }
    }
  }
  const ops::Numerics nu;
  report("build_detail", time_it(repeats, [&] { ops::build_detail(ex, a, b, 0.5f, nu, schedule); }),
         3, 0);
  report("cancel object",
         time_it(repeats,
                 [&] {
                   ops::cancel(ex, a, b, ops::CancelForm::object, nullptr, nullptr, nu, schedule);
                 }),
         3, 0);
  // The frame form's ops read the neutral's and the expression's blurred normals too (a and b
  // stand in for them: any unit float4 maps).
  report("cancel frame",
         time_it(repeats,
                 [&] { ops::cancel(ex, a, b, ops::CancelForm::frame, &a, &b, nu, schedule); }),
         5, 0);
  report("frame_carry", time_it(repeats, [&] { ops::frame_carry(ex, a, b, a, nu, schedule); }), 4,
         0);
  report("gain", time_it(repeats, [&] { ops::gain(ex, a, 2.0f, nu, schedule); }), 2, 0);
  const std::vector<map::Map> scales{a, b, a};
  report("compose 3", time_it(repeats, [&] { ops::compose(ex, scales, nu, schedule); }), 4, 0);
  ops::BlendInput in{{a, b}, {}, {{1.0f}, {0.5f}}, ops::BlendMode::log};
  report("blend 2 log", time_it(repeats, [&] { ops::blend(ex, in, nu, schedule); }), 3, 0);
  report("apply", time_it(repeats, [&] { ops::apply(ex, a, b, nullptr, nu, schedule); }), 3, 0);
  // The transfer's ops on the details' logs (3 channels: 0.75 of a float4 map).
  const map::Map la = ops::log_map(a), lb = ops::log_map(b);
  report("frame_carry_log",
         time_it(repeats, [&] { ops::frame_carry_log(ex, la, a, b, nu, schedule); }), 3.5, 0);
  ops::BlendLogsInput lin{{la, lb}, {}, {{1.0f}, {0.5f}}, ops::BlendMode::log, 2.0f};
  report("blend_logs 2 + gain", time_it(repeats, [&] { ops::blend_logs(ex, lin, nu, schedule); }),
         2.5, 0);

  if (!skip_extract) {
    // Extraction as `furrow extract` runs it: a neutral and 3 expressions from half EXR files to
    // detail files, 3 scales at the default sigmas for the size, in bands (files in a scratch
    // folder; one timed run after a warm-up, since it is long).
    const auto scratch = std::filesystem::temp_directory_path() / "furrow-bench-extract";
    std::filesystem::create_directories(scratch);
    pipeline::ExtractFiles job;
    map::ExrWriteOptions half;
    half.precision = map::Precision::f16;
    for (int f = 0; f < 4; ++f) {
      map::Map n(size, size, 3);
      for (std::size_t i = 0; i < n.texel_count(); ++i) {
        const float* q = (f % 2 ? b : a).f32() + 4 * i;  // small random tilts of (0, 0, 1)
        n.set(3 * i + 0, q[0] * (1 + f));
        n.set(3 * i + 1, q[1] * (1 + f));
        n.set(3 * i + 2, 1.0f);
      }
      const std::string path = (scratch / ("face" + std::to_string(f) + ".exr")).string();
      map::write_exr(path, n, half);
      if (f == 0)
        job.neutral = path;
      else
        job.expressions.push_back({"e" + std::to_string(f), path});
    }
    job.out_dir = scratch.string();
    pipeline::ExtractOptions eo;
    eo.schedule = schedule;
    const Stats extract = time_it(1, [&] { pipeline::extract_files(ex, job, eo); });
    report("extract 1+3, 3 scales", extract, 0, 0);
    std::filesystem::remove_all(scratch);
  }
  print_targets(rows);
  return 0;
}
