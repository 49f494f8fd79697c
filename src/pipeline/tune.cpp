#include "furrow/pipeline/tune.hpp"

#include <cstdio>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "furrow/error.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/ops/support.hpp"
#include "furrow/pipeline/extract.hpp"

namespace furrow::pipeline {
namespace {

constexpr float kConfidence = 0.5f;  // docs/method.md 2: texels below it get no detail
constexpr double kPi = 3.14159265358979323846;

// The skin-like workload: a sum of seeded plane waves with wavelengths from pores (4 texels at
// 4K) to furrows (a sixteenth of the map), slopes up to about 0.3, on an elliptic chart.
struct Workload {
  map::Map normals;  // 3 channels
  map::Map support;  // 1 channel
  ops::SupportedNormals prepared;
};

Workload make_workload(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  struct Wave {
    double kx, ky, phase, amplitude;
  };
  std::vector<Wave> waves;
  const double k = n / 4096.0;
  for (int i = 0; i < 16; ++i) {
    const double wavelength = std::max(2.5, 4.0 * k * std::pow(64.0, u(rng)));  // 4..256 at 4K
    const double angle = 2 * kPi * u(rng);
    const double f = 2 * kPi / wavelength;
    // Slopes of 0.02 to 0.08 for pores, falling as the square root of the wavelength to a
    // quarter of that for furrows, as on skin (the face's own curvature is quadratic at these
    // scales, which box5 blurs exactly like the Gaussian: the same variance).
    const double slope = (0.02 + 0.06 * u(rng)) * std::sqrt(4.0 * k / wavelength);
    waves.push_back({f * std::cos(angle), f * std::sin(angle), 2 * kPi * u(rng), slope / f});
  }
  Workload w{map::Map(n, n, 3), map::Map(n, n, 1), {}};
  const double cx = 0.5 * n, cy = 0.5 * n, ax = 0.45 * n, ay = 0.4 * n;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      double dx = 0, dy = 0;
      for (const Wave& v : waves) {
        const double c = v.amplitude * std::cos(v.kx * x + v.ky * y + v.phase);
        dx += c * v.kx, dy += c * v.ky;
      }
      const double l = std::sqrt(dx * dx + dy * dy + 1);
      w.normals.set(x, y, 0, float(-dx / l));
      w.normals.set(x, y, 1, float(-dy / l));
      w.normals.set(x, y, 2, float(1 / l));
      const double ex = (x + 0.5 - cx) / ax, ey = (y + 0.5 - cy) / ay;
      w.support.set(x, y, 0, ex * ex + ey * ey <= 1 ? 1.0f : 0.0f);
    }
  w.prepared = ops::supported_normals(w.normals, &w.support);
  return w;
}

struct Outputs {
  std::vector<map::Map> scales;   // N_1..N_n (4 channels)
  std::vector<map::Map> details;  // q_1..q_n
  map::Map blended;               // two scales' details blended as two expressions (log)
  map::Map composed;              // every scale composed
  map::Map applied;
};

ops::BlendInput blend_input(const std::vector<map::Map>& details) {
  return {{details[0], details.back()}, {}, {{0.7f}, {0.4f}}, ops::BlendMode::log};
}

Outputs run_workload(graph::Executor& ex, const Workload& w, const std::vector<float>& sigmas,
                     const ops::Numerics& nu, const ops::Schedule& sc) {
  Outputs o;
  for (float s : sigmas) o.scales.push_back(ops::blur(ex, w.prepared.map, s, true, nu, sc));
  for (std::size_t s = 0; s < sigmas.size(); ++s)
    o.details.push_back(ops::build_detail(ex, o.scales[s], s ? o.scales[s - 1] : w.prepared.map,
                                          kConfidence, nu, sc));
  o.blended = ops::blend(ex, blend_input(o.details), nu, sc);
  o.composed = ops::compose(ex, o.details, nu, sc);
  o.applied = ops::apply(ex, w.normals, o.composed, nullptr, nu, sc);
  return o;
}

// Angles from atan2 of the cross and dot products, not acos of the dot: acos loses all digits
// near 1, where float-rounding differences live.
double angle_deg(const map::Map& a, const map::Map& b, std::size_t i) {
  double x[3], y[3];
  for (int c = 0; c < 3; ++c) {
    x[c] = a.get(i * std::size_t(a.channels()) + std::size_t(c));
    y[c] = b.get(i * std::size_t(b.channels()) + std::size_t(c));
  }
  const double cx = x[1] * y[2] - x[2] * y[1], cy = x[2] * y[0] - x[0] * y[2],
               cz = x[0] * y[1] - x[1] * y[0];
  const double cross = std::sqrt(cx * cx + cy * cy + cz * cz);
  const double dot = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
  if (cross == 0 && dot == 0) return 0;  // both zero (off the chart)
  return std::atan2(cross, dot) * 180 / kPi;
}

// The rotation angle between two unit quaternions q and r (q and -q are the same rotation):
// 4 asin(|q - r| / 2) for the nearer sign, which keeps its digits near zero.
double quat_angle_deg(const map::Map& a, const map::Map& b, std::size_t i) {
  double minus = 0, plus = 0;
  for (int c = 0; c < 4; ++c) {
    const double x = a.get(4 * i + std::size_t(c)), y = b.get(4 * i + std::size_t(c));
    minus += (x - y) * (x - y), plus += (x + y) * (x + y);
  }
  return 4 * std::asin(std::min(1.0, 0.5 * std::sqrt(std::min(minus, plus)))) * 180 / kPi;
}

// Largest value and 99.9th percentile.
std::pair<double, double> max_and_p999(std::vector<double>& v) {
  if (v.empty()) return {0, 0};
  const std::size_t k = std::min(v.size() - 1, std::size_t(0.999 * double(v.size())));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  const double p = v[k];
  return {*std::max_element(v.begin() + std::ptrdiff_t(k), v.end()), p};
}

// The CPU references of one numerics choice: the blurred scales from the input as stored.
std::vector<map::Map> reference_scales(const Workload& w, const std::vector<float>& sigmas,
                                       const ops::Numerics& nu) {
  const map::Map in = w.prepared.map.converted(nu.storage);
  std::vector<map::Map> out;
  for (float s : sigmas)
    out.push_back(ops::blur_algorithm_for(nu.blur, s) == ops::BlurAlgorithm::box5
                      ? ops::box_blur_reference(in, s, true)
                      : ops::blur_reference(in, s, true));
  return out;
}

using Key = std::tuple<int, int, int, int, int>;
Key key_of(const ops::Schedule& s, const ops::Numerics& n) {
  return {s.tile_size, s.work_group_size, s.texels_per_item, int(n.storage), int(n.blur)};
}

// Float storage with the direct blur at every sigma (auto below its switch): the reference.
bool exact_at(const ops::Numerics& nu, const std::vector<float>& sigmas) {
  return nu.storage == map::Precision::f32 &&
         std::all_of(sigmas.begin(), sigmas.end(), [&](float s) {
           return ops::blur_algorithm_for(nu.blur, s) == ops::BlurAlgorithm::direct;
         });
}

bool same_numerics(const ops::Numerics& a, const ops::Numerics& b) {
  return a.storage == b.storage && a.blur == b.blur;
}

}  // namespace

