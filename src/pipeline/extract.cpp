#include "furrow/pipeline/extract.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/ops/blur.hpp"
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

namespace {
std::string join(const std::vector<float>& v) {
  std::ostringstream out;
  for (std::size_t i = 0; i < v.size(); ++i) out << (i ? "," : "") << v[i];
  return out.str();
}
}  // namespace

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

map::ExrWriteOptions detail_write_options(const std::vector<float>& sigmas,
                                          const ExtractOptions& options,
                                          const std::map<std::string, std::string>& extra) {
  map::ExrWriteOptions w;
  w.precision = options.numerics.storage;
  w.attributes = ops::provenance(options.numerics);
  w.attributes["furrow.version"] = FURROW_VERSION;
  w.attributes["furrow.content"] = "detail quaternions (x y z w) s1..sn, frames f1..fn";
  w.attributes["furrow.space"] = "object";
  w.attributes["furrow.sigmas"] = join(sigmas);
  w.attributes["furrow.cancel"] = ops::to_string(options.form);
  w.attributes["furrow.confidence_threshold"] = std::to_string(options.confidence_threshold);
  for (const auto& [k, v] : extra) w.attributes[k] = v;
  return w;
}

void write_detail_maps(const std::string& path, const DetailMaps& maps,
                       const ExtractOptions& options,
                       const std::map<std::string, std::string>& extra_attributes) {
  std::vector<map::NamedLayer> layers;
  for (std::size_t s = 0; s < maps.details.size(); ++s)
    layers.push_back({"s" + std::to_string(s + 1), maps.details[s]});
  for (std::size_t s = 0; s < maps.frames.size(); ++s)
    layers.push_back({"f" + std::to_string(s + 1), maps.frames[s]});
  auto w = detail_write_options(maps.sigmas, options, extra_attributes);
  // What the maps say of themselves (furrow.template, furrow.large_scale: extract_details), where
  // this writer and the caller say nothing else.
  for (const auto& [k, v] : maps.attributes) w.attributes.emplace(k, v);
  map::write_exr(path, layers, w);
}

DetailMaps read_detail_maps(const std::string& path) {
  map::ExrLayout layout;
  const auto names = map::list_exr_layers(path);
  std::vector<std::string> wanted;
  for (int s = 1;; ++s) {
    const std::string n = "s" + std::to_string(s);
    if (std::find(names.begin(), names.end(), n) == names.end()) break;
    wanted.push_back(n);
  }
  const std::size_t scales = wanted.size();
  if (scales == 0)
    throw InputError("pipeline::read_detail_maps(): " + path +
                     " has no layer s1; expected a detail map written by furrow extract");
  for (std::size_t s = 1; s <= scales; ++s) wanted.push_back("f" + std::to_string(s));
  auto layers = map::read_exr_layers(path, wanted, map::Precision::f32, &layout);
  DetailMaps out;
  out.attributes = layout.attributes;
  for (std::size_t s = 0; s < scales; ++s) {
    if (layers[s].map.channels() != 4 || layers[scales + s].map.channels() != 4)
      throw InputError("pipeline::read_detail_maps(): " + path + " layer s" +
                       std::to_string(s + 1) + " or f" + std::to_string(s + 1) +
                       " does not have 4 channels (x y z w)");
    out.details.push_back(std::move(layers[s].map));
    out.frames.push_back(std::move(layers[scales + s].map));
  }
  if (auto it = out.attributes.find("furrow.sigmas"); it != out.attributes.end()) {
    std::istringstream in(it->second);
    std::string item;
    while (std::getline(in, item, ',')) out.sigmas.push_back(std::stof(item));
  }
  return out;
}

}  // namespace furrow::pipeline
