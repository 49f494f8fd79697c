// The detail file: one EXR per expression holding what the transfer consumes of it
// (docs/method.md 3). Format 2, what furrow writes:
//   l1..ln  the log of the cancelled detail quaternion per scale (3 channels: x y z, half the
//           angle times the axis; ops::log_map), finest first;
//   f1..fn  the example's frame per scale (4 channels: the blurred normal x y z and its
//           confidence), which the frame-form transfer carries the details from;
// stored at ExtractOptions::file_precision (half by default: within the stated bound, README
// "Detail files"), compressed as ExtractOptions says (rle by default), with provenance attributes
// (furrow version, sigmas, cancel form, numerics, coordinate space, furrow.detail_format = 2).
// Format 1 (furrow 0.x before it): s1..sn, the detail quaternions (4 channels: x y z w), and the
// same frames; still read.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "furrow/map/exr_io.hpp"
#include "furrow/pipeline/extract.hpp"

namespace furrow::pipeline {

constexpr int kDetailFormat = 2;

// The layers of a detail file of `scales` scales, in the order detail_file_maps gives them:
// (name, channels).
std::vector<std::pair<std::string, int>> detail_layers(std::size_t scales);

// `maps` as the layers of detail_layers(): logs of the details (as they are, or of the
// quaternions), then the frames; what `maps` holds is moved, not copied.
std::vector<map::Map> detail_file_maps(DetailMaps maps);

// Throws UsageError when the options' codec would not give the stored values back exactly;
// detail_write_options() checks it too.
void check_detail_codec(const ExtractOptions& options);

// The EXR options and provenance attributes of a detail file. Throws UsageError on a codec that
// would not give the stored values back exactly.
map::ExrWriteOptions detail_write_options(const std::vector<float>& sigmas,
                                          const ExtractOptions& options,
                                          const std::map<std::string, std::string>& extra);

// Writes `maps` as a detail file: the attributes of detail_write_options, then
// `extra_attributes`, then the maps' own attributes where neither sets the key.
void write_detail_maps(const std::string& path, const DetailMaps& maps,
                       const ExtractOptions& options,
                       const std::map<std::string, std::string>& extra_attributes = {});

// Reads a detail file of either format, its details in `form` (float unit quaternions, or
// their logs as the file holds them). Throws InputError naming the file when it is not one.
DetailMaps read_detail_maps(const std::string& path, DetailForm form = DetailForm::quaternions);

// True when the EXR's layers (map::list_exr_layers) are those of a detail file.
bool is_detail_file(const std::vector<std::string>& layers);

}  // namespace furrow::pipeline