TuneSpace tune_space(std::size_t max_work_group, int map_size, bool numerics) {
  TuneSpace s;
  for (int t : {256, 512, 1024, 2048, 4096})
    if (t <= std::max(256, map_size)) s.tile_sizes.push_back(t);
  for (int g : {0, 16, 32, 64, 128, 256})
    if (std::size_t(g) <= max_work_group) s.work_group_sizes.push_back(g);
  s.texels_per_item = {1, 2, 4, 8, 16};
  if (numerics) {
    for (auto p : {map::Precision::f32, map::Precision::f16})
      for (auto b :
           {ops::BlurAlgorithm::automatic, ops::BlurAlgorithm::direct, ops::BlurAlgorithm::box5})
        s.numerics.push_back(ops::Numerics{p, b});
  } else {
    s.numerics.push_back(ops::Numerics{});
  }
  return s;
}

TuneResult tune(graph::Executor& ex, const TuneSpace& space, const TuneOptions& opt,
                const std::function<void(const TuneCandidate&)>& on_candidate) {
  if (opt.map_size < 64 || opt.map_size > 16384)
    throw UsageError("pipeline::tune(): map size " + std::to_string(opt.map_size) +
                     " is out of range; expected 64..16384");
  if (opt.repeats < 1)
    throw UsageError("pipeline::tune(): repeats " + std::to_string(opt.repeats) +
                     "; expected at least 1");
  if (space.tile_sizes.empty() || space.work_group_sizes.empty() || space.texels_per_item.empty() ||
      space.numerics.empty())
    throw UsageError("pipeline::tune(): an empty search space");
  const Workload w = make_workload(opt.map_size, opt.seed);
  TuneResult result;
  result.sigmas = default_sigmas(opt.map_size);
  const TuneBounds bounds;

  std::map<std::pair<int, int>, std::vector<map::Map>> references;  // per numerics
  std::vector<map::Map> exact;                                      // float, direct
  auto references_of = [&](const ops::Numerics& nu) -> const std::vector<map::Map>& {
    auto& r = references[{int(nu.storage), int(nu.blur)}];
    if (r.empty()) r = reference_scales(w, result.sigmas, nu);
    return r;
  };

  std::map<Key, TuneCandidate> measured;
  auto measure = [&](const ops::Schedule& sc, const ops::Numerics& nu) -> const TuneCandidate& {
    const Key key = key_of(sc, nu);
    if (auto it = measured.find(key); it != measured.end()) return it->second;
    TuneCandidate c;
    c.schedule = sc;
    c.numerics = nu;
    try {
      // One untimed run (program builds, first touch of the buffers); each timed run frees the
      // last one's maps first, so that it reuses their memory as a pipeline's next frame does.
      Outputs out = run_workload(ex, w, result.sigmas, nu, sc);
      std::vector<double> ms;
      for (int i = 0; i < opt.repeats; ++i) {
        out = Outputs{};
        const auto t0 = std::chrono::steady_clock::now();
        out = run_workload(ex, w, result.sigmas, nu, sc);
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
      }
      std::sort(ms.begin(), ms.end());
      c.median_ms = ms[ms.size() / 2], c.min_ms = ms.front(), c.max_ms = ms.back();

      // The schedule's exactness: every output against the CPU reference of its numerics.
      const auto& ref = references_of(nu);
      std::vector<double> err;
      const std::size_t texels = w.normals.texel_count();
      for (std::size_t s = 0; s < ref.size(); ++s)
        for (std::size_t i = 0; i < texels; ++i)
          if (ref[s].get(4 * i + 3) >= kConfidence)
            err.push_back(angle_deg(out.scales[s], ref[s], i));
      for (std::size_t s = 0; s < out.details.size(); ++s) {
        const map::Map r = ops::build_detail_reference(
            out.scales[s], s ? out.scales[s - 1] : w.prepared.map, kConfidence);
        for (std::size_t i = 0; i < texels; ++i)
          if (w.support.get(i) > 0.5f) err.push_back(quat_angle_deg(out.details[s], r, i));
      }
      const map::Map rb = ops::blend_reference(blend_input(out.details));
      const map::Map rc = ops::compose_reference(out.details);
      for (std::size_t i = 0; i < texels; ++i)
        if (w.support.get(i) > 0.5f)
          err.push_back(quat_angle_deg(out.blended, rb, i)),
              err.push_back(quat_angle_deg(out.composed, rc, i));
      const map::Map ra = ops::apply_reference(w.normals, out.composed);
      for (std::size_t i = 0; i < texels; ++i)
        if (w.support.get(i) > 0.5f) err.push_back(angle_deg(out.applied, ra, i));
      std::tie(c.schedule_error_max, c.schedule_error_p999) = max_and_p999(err);
      const bool half = nu.storage == map::Precision::f16;
      if (c.schedule_error_max > (half ? bounds.schedule_half_max : bounds.schedule_float_max))
        c.rejected_because = "differs from the reference beyond float rounding";

      // Numerics that differ from float direct at some sigma: the ops' bounds against it.
      if (!exact_at(nu, result.sigmas)) {
        if (exact.empty())
          exact =
              reference_scales(w, result.sigmas, {map::Precision::f32, ops::BlurAlgorithm::direct});
        std::vector<double> inner, border;
        for (std::size_t s = 0; s < exact.size(); ++s)
          for (std::size_t i = 0; i < texels; ++i) {
            const float conf = exact[s].get(4 * i + 3);
            if (conf >= 0.999f)
              inner.push_back(angle_deg(out.scales[s], exact[s], i));
            else if (conf >= kConfidence)
              border.push_back(angle_deg(out.scales[s], exact[s], i));
          }
        c.numerics_error_inner = max_and_p999(inner).second;
        c.numerics_error_border = max_and_p999(border).second;
        if (c.numerics_error_inner > bounds.numerics_inner_p999 ||
            c.numerics_error_border > bounds.numerics_border_p999)
          c.rejected_because = "beyond the accuracy bound of its numerics";
      }
    } catch (const Error& e) {
      c.rejected_because = e.what();
    } catch (const std::exception& e) {
      c.rejected_because = e.what();
    }
    c.accepted = c.rejected_because.empty();
    result.tried.push_back(c);
    if (on_candidate) on_candidate(c);
    return measured.emplace(key, c).first->second;
  };

  const ops::Schedule built_in_schedule;
  const ops::Numerics built_in_numerics;
  result.built_in = measure(built_in_schedule, built_in_numerics);
  if (!result.built_in.accepted)
    throw InternalError("pipeline::tune(): the built-in schedule fails its own check: " +
                        result.built_in.rejected_because);
  // A candidate must beat the best so far by 2 %: less is within these machines' noise, and
  // the built-in schedule should not give way to a coin toss.
  auto better = [](const TuneCandidate& a, const TuneCandidate& b) {
    return a.accepted && a.median_ms < 0.98 * b.median_ms;
  };
  TuneCandidate best = result.built_in;

  if (opt.exhaustive) {
    for (const auto& nu : space.numerics)
      for (int t : space.tile_sizes)
        for (int g : space.work_group_sizes)
          for (int p : space.texels_per_item) {
            const auto& c = measure(ops::Schedule{t, g, p}, nu);
            if (better(c, best)) best = c;
          }
  } else {
    // Coordinate search: each axis in turn from the best so far, twice over, with the built-in
    // numerics; then each other numerics at the best schedule and, where one wins, its axes
    // once more.
    auto search = [&](const ops::Numerics& nu, int passes) {
      for (int pass = 0; pass < passes; ++pass)
        for (int axis = 0; axis < 3; ++axis) {
          const ops::Schedule from = best.schedule;
          const auto& values = axis == 0   ? space.texels_per_item
                               : axis == 1 ? space.work_group_sizes
                                           : space.tile_sizes;
          for (int v : values) {
            ops::Schedule s = from;
            (axis == 0 ? s.texels_per_item : axis == 1 ? s.work_group_size : s.tile_size) = v;
            const auto& c = measure(s, nu);
            if (better(c, best)) best = c;
          }
        }
    };
    search(built_in_numerics, 2);
    const TuneCandidate schedule_best = best;
    for (const auto& nu : space.numerics) {
      if (same_numerics(nu, built_in_numerics)) continue;
      const auto& c = measure(schedule_best.schedule, nu);
      if (better(c, best)) best = c;
    }
    if (!same_numerics(best.numerics, built_in_numerics)) search(best.numerics, 1);
  }
  result.best = best;
  return result;
}

std::string numerics_name(const ops::Numerics& n) {
  return std::string(map::to_string(n.storage)) + " " + ops::to_string(n.blur);
}

std::string format_tune_row(const TuneCandidate& c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%6d %6d %5d  %-12s", c.schedule.tile_size,
                c.schedule.work_group_size, c.schedule.texels_per_item,
                numerics_name(c.numerics).c_str());
  std::string line = buf;
  if (c.median_ms > 0)
    std::snprintf(buf, sizeof buf, " %9.1f %8.1f %8.1f  %9.2g %9.2g", c.median_ms, c.min_ms,
                  c.max_ms, c.schedule_error_max, c.schedule_error_p999);
  else
    std::snprintf(buf, sizeof buf, " %9s %8s %8s  %9s %9s", "-", "-", "-", "-", "-");
  line += buf;
  if (c.numerics_error_inner > 0 || c.numerics_error_border > 0)
    std::snprintf(buf, sizeof buf, " %7.3f/%-6.3f", c.numerics_error_inner,
                  c.numerics_error_border);
  else
    std::snprintf(buf, sizeof buf, " %14s", "");
  line += buf;
  return line + "  " + (c.accepted ? "ok" : "rejected: " + c.rejected_because);
}

}  // namespace furrow::pipeline
