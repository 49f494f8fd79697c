// Extraction from files to files as one graph (docs/architecture.md "One graph for a whole
// job"): each band of rows (with a halo of the largest blur's) is read and decoded by a host
// task, goes through one device chain (ops/tile_chain.hpp: every scale's blurs, builds and
// cancels with the maps kept on the device between ops), becomes the file's logs and is encoded
// by host tasks, a few bands in flight, so that decoding and encoding overlap the device's work
// and host memory is bounded by the bands in flight, not by the map. The result equals
// extract_expression() on whole maps (the halo makes every kept texel exact; box5 within float
// rounding).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "furrow/ops/support.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/extract.hpp"

namespace furrow::pipeline {

struct ExtractFiles {
  std::string neutral;                                           // normal map (EXR, PNG, JPEG)
  std::vector<std::pair<std::string, std::string>> expressions;  // name, normal map
  std::string mask;                                              // optional support mask
  std::string out_dir;                                           // writes out_dir/detail_<name>.exr
  std::map<std::string, std::string> attributes;                 // extra provenance
  // 0: about tile_size^2 texels a band, a multiple of 64 rows, fewer while a band's chain would
  // not fit the device memory budget (a band that cannot fit: graph::BudgetError).
  int band_rows = 0;
  int bands_in_flight = 2;  // bands processed at once (host memory: this many bands)
  std::function<void(int done, int total)> progress;  // done == 0 first: the loop starts
};

struct ExtractFilesReport {
  std::vector<std::string> outputs;                    // one per expression, in order
  std::map<std::string, ops::BadNormals> bad_normals;  // per input file, when any
  int width = 0, height = 0, bands = 0, band_rows = 0, halo = 0;
  std::vector<float> sigmas;
};

ExtractFilesReport extract_files(const ops::Target& target, const ExtractFiles& job,
                                 const ExtractOptions& options);

}  // namespace furrow::pipeline
