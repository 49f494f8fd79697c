// Extraction from files to files in bands: each band of rows (with a halo of the largest blur
// radius) is read, extracted and its detail tiles encoded as host tasks of a graph, a few bands
// in flight, so that decoding and encoding overlap the device's work and host memory is bounded
// by the bands in flight, not by the map. The result equals extract_expression() on whole maps
// (the halo makes every kept texel exact).
#pragma once

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "furrow/ops/target.hpp"
#include "furrow/pipeline/extract.hpp"

namespace furrow::pipeline {

struct ExtractFiles {
  std::string neutral;                                           // normal map (EXR, PNG, JPEG)
  std::vector<std::pair<std::string, std::string>> expressions;  // name, normal map
  std::string mask;                                              // optional support mask
  std::string out_dir;                                           // writes out_dir/detail_<name>.exr
  std::map<std::string, std::string> attributes;                 // extra provenance
  int band_rows = 0;        // 0: about tile_size^2 texels a band, a multiple of 64 rows
  int bands_in_flight = 2;  // bands processed at once (host memory: this many bands)
  std::function<void(int done, int total)> progress;  // done == 0 first: the loop starts
};

struct ExtractFilesReport {
  std::vector<std::string> outputs;              // one per expression, in order
  std::map<std::string, long long> bad_normals;  // per input file, when any
  int width = 0, height = 0, bands = 0, band_rows = 0, halo = 0;
  std::vector<float> sigmas;
};

ExtractFilesReport extract_files(const ops::Target& target, const ExtractFiles& job,
                                 const ExtractOptions& options);

}  // namespace furrow::pipeline
