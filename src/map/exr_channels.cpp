#include "exr_channels.hpp"

#include <algorithm>
#include <cctype>

#include "furrow/error.hpp"

namespace furrow::map::detail {
namespace {

const char* const k_xyzw[] = {"x", "y", "z", "w"};
const char* const k_rgba[] = {"R", "G", "B", "A"};

}  // namespace

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

std::string layer_label(const std::string& layer) {
  return layer.empty() ? std::string("main layer (R G B A, X Y Z W, Y or one channel)")
                       : "layer " + quoted(layer);
}

std::vector<std::string> channel_names_for_write(const std::string& layer, int channels) {
  std::vector<std::string> names;
  if (layer.empty()) {
    if (channels == 1) return {"Y"};
    for (int c = 0; c < channels; ++c) names.emplace_back(k_rgba[c]);
  } else {
    for (int c = 0; c < channels; ++c) names.push_back(layer + "." + k_xyzw[c]);
  }
  return names;
}

void check_layer_name(const std::string& path, const std::string& name) {
  const bool bad_char = std::any_of(name.begin(), name.end(), [](char ch) {
    return std::isspace(static_cast<unsigned char>(ch)) ||
           std::iscntrl(static_cast<unsigned char>(ch));
  });
  if (!name.empty() && (bad_char || name.front() == '.' || name.back() == '.' ||
                        name.find("..") != std::string::npos)) {
    throw InputError("map::write_exr(): layer name " + quoted(name) + " for '" + path +
                     "' is not valid: expected no spaces or control characters and dots only "
                     "between words (e.g. 's1' or 'detail.s1')");
  }
}

std::vector<std::string> find_layer_channels(const Imf::ChannelList& list,
                                             const std::string& layer) {
  using Suffixes = std::vector<const char*>;
  // X Y Z before Y alone, so that an XYZ file is not read as luminance.
  static const std::vector<Suffixes> k_main = {
      {"R", "G", "B", "A"}, {"X", "Y", "Z", "W"}, {"Y", "A"}, {"x", "y", "z", "w"}};
  static const std::vector<Suffixes> k_named = {
      {"x", "y", "z", "w"}, {"R", "G", "B", "A"}, {"X", "Y", "Z", "W"}, {"Y", "A"}};
  const std::string prefix = layer.empty() ? std::string() : layer + ".";
  for (const Suffixes& suffixes : layer.empty() ? k_main : k_named) {
    std::vector<std::string> names;
    for (const char* s : suffixes) {
      std::string n = prefix + s;
      if (list.findChannel(n) == nullptr) break;
      names.push_back(std::move(n));
    }
    if (!names.empty()) return names;
  }
  if (layer.empty()) {
    auto it = list.begin();
    if (it != list.end()) {
      auto second = it;
      ++second;
      if (second == list.end()) return {it.name()};
    }
  }
  return {};
}

std::vector<std::string> layers_of(const Imf::ChannelList& list) {
  std::vector<std::string> layers;
  for (auto it = list.begin(); it != list.end(); ++it) {
    const std::string name = it.name();
    const std::size_t dot = name.rfind('.');
    std::string layer = dot == std::string::npos ? std::string() : name.substr(0, dot);
    if (std::find(layers.begin(), layers.end(), layer) == layers.end()) {
      layers.push_back(std::move(layer));
    }
  }
  return layers;
}

std::string join_channels(const Imf::ChannelList& list) {
  std::string text;
  int n = 0;
  for (auto it = list.begin(); it != list.end(); ++it, ++n) {
    if (n == 24) return text + ", ...";
    text += (text.empty() ? "" : ", ") + std::string(it.name());
  }
  return text.empty() ? std::string("none") : text;
}

}  // namespace furrow::map::detail
