#include "furrow/pipeline/detail_file.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/ops/quaternion_log_maps.hpp"

namespace furrow::pipeline {
namespace {

std::string join(const std::vector<float>& v) {
  std::ostringstream out;
  for (std::size_t i = 0; i < v.size(); ++i) out << (i ? "," : "") << v[i];
  return out.str();
}

bool has(const std::vector<std::string>& names, const std::string& n) {
  return std::find(names.begin(), names.end(), n) != names.end();
}

// The scale count of a file whose detail layers are named prefix1, prefix2, ...
std::size_t count_scales(const std::vector<std::string>& names, const std::string& prefix) {
  std::size_t s = 0;
  while (has(names, prefix + std::to_string(s + 1))) ++s;
  return s;
}

// A detail layer's values are what furrow writes: logs no longer than a half turn's pi/2 (with
// half's rounding), unit quaternions, unit or zero frame normals with a confidence in [0, 1],
// all finite. A file that holds anything else would put NaN or wild rotations into every frame
// with exit 0; it is refused naming the file, the layer, the texel and the value.
void check_values(const char* fn, const std::string& path, const std::string& layer,
                  const map::Map& m, bool frame) {
  const int c = m.channels();
  const float* v = m.f32();
  for (std::size_t i = 0; i < m.texel_count(); ++i) {
    const float* t = v + std::size_t(c) * i;
    double sq = 0;
    bool finite = true;
    for (int k = 0; k < c; ++k) finite = finite && std::isfinite(t[k]);
    for (int k = 0; k < (frame ? 3 : c); ++k) sq += double(t[k]) * t[k];
    const double len = std::sqrt(sq);
    const char* expected = nullptr;
    if (!finite)
      expected = "finite values";
    else if (frame &&
             !((len < 1e-3 || std::abs(len - 1) < 1e-2) && t[3] >= -1e-3f && t[3] <= 1.001f))
      expected = "a unit (or zero) normal and a confidence in [0, 1]";
    else if (!frame && c == 3 && len > 1.5707963 + 2e-3)
      expected = "a log of at most pi/2 (half a turn)";
    else if (!frame && c == 4 && std::abs(len - 1) > 1e-2)
      expected = "a unit quaternion";
    if (!expected) continue;
    std::string values;
    for (int k = 0; k < c; ++k) values += (k ? " " : "") + std::to_string(t[k]);
    throw InputError(std::string(fn) + ": " + path + " layer " + layer + " at texel (" +
                     std::to_string(i % std::size_t(m.width())) + ", " +
                     std::to_string(i / std::size_t(m.width())) + ") holds (" + values +
                     "); expected " + expected + ", as furrow extract writes");
  }
}

}  // namespace

std::vector<std::pair<std::string, int>> detail_layers(std::size_t scales) {
  std::vector<std::pair<std::string, int>> layers;
  for (std::size_t s = 1; s <= scales; ++s) layers.push_back({"l" + std::to_string(s), 3});
  for (std::size_t s = 1; s <= scales; ++s) layers.push_back({"f" + std::to_string(s), 4});
  return layers;
}

std::vector<map::Map> detail_file_maps(DetailMaps maps) {
  if (maps.details.size() != maps.frames.size())
    throw InternalError("pipeline::detail_file_maps(): " + std::to_string(maps.details.size()) +
                        " detail scales but " + std::to_string(maps.frames.size()) + " frames");
  std::vector<map::Map> out;
  for (auto& q : maps.details)
    out.push_back(maps.form == DetailForm::logs ? std::move(q) : ops::log_map(q));
  for (auto& f : maps.frames) out.push_back(std::move(f));
  return out;
}

void check_detail_codec(const ExtractOptions& options) {
  const bool exact = map::is_lossless(options.file_compression) ||
                     (options.file_compression == map::ExrCompression::pxr24 &&
                      options.file_precision == map::Precision::f16);  // pxr24 keeps half
  if (!exact)
    throw UsageError(std::string("pipeline::check_detail_codec(): compression ") +
                     map::to_string(options.file_compression) + " with " +
                     map::to_string(options.file_precision) +
                     " channels would change the details; expected a lossless codec (none, rle, "
                     "zips, zip, piz; pxr24 for half)");
}

map::ExrWriteOptions detail_write_options(const std::vector<float>& sigmas,
                                          const ExtractOptions& options,
                                          const std::map<std::string, std::string>& extra) {
  check_detail_codec(options);
  map::ExrWriteOptions w;
  w.precision = options.file_precision;
  w.compression = options.file_compression;
  w.zip_level = options.file_zip_level;
  w.attributes = ops::provenance(options.numerics);
  w.attributes["furrow.version"] = FURROW_VERSION;
  w.attributes["furrow.detail_format"] = std::to_string(kDetailFormat);
  w.attributes["furrow.content"] =
      "log detail quaternions (x y z: half angle times axis) l1..ln, frames (x y z confidence) "
      "f1..fn";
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
  const auto names = detail_layers(maps.details.size());
  auto file_maps = detail_file_maps(maps);
  std::vector<map::NamedLayer> layers;
  for (std::size_t i = 0; i < names.size(); ++i)
    layers.push_back({names[i].first, std::move(file_maps[i])});
  auto w = detail_write_options(maps.sigmas, options, extra_attributes);
  // What the maps say of themselves (furrow.template, furrow.large_scale: extract_details), where
  // this writer and the caller say nothing else.
  for (const auto& [k, v] : maps.attributes) w.attributes.emplace(k, v);
  map::write_exr(path, layers, w);
}

bool is_detail_file(const std::vector<std::string>& layers) {
  return (has(layers, "l1") || has(layers, "s1")) && has(layers, "f1");
}

DetailMaps read_detail_maps(const std::string& path, DetailForm form) {
  const char* fn = "pipeline::read_detail_maps()";
  const auto names = map::list_exr_layers(path);
  // Format 2 holds logs (l), format 1 quaternions (s).
  const bool logs = has(names, "l1");
  const std::string prefix = logs ? "l" : "s";
  const int channels = logs ? 3 : 4;
  const std::size_t scales = count_scales(names, prefix);
  if (scales == 0)
    throw InputError(std::string(fn) + ": " + path +
                     " has no layer l1 (nor s1, as older files); expected a detail file written "
                     "by furrow extract");
  std::vector<std::string> wanted;
  for (std::size_t s = 1; s <= scales; ++s) wanted.push_back(prefix + std::to_string(s));
  for (std::size_t s = 1; s <= scales; ++s) {
    wanted.push_back("f" + std::to_string(s));
    if (!has(names, wanted.back()))
      throw InputError(std::string(fn) + ": " + path + " has " + prefix + std::to_string(s) +
                       " but no frame layer f" + std::to_string(s) +
                       "; expected a detail file written by furrow extract");
  }
  map::ExrLayout layout;
  auto layers = map::read_exr_layers(path, wanted, map::Precision::f32, &layout);
  DetailMaps out;
  out.attributes = layout.attributes;
  out.form = form;
  out.stored_half = layout.all_half;
  for (std::size_t s = 0; s < scales; ++s) {
    if (layers[s].map.channels() != channels || layers[scales + s].map.channels() != 4)
      throw InputError(std::string(fn) + ": " + path + " layer " + prefix + std::to_string(s + 1) +
                       " or f" + std::to_string(s + 1) + " does not have " +
                       std::to_string(channels) + " and 4 channels (" +
                       (logs ? "x y z" : "x y z w") + "; x y z confidence)");
    map::Map& d = layers[s].map;
    check_values(fn, path, wanted[s], d, false);
    check_values(fn, path, wanted[scales + s], layers[scales + s].map, true);
    if (form == DetailForm::logs)
      out.details.push_back(logs ? std::move(d) : ops::log_map(d));
    else
      out.details.push_back(logs ? ops::exp_map(d) : std::move(d));
    out.frames.push_back(std::move(layers[scales + s].map));
  }
  if (auto it = out.attributes.find("furrow.sigmas"); it != out.attributes.end()) {
    std::istringstream in(it->second);
    std::string item;
    try {
      while (std::getline(in, item, ',')) out.sigmas.push_back(std::stof(item));
    } catch (const std::exception&) {
      throw InputError(std::string(fn) + ": " + path + " has furrow.sigmas '" + it->second +
                       "'; expected numbers separated by commas");
    }
  }
  if (out.sigmas.size() != scales)
    throw InputError(std::string(fn) + ": " + path + " lists " + std::to_string(out.sigmas.size()) +
                     " sigmas in furrow.sigmas for " + std::to_string(scales) +
                     " scales; expected one per scale");
  return out;
}

}  // namespace furrow::pipeline
