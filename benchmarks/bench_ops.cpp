// furrow_bench_ops [--size N] [--repeats R] [--device SEL] [--json FILE]
//                  [--tile-size T] [--work-group W] [--texels-per-item P]   (the blur's schedule)
//
// Median, min and max milliseconds of the blur per sigma and of each elementwise quaternion op
// on an N x N float4 map, with Mpix/s and the ratio to a device copy of the same bytes
// (clEnqueueCopyBuffer, the bandwidth limit for elementwise ops). Host-device transfers are
// included: these are the ops as the pipeline calls them.
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "furrow/cl/runtime.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/quaternion_ops.hpp"

using namespace furrow;
namespace fcl = furrow::cl;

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

}  // namespace

int main(int argc, char** argv) {
  // As tools/furrow/main.cpp: keep freed maps in the process instead of faulting them in anew.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  int size = 2048, repeats = 5;
  ops::Schedule schedule;
  std::string device, json;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--size")
      size = std::atoi(argv[i + 1]);
    else if (a == "--repeats")
      repeats = std::atoi(argv[i + 1]);
    else if (a == "--device")
      device = argv[i + 1];
    else if (a == "--json")
      json = argv[i + 1];
    else if (a == "--texels-per-item")
      schedule.texels_per_item = std::atoi(argv[i + 1]);
    else if (a == "--work-group")
      schedule.work_group_size = std::atoi(argv[i + 1]);
    else if (a == "--tile-size")
      schedule.tile_size = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  fcl::Runtime rt(fcl::RuntimeOptions{device, ""});
  graph::Executor ex({&rt});  // one executor: buffer pools reused across calls, as in a pipeline
  std::printf("device: %s, map %dx%d float4, %d repeats\n", rt.info().name.c_str(), size, size,
              repeats);
  const map::Map a = random_quats(size, 1), b = random_quats(size, 2);
  const std::size_t bytes = a.byte_size();
  ::cl::Buffer src(rt.context(), CL_MEM_READ_WRITE, bytes),
      dst(rt.context(), CL_MEM_READ_WRITE, bytes);
  rt.queue().enqueueFillBuffer(src, 0.0f, 0, bytes);
  rt.queue().finish();
  const Stats copy = time_it(repeats, [&] {
    rt.queue().enqueueCopyBuffer(src, dst, 0, 0, bytes);
    rt.queue().finish();
  });
  const double mpix = double(size) * size / 1e6;
  std::ofstream out;
  if (!json.empty()) out.open(json, std::ios::app);
  std::printf("%-22s %10s %10s %10s %10s %12s\n", "op", "median ms", "min", "max", "Mpix/s",
              "x copy");
  auto report = [&](const std::string& name, const Stats& s, double copies) {
    const double ratio = s.median / (copy.median * copies);
    std::printf("%-22s %10.1f %10.1f %10.1f %10.1f %12.2f\n", name.c_str(), s.median, s.min, s.max,
                mpix / (s.median / 1e3), ratio);
    if (out)
      out << "{\"op\":\"" << name << "\",\"size\":" << size << ",\"median_ms\":" << s.median
          << ",\"min_ms\":" << s.min << ",\"max_ms\":" << s.max
          << ",\"mpix_s\":" << mpix / (s.median / 1e3) << ",\"ratio_to_copy\":" << ratio << "}\n";
  };
  report("device copy", copy, 1);
  for (float sigma : {2.0f, 4.0f, 8.0f, 16.0f})
    report("blur sigma " + std::to_string(int(sigma)),
           time_it(repeats, [&] { ops::blur(ex, a, sigma, true, {}, schedule); }), 2);
  report("build_detail", time_it(repeats, [&] { ops::build_detail(ex, a, b, 0.5f); }), 1.5);
  report("cancel object", time_it(repeats, [&] { ops::cancel(ex, a, b, ops::CancelForm::object); }),
         1.5);
  report("gain", time_it(repeats, [&] { ops::gain(ex, a, 2.0f); }), 1);
  report("compose 3", time_it(repeats, [&] { ops::compose(ex, {a, b, a}); }), 2);
  ops::BlendInput in{{a, b}, {}, {{1.0f}, {0.5f}}, ops::BlendMode::log};
  report("blend 2 log", time_it(repeats, [&] { ops::blend(ex, in); }), 1.5);
  report("apply", time_it(repeats, [&] { ops::apply(ex, a, b); }), 1.5);
  return 0;
}
