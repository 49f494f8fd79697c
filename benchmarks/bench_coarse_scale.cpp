// furrow_bench_coarse_scale DETAIL.exr... [--factor F] [--bound DEGREES]
//
// Could a detail scale be held at a lower resolution (issue "Frames at the cost of their
// work", item 4)? For every scale of every detail file given, the logs are averaged over
// F x F blocks (the texels with confidence), then reconstructed bilinearly at the full size,
// and the rotation they make is compared with the stored one, texel by texel. Prints per scale
// the detail's own angle (99th percentile and largest), the reconstruction's error (99th and
// 99.9th percentiles and largest, in degrees), the share of texels whose error passes the
// bound, and, beside it for a float file, what storing the same logs as half would cost (the
// round-off of half at each texel's value, largest). A scale may be held at 1/F only where the
// error stays within the bound at every texel (docs/performance.md 6.4).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Imath/half.h>

#include "furrow/error.hpp"
#include "furrow/pipeline/detail_file.hpp"

using namespace furrow;

namespace {

constexpr double k_degrees = 180.0 / 3.14159265358979323846;

// The rotation between two log quaternions (x y z: half angle times axis), in degrees.
double angle_between(const double a[3], const double b[3]) {
  auto quat = [](const double l[3], double q[4]) {
    const double h = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    const double s = h > 1e-12 ? std::sin(h) / h : 1.0;
    q[0] = std::cos(h);
    q[1] = s * l[0];
    q[2] = s * l[1];
    q[3] = s * l[2];
  };
  double p[4], q[4];
  quat(a, p);
  quat(b, q);
  const double d = std::min(1.0, std::abs(p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]));
  return 2.0 * std::acos(d) * k_degrees;
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, std::size_t(p / 100.0 * double(v.size())));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

struct ScaleFigures {
  double own_p99 = 0, own_max = 0;
  double err_p99 = 0, err_p999 = 0, err_max = 0, over_bound = 0;
  double half_max = 0;
  std::size_t texels = 0;
};

