// A face's baked maps as files (`furrow bake`): normal.exr, support.exr, transfer.exr,
// regions.exr (id and one layer per template region), position.exr (float), optionally
// tangent.exr, and normal.png, in one folder.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "furrow/map/exr_io.hpp"
#include "furrow/mesh/bake.hpp"

namespace furrow::pipeline {

struct BakedMapsFiles {
  map::Precision precision = map::Precision::f32;  // EXR channels (positions are always float)
  std::map<std::string, std::string> attributes;   // provenance in every EXR
  bool tangent = false;                            // also tangent.exr (dP/du)
};

// An input that must be a map in the atlas (extract's maps, resample's): an EXR whose
// furrow.space says another layout (a bake with --own-uvs, a frame's own-UV or tangent-space
// map, a detail file) is refused, naming the file, its furrow.space and `role`. Files without
// the attribute (another tool's, a PNG) are taken as they are.
void require_atlas_map(const std::string& path, const std::string& role);

// Writes the maps into `dir` (created if missing); returns the files written.
std::vector<std::string> write_baked_maps(const std::string& dir, const mesh::BakedMaps& baked,
                                          const mesh::FaceTemplate& t, const BakedMapsFiles& files);

}  // namespace furrow::pipeline
