#include "furrow/pipeline/baked_maps_files.hpp"

#include <filesystem>

#include "furrow/error.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"

namespace furrow::pipeline {

std::string recorded_space(const std::string& path) {
  if (map::detect_format(path) != map::FileFormat::exr) return "";
  const auto attributes = map::read_exr_attributes(path);
  const auto it = attributes.find("furrow.space");
  return it == attributes.end() ? "" : it->second;
}

void require_atlas_map(const std::string& path, const std::string& role) {
  const std::string space = recorded_space(path);
  if (space.empty() || space.find("atlas") != std::string::npos) return;
  throw InputError(
      "'" + path + "' is a map in another layout than the atlas (furrow.space: " + space +
      "); expected " + role + " in furrow's atlas layout (furrow bake without --own-uvs)");
}

void require_one_space(const std::vector<std::string>& paths) {
  std::string first_path, first;
  for (const auto& p : paths) {
    const std::string space = recorded_space(p);
    if (space.empty()) continue;
    if (first.empty()) {
      first = space;
      first_path = p;
    } else if (space != first) {
      throw InputError("'" + p + "' is a map in another layout (furrow.space: " + space +
                       ") than '" + first_path + "' (" + first +
                       "); expected maps of one layout (all baked in the atlas, or all in one "
                       "face's own UVs)");
    }
  }
}

std::vector<std::string> write_baked_maps(const std::string& dir, const mesh::BakedMaps& b,
                                          const mesh::FaceTemplate& t,
                                          const BakedMapsFiles& files) {
  map::make_output_folder(dir, "pipeline::write_baked_maps()");
  std::vector<std::string> written;
  const auto file = [&](const char* name) {
    written.push_back((std::filesystem::path(dir) / name).string());
    return written.back();
  };
  map::ExrWriteOptions w;
  w.precision = files.precision;
  w.attributes = files.attributes;
  map::write_exr(file("normal.exr"), b.normal, w);
  map::write_exr(file("support.exr"), b.support, w);
  map::write_exr(file("transfer.exr"), b.transfer, w);
  std::vector<map::NamedLayer> layers{{"id", b.region_id}};
  const auto regions = t.regions();
  for (std::size_t r = 0; r < regions.size(); ++r)
    layers.push_back({regions[r], b.region_weights[r]});
  map::ExrWriteOptions rw = w;
  rw.attributes["furrow.regions"] = [&] {
    std::string s;
    for (std::size_t r = 0; r < regions.size(); ++r) s += (r ? "," : "") + regions[r];
    return s;
  }();
  map::write_exr(file("regions.exr"), layers, rw);
  map::ExrWriteOptions pw = w;
  pw.precision = map::Precision::f32;  // positions need float
  map::write_exr(file("position.exr"), b.position, pw);
  if (files.tangent) map::write_exr(file("tangent.exr"), b.tangent, pw);
  map::write_png(file("normal.png"), b.normal, 8, map::Encoding::normal);
  return written;
}

}  // namespace furrow::pipeline
