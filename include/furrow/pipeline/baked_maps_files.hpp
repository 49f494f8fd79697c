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

// The layout an EXR records (furrow.space: "atlas", "the face's own UVs", "tangent plane ..."),
// "" for a file without it (another tool's, a PNG).
std::string recorded_space(const std::string& path);

// An input that must be a map in the atlas (resample's): an EXR whose furrow.space says another
// layout (a bake with --own-uvs, a frame's own-UV or tangent-space map) is refused, naming the
// file, its furrow.space and `role`. Files without the attribute are taken as they are.
void require_atlas_map(const std::string& path, const std::string& role);

// Maps that must share one layout (extract's neutral and expressions): two that record
// different ones (an atlas bake beside an --own-uvs one) are refused, naming both.
void require_one_space(const std::vector<std::string>& paths);

// Writes the maps into `dir` (created if missing); returns the files written.
std::vector<std::string> write_baked_maps(const std::string& dir, const mesh::BakedMaps& baked,
                                          const mesh::FaceTemplate& t, const BakedMapsFiles& files);

}  // namespace furrow::pipeline
