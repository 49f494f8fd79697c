#include "furrow/pipeline/extract.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <utility>

#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/ops/blur.hpp"
#include "furrow/ops/quaternion_log_maps.hpp"
#include "furrow/ops/support.hpp"

namespace furrow::pipeline {

std::vector<float> default_sigmas(int map_size) {
  // On small maps the finer scales would fall under half a texel: they are held at half a texel
  // and then at least 1.5 times the scale before, so that the scales still increase.
  const float k = float(map_size) / 4096.0f;
  std::vector<float> s{4.0f * k, 16.0f * k, 64.0f * k};
  s[0] = std::max(0.5f, s[0]);
  for (std::size_t i = 1; i < s.size(); ++i) s[i] = std::max(s[i], 1.5f * s[i - 1]);
  return s;
}

std::vector<float> resolve_sigmas(const ExtractOptions& o, int w, int h) {
  auto s = o.sigmas.empty() ? default_sigmas(std::max(w, h)) : o.sigmas;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (!(s[i] > s[i - 1]))
      throw UsageError("pipeline::extract(): sigmas must increase; got " +
                       std::to_string(s[i - 1]) + " then " + std::to_string(s[i]));
  if (s.empty()) throw UsageError("pipeline::extract(): at least one sigma is needed");
  // Within the map, as a job's maps.sigmas: a blur wider than the map has nothing to detail.
  for (float sigma : s)
    if (!(sigma > 0 && sigma <= float(std::max(w, h))))
      throw UsageError("pipeline::extract(): sigma " + number_text(sigma) +
                       " texels, expected above 0 and at most the maps' size (" +
                       std::to_string(w) + " x " + std::to_string(h) + ")");
  return s;
}

namespace {

// N_n from the face's large scale (normals, support): its own support as the confidence, for
// the large scale reaches the surface's border, where the blur's share of the kernel falls, so
// that detail there is counted once too.
map::Map large_scale_normals(const map::Map& large_scale, int width, int height,
                             const ExtractOptions& options) {
  if (large_scale.width() != width || large_scale.height() != height || large_scale.channels() != 4)
    throw InternalError("pipeline::build_scales(): the large scale's normals are " +
                        std::to_string(large_scale.width()) + " x " +
                        std::to_string(large_scale.height()) + " x " +
                        std::to_string(large_scale.channels()) + ", expected the face's size, 4");
  map::Map support_of(large_scale.width(), large_scale.height(), 1);
  for (std::size_t k = 0; k < support_of.texel_count(); ++k)
    support_of.set(k, large_scale.get(4 * k + 3));
  return ops::supported_normals(large_scale, &support_of).map.converted(options.numerics.storage);
}

}  // namespace

ScaleStack build_scales(const ops::Target& target, const map::Map& normals, const map::Map* support,
                        const ExtractOptions& options, const map::Map* large_scale) {
  auto prepared = ops::supported_normals(normals, support);
  ScaleStack stack;
  stack.sigmas = resolve_sigmas(options, normals.width(), normals.height());
  stack.bad_normals = prepared.bad_count;
  stack.normals.emplace_back();  // N_0, the prepared map itself once the blurs have read it
  // The large scale stands for the last blur, which is then not made.
  const std::size_t blurs = stack.sigmas.size() - (large_scale ? 1 : 0);
  for (std::size_t i = 0; i < blurs; ++i)
    stack.normals.push_back(
        ops::blur(target, prepared.map, stack.sigmas[i], true, options.numerics, options.schedule));
  stack.normals[0] = prepared.map.precision() == options.numerics.storage
                         ? std::move(prepared.map)
                         : prepared.map.converted(options.numerics.storage);
  if (large_scale)
    stack.normals.push_back(
        large_scale_normals(*large_scale, normals.width(), normals.height(), options));
  return stack;
}

std::vector<map::Map> raw_details(const ops::Target& target, const ScaleStack& face,
                                  const ExtractOptions& options) {
  std::vector<map::Map> out;
  for (std::size_t s = 1; s < face.normals.size(); ++s)
    out.push_back(ops::build_detail(target, face.normals[s], face.normals[s - 1],
                                    options.confidence_threshold, options.numerics,
                                    options.schedule));
  return out;
}

namespace {

// The cancelled detail qhat_s of scale s (1-based) from both faces' scales s-1 and s.
map::Map cancelled_detail(const ops::Target& target, const ScaleStack& neutral,
                          const ScaleStack& expression, std::size_t s,
                          const ExtractOptions& options, const map::Map* stretch) {
  map::Map q0 = ops::build_detail(target, neutral.normals[s], neutral.normals[s - 1],
                                  options.confidence_threshold, options.numerics, options.schedule);
  if (stretch) {
    // q_0^f(x) = exp(f(x) log q_0(x)): the log blend of one map with the stretch as its
    // only region weight.
    ops::BlendInput in;
    in.details.push_back(std::move(q0));
    in.regions.push_back(*stretch);
    in.weights = {{1.0f}};
    q0 = ops::blend(target, in, options.numerics, options.schedule);
  }
  const map::Map qi =
      ops::build_detail(target, expression.normals[s], expression.normals[s - 1],
                        options.confidence_threshold, options.numerics, options.schedule);
  return ops::cancel(target, qi, q0, options.form, &neutral.normals[s], &expression.normals[s],
                     options.numerics, options.schedule);
}

// `m` in precision p, `m` emptied (moved where it already is in p).
map::Map let_go(map::Map& m, map::Precision p) {
  map::Map out = m.precision() == p ? std::move(m) : m.converted(p);
  m = map::Map();
  return out;
}

void check_scale_counts(const ScaleStack& neutral, const ScaleStack& expression) {
  if (neutral.normals.size() != expression.normals.size())
    throw InternalError(
        "pipeline::extract_expression(): neutral and expression have different "
        "scale counts");
}

}  // namespace

DetailMaps extract_expression(const ops::Target& target, const ScaleStack& neutral,
                              const ScaleStack& expression, const ExtractOptions& options,
                              const map::Map* stretch) {
  check_scale_counts(neutral, expression);
  DetailMaps out;
  out.sigmas = expression.sigmas;
  for (std::size_t s = 1; s < expression.normals.size(); ++s) {
    out.details.push_back(cancelled_detail(target, neutral, expression, s, options, stretch));
    out.frames.push_back(expression.normals[s]);
  }
  return out;
}

DetailMaps extract_expression_logs(const ops::Target& target, const ScaleStack& neutral,
                                   map::Map normals, map::Map support, map::Map large_scale,
                                   const ExtractOptions& options, const map::Map* stretch,
                                   map::Precision precision) {
  const int w = normals.width(), h = normals.height();
  const auto sigmas = resolve_sigmas(options, w, h);
  const std::size_t n = sigmas.size();
  if (neutral.normals.size() != n + 1)
    throw InternalError(
        "pipeline::extract_expression_logs(): neutral and expression have different scale "
        "counts");
  // The face's scales as build_scales makes them, each made when first read and let go when no
  // later scale reads it: N_0 (the prepared map, which the blurs read) and N_1 at the first
  // scale, not all n + 1 at once.
  ScaleStack face;
  face.sigmas = sigmas;
  face.normals.resize(n + 1);
  if (!large_scale.empty()) {
    face.normals[n] = large_scale_normals(large_scale, w, h, options);
    large_scale = map::Map();
  }
  auto prepared = ops::supported_normals(normals, support.empty() ? nullptr : &support);
  normals = map::Map();
  support = map::Map();
  const bool same_precision = prepared.map.precision() == options.numerics.storage;
  if (!same_precision) face.normals[0] = prepared.map.converted(options.numerics.storage);
  const auto blurs_left = [&](std::size_t from) {
    for (std::size_t k = from; k <= n; ++k)
      if (face.normals[k].empty()) return true;
    return false;
  };
  const auto make = [&](std::size_t s) {
    if (s == 0 && same_precision) return;  // N_0 is the prepared map itself
    if (face.normals[s].empty())
      face.normals[s] =
          ops::blur(target, prepared.map, sigmas[s - 1], true, options.numerics, options.schedule);
  };
  DetailMaps out;
  out.sigmas = sigmas;
  out.form = DetailForm::logs;
  for (std::size_t s = 1; s <= n; ++s) {
    make(s);
    if (s == 1 && same_precision) face.normals[0] = std::move(prepared.map);
    out.details.push_back(
        ops::log_map(cancelled_detail(target, neutral, face, s, options, stretch)));
    if (out.details.back().precision() != precision)
      out.details.back() = out.details.back().converted(precision);
    // N_{s-1} is read by no later scale (N_s is, by the next as its finer one): it becomes
    // the frame of scale s-1, or (N_0) goes, or, while blurs are still to be made from it,
    // stays as the prepared map.
    out.frames.push_back(map::Map());
    if (s >= 2) {
      out.frames[s - 2] = let_go(face.normals[s - 1], precision);
    } else if (same_precision && blurs_left(2)) {
      prepared.map = std::move(face.normals[0]);
      face.normals[0] = map::Map();
    } else {
      face.normals[0] = map::Map();
    }
    if (!blurs_left(s + 1)) prepared.map = map::Map();
  }
  if (!out.frames.empty()) out.frames.back() = let_go(face.normals.back(), precision);
  return out;
}

DetailMaps as_logs(DetailMaps maps) {
  if (maps.form == DetailForm::logs) return maps;
  for (auto& d : maps.details) d = ops::log_map(d);
  maps.form = DetailForm::logs;
  return maps;
}

DetailMaps in_precision(DetailMaps maps, map::Precision p) {
  for (auto* v : {&maps.details, &maps.frames})
    for (auto& m : *v)
      if (m.precision() != p) m = m.converted(p);
  return maps;
}

std::size_t DetailMaps::bytes() const {
  std::size_t n = 0;
  for (const auto* v : {&details, &frames})
    for (const auto& m : *v) n += m.byte_size();
  for (const auto* v : {&sparse_details, &sparse_frames})
    for (const auto& m : *v) n += m.byte_size();
  return n;
}

int DetailMaps::size() const {
  if (!details.empty()) return details[0].width();
  return sparse_details.empty() ? 0 : sparse_details[0].width();
}

std::size_t DetailMaps::scale_count() const {
  return details.empty() ? sparse_details.size() : details.size();
}

std::vector<DetailMaps> as_logs(std::vector<DetailMaps> maps) {
  for (auto& m : maps) m = as_logs(std::move(m));
  return maps;
}

}  // namespace furrow::pipeline
