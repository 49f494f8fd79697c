#include "furrow/pipeline/extract.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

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
  return s;
}

ScaleStack build_scales(const ops::Target& target, const map::Map& normals, const map::Map* support,
                        const ExtractOptions& options, const map::Map* large_scale) {
  auto prepared = ops::supported_normals(normals, support);
  ScaleStack stack;
  stack.sigmas = resolve_sigmas(options, normals.width(), normals.height());
  stack.bad_normals = prepared.bad_count;
  stack.normals.push_back(prepared.map.converted(options.numerics.storage));
  for (float sigma : stack.sigmas)
    stack.normals.push_back(
        ops::blur(target, prepared.map, sigma, true, options.numerics, options.schedule));
  if (large_scale) {
    if (large_scale->width() != normals.width() || large_scale->height() != normals.height() ||
        large_scale->channels() != 4)
      throw InternalError(
          "pipeline::build_scales(): the large scale's normals are " +
          std::to_string(large_scale->width()) + " x " + std::to_string(large_scale->height()) +
          " x " + std::to_string(large_scale->channels()) + ", expected the face's size, 4");
    // Its own support as the confidence: the large scale reaches the surface's border, where
    // the blur's share of the kernel falls, so that detail there is counted once too.
    map::Map support_of(large_scale->width(), large_scale->height(), 1);
    for (std::size_t k = 0; k < support_of.texel_count(); ++k)
      support_of.set(k, large_scale->get(4 * k + 3));
    stack.normals.back() =
        ops::supported_normals(*large_scale, &support_of).map.converted(options.numerics.storage);
  }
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

DetailMaps extract_expression(const ops::Target& target, const ScaleStack& neutral,
                              const ScaleStack& expression, const ExtractOptions& options,
                              const map::Map* stretch) {
  if (neutral.normals.size() != expression.normals.size())
    throw InternalError(
        "pipeline::extract_expression(): neutral and expression have different "
        "scale counts");
  auto q0 = raw_details(target, neutral, options);
  if (stretch)
    for (auto& q : q0) {
      // q_0^f(x) = exp(f(x) log q_0(x)): the log blend of one map with the stretch as its
      // only region weight.
      ops::BlendInput in;
      in.details.push_back(std::move(q));
      in.regions.push_back(*stretch);
      in.weights = {{1.0f}};
      q = ops::blend(target, in, options.numerics, options.schedule);
    }
  const auto qi = raw_details(target, expression, options);
  DetailMaps out;
  out.sigmas = expression.sigmas;
  for (std::size_t s = 0; s < qi.size(); ++s) {
    const auto& n0 = neutral.normals[s + 1];
    const auto& ni = expression.normals[s + 1];
    out.details.push_back(ops::cancel(target, qi[s], q0[s], options.form, &n0, &ni,
                                      options.numerics, options.schedule));
    out.frames.push_back(ni);
  }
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
