#include "furrow/pipeline/large_scale.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "furrow/error.hpp"

namespace furrow::pipeline {

const char* to_string(LargeScaleMode m) {
  switch (m) {
    case LargeScaleMode::automatic:
      return "auto";
    case LargeScaleMode::smooth:
      return "smooth";
    case LargeScaleMode::off:
      return "off";
  }
  return "?";
}

LargeScaleMode parse_large_scale_mode(const std::string& text, const std::string& what) {
  for (auto m : {LargeScaleMode::automatic, LargeScaleMode::smooth, LargeScaleMode::off})
    if (text == to_string(m)) return m;
  throw UsageError(what + ": '" + text + "', expected auto, smooth or off");
}

std::string LargeScaleRecord::attribute() const {
  switch (kind) {
    case Kind::none:
      return "none";
    case Kind::given:
      return "given coarse meshes";
    case Kind::diffusion: {
      char buf[160];
      std::snprintf(buf, sizeof buf, "diffusion sigma=%.17g time=%.17g steps=%d", sigma, time,
                    steps);
      return buf;
    }
  }
  return "none";
}

LargeScaleRecord LargeScaleRecord::parse(const std::string& text, const std::string& what) {
  LargeScaleRecord r;
  if (text == "none") return r;
  if (text == "given coarse meshes") {
    r.kind = Kind::given;
    return r;
  }
  double sigma = 0, time = 0;
  int steps = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "diffusion sigma=%lf time=%lf steps=%d%c", &sigma, &time, &steps,
                  &tail) == 3 &&
      sigma > 0 && std::isfinite(sigma) && time > 0 && std::isfinite(time) && steps >= 1 &&
      steps <= 1000) {
    r.kind = Kind::diffusion;
    r.sigma = sigma;
    r.time = time;
    r.steps = steps;
    return r;
  }
  throw InputError(what + ": furrow.large_scale is '" + text +
                   "', expected 'none', 'given coarse meshes' or 'diffusion sigma=S time=T "
                   "steps=K' (S, T > 0, K >= 1)");
}

double texel_size(const mesh::BakedMaps& b) {
  std::vector<double> d;
  const map::Map &p = b.position, &s = b.support;
  const int w = p.width(), h = p.height();
  const auto on = [&](int x, int y) { return s.get(x, y, 0) > 0.5f; };
  const auto dist = [&](int x0, int y0, int x1, int y1) {
    double sum = 0;
    for (int k = 0; k < 3; ++k) sum += std::pow(double(p.get(x1, y1, k) - p.get(x0, y0, k)), 2);
    return std::sqrt(sum);
  };
  for (int y = 0; y + 1 < h; ++y)
    for (int x = 0; x + 1 < w; ++x) {
      if (!on(x, y)) continue;
      if (on(x + 1, y)) d.push_back(dist(x, y, x + 1, y));
      if (on(x, y + 1)) d.push_back(dist(x, y, x, y + 1));
    }
  if (d.empty())
    throw InputError(
        "pipeline::texel_size(): the neutral covers no two neighbouring texels of the atlas; "
        "expected a face that the atlas maps");
  std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
  return d[d.size() / 2];
}

namespace {

std::string degrees(const mesh::NormalChange& c) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "mean %.2f deg, 95th percentile %.2f deg", c.mean_degrees,
                c.p95_degrees);
  return buf;
}

mesh::Mesh with_positions(const mesh::Mesh& m, std::vector<mesh::Vec3> positions) {
  mesh::Mesh out = m;
  out.positions = std::move(positions);
  // The file's normals were the detailed shape's.
  out.normals.clear();
  out.triangle_normals.clear();
  return out;
}

}  // namespace

ExampleLargeScale as_given(const mesh::Mesh& neutral, const std::vector<mesh::Mesh>& expressions) {
  ExampleLargeScale out;
  out.neutral = neutral;
  out.expressions = expressions;
  return out;
}