ScaleFigures measure(const map::Map& logs_in, const map::Map& frames_in, int factor, double bound) {
  const map::Map logs = logs_in.converted(map::Precision::f32);
  const map::Map frames = frames_in.converted(map::Precision::f32);
  const int w = logs.width(), h = logs.height(), lc = logs.channels(), fc = frames.channels();
  const float* l = logs.f32();
  const float* f = frames.f32();
  const auto covered = [&](int x, int y) {
    return f[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * std::size_t(fc) + 3] > 0.0f;
  };
  // The block means, over the covered texels of each block.
  const int cw = (w + factor - 1) / factor, ch = (h + factor - 1) / factor;
  std::vector<double> coarse(std::size_t(cw) * std::size_t(ch) * 3, 0.0);
  for (int by = 0; by < ch; ++by)
    for (int bx = 0; bx < cw; ++bx) {
      double sum[3] = {0, 0, 0};
      int n = 0;
      for (int y = by * factor; y < std::min(h, (by + 1) * factor); ++y)
        for (int x = bx * factor; x < std::min(w, (bx + 1) * factor); ++x) {
          if (!covered(x, y)) continue;
          const float* t = l + (std::size_t(y) * std::size_t(w) + std::size_t(x)) * std::size_t(lc);
          for (int c = 0; c < 3; ++c) sum[c] += t[c];
          ++n;
        }
      for (int c = 0; c < 3; ++c)
        coarse[(std::size_t(by) * std::size_t(cw) + std::size_t(bx)) * 3 + std::size_t(c)] =
            n ? sum[c] / n : 0.0;
    }
  ScaleFigures s;
  std::vector<double> own, err;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!covered(x, y)) continue;
      // Bilinear between the block centres.
      const double u = std::clamp((x + 0.5) / factor - 0.5, 0.0, double(cw - 1));
      const double v = std::clamp((y + 0.5) / factor - 0.5, 0.0, double(ch - 1));
      const int x0 = int(u), y0 = int(v);
      const int x1 = std::min(x0 + 1, cw - 1), y1 = std::min(y0 + 1, ch - 1);
      const double fx = u - x0, fy = v - y0;
      double rec[3], orig[3], zero[3] = {0, 0, 0}, rounded[3];
      const float* t = l + (std::size_t(y) * std::size_t(w) + std::size_t(x)) * std::size_t(lc);
      for (int c = 0; c < 3; ++c) {
        const auto at = [&](int cx, int cy) {
          return coarse[(std::size_t(cy) * std::size_t(cw) + std::size_t(cx)) * 3 + std::size_t(c)];
        };
        rec[c] = (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) +
                 fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
        orig[c] = t[c];
        rounded[c] = double(float(half(t[c])));
      }
      own.push_back(angle_between(orig, zero));
      const double e = angle_between(orig, rec);
      err.push_back(e);
      if (e > bound) s.over_bound += 1;
      s.half_max = std::max(s.half_max, angle_between(orig, rounded));
    }
  s.texels = err.size();
  if (s.texels) s.over_bound /= double(s.texels);
  s.own_max = own.empty() ? 0 : *std::max_element(own.begin(), own.end());
  s.err_max = err.empty() ? 0 : *std::max_element(err.begin(), err.end());
  s.own_p99 = percentile(own, 99);
  s.err_p99 = percentile(err, 99);
  s.err_p999 = percentile(err, 99.9);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  int factor = 2;
  double bound = 1e-3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--factor" && i + 1 < argc)
      factor = std::atoi(argv[++i]);
    else if (a == "--bound" && i + 1 < argc)
      bound = std::atof(argv[++i]);
    else if (a.rfind("--", 0) != 0)
      files.push_back(a);
    else {
      std::fprintf(stderr, "furrow_bench_coarse_scale: unknown option or missing value: %s\n",
                   argv[i]);
      return 2;
    }
  }
  if (files.empty() || factor < 2 || !(bound > 0)) {
    std::fprintf(stderr,
                 "usage: furrow_bench_coarse_scale DETAIL.exr... [--factor F (2 or more)] "
                 "[--bound DEGREES (> 0)]\n");
    return 2;
  }
  try {
    std::printf(
        "each scale's logs averaged over %d x %d blocks, reconstructed bilinearly; "
        "bound %g degrees\n",
        factor, factor, bound);
    std::printf("%-28s %5s %6s %10s %10s %10s %10s %10s %9s %10s\n", "file", "scale", "sigma",
                "own p99", "own max", "err p99", "err p99.9", "err max", "> bound", "half max");
    bool any_within = false;
    for (const auto& file : files) {
      const auto d = pipeline::read_detail_maps(file, pipeline::DetailForm::logs);
      const std::string name = file.substr(file.find_last_of('/') + 1);
      for (std::size_t s = 0; s < d.details.size(); ++s) {
        const auto m = measure(d.details[s], d.frames[s], factor, bound);
        const bool within = m.err_max <= bound;
        any_within = any_within || within;
        char half_text[32];
        if (d.stored_half)
          std::snprintf(half_text, sizeof half_text, "%10s", "(is half)");
        else
          std::snprintf(half_text, sizeof half_text, "%9.5f°", m.half_max);
        std::printf("%-28s %5zu %6g %9.4f° %9.4f° %9.5f° %9.5f° %9.5f° %8.2f%% %s%s\n",
                    name.c_str(), s + 1, double(d.sigmas[s]), m.own_p99, m.own_max, m.err_p99,
                    m.err_p999, m.err_max, 100.0 * m.over_bound, half_text,
                    within ? "  within the bound" : "");
      }
    }
    std::printf("%s\n", any_within ? "some scale may be held at the lower resolution"
                                   : "no scale may be held at the lower resolution: every one "
                                     "errs past the bound somewhere");
  } catch (const Error& e) {
    std::fprintf(stderr, "furrow_bench_coarse_scale: %s\n", e.what());
    return int(e.code());
  }
  return 0;
}
