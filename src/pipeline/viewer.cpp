#include "furrow/pipeline/viewer.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"
#include "furrow/pipeline/frame_output.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;
namespace {

constexpr int k_proxy_max = 1024;

// A box-filtered copy `factor` times smaller (3 or 1 channels); normals renormalized.
map::Map proxy(const map::Map& m, int factor, bool normals) {
  if (factor == 1) return m;
  const int w = m.width() / factor, h = m.height() / factor, c = m.channels();
  map::Map out(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::vector<double> sum(std::size_t(c), 0.0);
      for (int dy = 0; dy < factor; ++dy)
        for (int dx = 0; dx < factor; ++dx)
          for (int k = 0; k < c; ++k)
            sum[std::size_t(k)] += m.get(x * factor + dx, y * factor + dy, k);
      double l = 0;
      for (double v : sum) l += v * v;
      l = normals && l > 0 ? std::sqrt(l) : double(factor * factor);
      for (int k = 0; k < c; ++k) out.set(x, y, k, float(sum[std::size_t(k)] / l));
    }
  return out;
}

void write_text(const std::string& path, const std::string& text) {
  map::AtomicFile f(path);
  {
    std::ofstream out(f.temp_path(), std::ios::binary);
    out << text;
    if (!out.flush())
      throw OutputError("pipeline::write_viewer(): cannot write '" + f.temp_path() + "'");
  }
  f.commit();
}

}  // namespace

std::vector<std::string> write_viewer(const std::string& dir, const EnginePack& pack,
                                      const Sequence& sequence,
                                      const std::map<int, map::Map>& exact,
                                      const std::string& target_name, std::string& why) {
  std::vector<std::string> written;
  if (viewer_files().empty()) {
    why =
        "furrow was built without web/'s npm packages (three.js): no viewer (bash "
        "tools/install.sh installs them, then rebuild)";
    return written;
  }
  if (exact.empty()) {
    why = "no frame was measured (--evaluate 0): no viewer, whose timeline shows those frames";
    return written;
  }
  const fs::path root = fs::path(dir) / "viewer";
  for (const char* sub : {"", "frames", "addons/loaders", "addons/controls", "addons/utils"}) {
    map::make_output_folder((root / sub).string(), "pipeline::write_viewer()");
  }
  for (const auto& [name, bytes] : viewer_files()) {
    write_text((root / name).string(), bytes);
    written.push_back((root / name).string());
  }
  int factor = 1;
  while (pack.size / factor > k_proxy_max && pack.size % (2 * factor) == 0) factor *= 2;
  const auto png = [&](const std::string& name, const map::Map& m, bool normals) {
    const auto path = (root / name).string();
    map::write_png(path, proxy(m, factor, normals), 8,
                   normals ? map::Encoding::normal : map::Encoding::value);
    written.push_back(path);
    return name;
  };

  nlohmann::ordered_json j;
  j["target"] = target_name;
  j["size"] = pack.size / factor;
  j["gltf"] = "../target.glb";
  j["heat_max_degrees"] = 10;
  // The first face tile's maps (EnginePack::tiles): the skin's, which the viewer shows.
  j["tile"] = pack.tiles.front();
  const auto skin = [&](const map::Map& m) { return pack_tile(pack, m, 0); };
  j["base"] = png("base.png", skin(pack.base), true);
  nlohmann::ordered_json maps = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < pack.wrinkle_maps.size(); ++k)
    maps.push_back(png("wrinkle_" + std::to_string(k) + ".png", skin(pack.wrinkle_maps[k]), true));
  j["maps"] = maps;
  // The masks the expressions use, and each expression's as indices into them.
  std::vector<int> mask_index(pack.region_names.size(), -1);
  nlohmann::ordered_json masks = nlohmann::ordered_json::array();
  for (const auto& e : pack.expressions)
    for (int r : e.regions)
      if (mask_index[std::size_t(r)] < 0) {
        mask_index[std::size_t(r)] = int(masks.size());
        const std::string& name = pack.region_names[std::size_t(r)];
        masks.push_back({{"name", name},
                         {"file", png("mask_" + name + ".png",
                                      skin(pack.region_masks[std::size_t(r)]), false)}});
      }
  j["masks"] = masks;
  nlohmann::ordered_json exprs = nlohmann::ordered_json::array(),
                         names = nlohmann::ordered_json::array();
  for (const auto& e : pack.expressions) {
    nlohmann::ordered_json m = nlohmann::ordered_json::array();
    for (int r : e.regions) m.push_back(mask_index[std::size_t(r)]);
    exprs.push_back({{"name", e.name}, {"map", e.map}, {"masks", m}});
    names.push_back(e.name);
  }
  j["expressions"] = exprs;
  j["names"] = names;
  // The timeline is the whole take (its morph weights, the real-time blend); furrow's exact maps
  // and their heat are those of the measured frames.
  for (const auto& [frame, m] : exact)
    if (std::find(sequence.frames.begin(), sequence.frames.end(), frame) == sequence.frames.end())
      throw InputError("pipeline::write_viewer(): frame " + std::to_string(frame) +
                       " is not in the take");
  j["fps"] = sequence.fps;
  j["measured"] = exact.size();
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const int frame = sequence.frames[i];
    nlohmann::ordered_json f = {{"frame", frame},
                                {"time", double(frame - sequence.frames.front()) / sequence.fps},
                                {"weights", sequence.weights[i]}};
    if (const auto m = exact.find(frame); m != exact.end())
      f["exact"] = png("frames/" + frame_file_stem("exact", frame) + ".png", skin(m->second), true);
    frames.push_back(f);
  }
  j["frames"] = frames;
  write_text((root / "viewer.json").string(), j.dump(1) + "\n");
  written.push_back((root / "viewer.json").string());
  // The maps an earlier export of more frames or expressions wrote (exact.NNNN.png,
  // wrinkle_K.png, mask_NAME.png) go: a folder that mixed two exports would show them. Only
  // the names the viewer writes; any other file is left.
  const std::set<std::string> now(written.begin(), written.end());
  const auto ours = [](const std::string& name, const char* stem) {
    return name.rfind(stem, 0) == 0 && name.size() > 4 &&
           name.compare(name.size() - 4, 4, ".png") == 0;
  };
  for (const auto& [folder, stems] : std::vector<std::pair<fs::path, std::vector<const char*>>>{
           {root / "frames", {"exact."}}, {root, {"wrinkle_", "mask_"}}}) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
      const std::string name = e.path().filename().string();
      if (now.count(e.path().string())) continue;
      for (const char* stem : stems)
        if (ours(name, stem)) fs::remove(e.path(), ec);
    }
  }
  return written;
}

}  // namespace furrow::pipeline