ExampleLargeScale split_examples(const mesh::Mesh& neutral,
                                 const mesh::Correspondence& neutral_atlas,
                                 const std::vector<std::string>& names,
                                 const std::vector<mesh::Mesh>& expressions, double sigma,
                                 const LargeScaleOptions& o, const Log& log) {
  if (names.size() != expressions.size())
    throw InternalError("pipeline::split_examples(): names and expressions differ in count");
  ExampleLargeScale out = as_given(neutral, expressions);
  if (o.mode == LargeScaleMode::off) {
    if (log) log("large scale: the example meshes as they are (the split is off)");
    return out;
  }
  if (!(sigma > 0) || !std::isfinite(sigma))
    throw InternalError("pipeline::split_examples(): sigma " + std::to_string(sigma));
  const double time = mesh::diffusion_time(sigma);
  const auto start = std::chrono::steady_clock::now();
  const mesh::LargeScaleFilter L(neutral, time, o.steps, "the neutral");
  const auto on_face = neutral_atlas.input_in_atlas();
  std::vector<std::vector<mesh::Vec3>> smoothed{L.apply(neutral.positions, "the neutral")};
  out.removed.push_back(mesh::normal_change(neutral, smoothed[0], on_face));
  for (std::size_t i = 0; i < expressions.size(); ++i) {
    const std::string what = "'" + names[i] + "'";
    smoothed.push_back(L.apply(expressions[i].positions, what));
    out.removed.push_back(mesh::normal_change(expressions[i], smoothed.back(), on_face));
  }
  double worst = 0;
  for (const auto& r : out.removed) worst = std::max(worst, r.p95_degrees);
  const bool apply = o.mode == LargeScaleMode::smooth || worst > o.bound_degrees;
  if (log) {
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "large scale: smoothing for the coarsest detail scale (%.4g mesh units, "
                  "diffusion time %.4g; %zu vertices, %.1f s) turns the examples' normals by:",
                  sigma, time, neutral.positions.size(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    log(buf);
    for (std::size_t k = 0; k < out.removed.size(); ++k)
      log("  " + (k == 0 ? std::string("the neutral") : "'" + names[k - 1] + "'") + ": " +
          degrees(out.removed[k]));
    std::snprintf(buf, sizeof buf, "%.2f deg", o.bound_degrees);
    log(apply ? std::string("large scale: the examples carry detail in their geometry (above ") +
                    buf + "): transferring their smoothed shapes, the coarsest detail against them"
              : std::string("large scale: the examples' meshes are coarse (at most ") + buf +
                    "): transferred as they are");
  }
  if (!apply) {
    out.removed.clear();
    return out;
  }
  out.record.kind = LargeScaleRecord::Kind::diffusion;
  out.record.sigma = sigma;
  out.record.time = time;
  out.record.steps = o.steps;
  out.neutral = with_positions(neutral, std::move(smoothed[0]));
  for (std::size_t i = 0; i < expressions.size(); ++i)
    out.expressions[i] = with_positions(expressions[i], std::move(smoothed[i + 1]));
  return out;
}

ExampleLargeScale given_large_scale(const mesh::Mesh& neutral, const mesh::Mesh& coarse_neutral,
                                    const std::vector<std::string>& names,
                                    const std::vector<mesh::Mesh>& coarse_expressions) {
  if (names.size() != coarse_expressions.size())
    throw InternalError("pipeline::given_large_scale(): names and meshes differ in count");
  const auto check = [&](const mesh::Mesh& m, const std::string& what) {
    if (m.positions.size() != neutral.positions.size())
      throw InputError("pipeline::given_large_scale(): the coarse mesh of " + what + " has " +
                       std::to_string(m.positions.size()) + " vertices, expected " +
                       std::to_string(neutral.positions.size()) +
                       " (the detailed neutral's topology: vertex i is vertex i)");
  };
  check(coarse_neutral, "the neutral");
  ExampleLargeScale out;
  out.record.kind = LargeScaleRecord::Kind::given;
  out.neutral = coarse_neutral;
  for (std::size_t i = 0; i < names.size(); ++i) {
    check(coarse_expressions[i], "'" + names[i] + "'");
    out.expressions.push_back(coarse_expressions[i]);
  }
  return out;
}

ExampleLargeScale replay_large_scale(const LargeScaleRecord& record, const mesh::Mesh& neutral,
                                     const std::vector<std::string>& names,
                                     const std::vector<mesh::Mesh>& expressions,
                                     const std::string& detail_file) {
  ExampleLargeScale out = as_given(neutral, expressions);
  out.record = record;
  if (record.kind == LargeScaleRecord::Kind::given)
    throw InputError("'" + detail_file +
                     "' was extracted with coarse example meshes given beside the detailed ones "
                     "(furrow.large_scale); expected them again for its transfer");
  if (record.kind == LargeScaleRecord::Kind::none) return out;
  const mesh::LargeScaleFilter L(neutral, record.time, record.steps, "the neutral");
  out.neutral = with_positions(neutral, L.apply(neutral.positions, "the neutral"));
  for (std::size_t i = 0; i < expressions.size(); ++i)
    out.expressions[i] =
        with_positions(expressions[i], L.apply(expressions[i].positions, "'" + names[i] + "'"));
  return out;
}

}  // namespace furrow::pipeline
