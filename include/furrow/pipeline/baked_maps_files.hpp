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

// Writes the maps into `dir` (created if missing); returns the files written.
std::vector<std::string> write_baked_maps(const std::string& dir, const mesh::BakedMaps& baked,
                                          const mesh::FaceTemplate& t, const BakedMapsFiles& files);

}  // namespace furrow::pipeline
