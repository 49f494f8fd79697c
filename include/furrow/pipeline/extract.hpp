// Extraction (docs/method.md 2 and 3): example normal maps -> multi-scale detail
// quaternions, cancelled against the neutral.
//
// For a face: N_0 = (m n, m) and N_s = blur(N_0, sigma_s) normalized, s = 1..n; the detail at
// scale s is q_s = rot(n_s -> n_{s-1}); an expression's details are cancelled against the
// neutral's (object or frame form). Default sigmas for a 4096 map are 4, 16 and 64 texels
// (pores, then fine wrinkles, then furrows; picked on the ground-truth faces, README "Proof that
// it works"); they scale with the map's size (default_sigmas(size)), so that they stay the same
// distance on the skin.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "furrow/map/exr_compression.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/map.hpp"
#include "furrow/map/sparse_map.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/ops/target.hpp"

namespace furrow::pipeline {

// {2, 8, 32} * size / 4096; on small maps at least 0.5 texel, each at least 1.5 times the one
// before.
std::vector<float> default_sigmas(int map_size);

struct ExtractOptions {
  std::vector<float> sigmas;          // empty: default_sigmas(max(width, height))
  float confidence_threshold = 0.5f;  // c_s below it: no detail at that scale
  // Provisional default; issue 7's ground-truth table decides between the forms.
  ops::CancelForm form = ops::CancelForm::frame;
  // The neutral's details follow the expression's skin stretch before they are cancelled
  // (docs/method.md 3, beyond the paper): where extract_details has both faces' positions.
  bool follow_stretch = true;
  ops::Numerics numerics;
  ops::Schedule schedule;
  // The detail files' channel type (pipeline/detail_file.hpp). Half holds the details within
  // the stated bound of float (README "Detail files": 0.02 degrees at the 99.9th percentile)
  // at half the bytes to encode and decode.
  map::Precision file_precision = map::Precision::f16;
  // Their codec, lossless, and zlib's level for zip and zips (README "Detail files": the table
  // of what each costs, which chose these defaults).
  map::ExrCompression file_compression = map::ExrCompression::rle;
  int file_zip_level = 1;
};

// One face's scales: normals[0] = N_0 (the supported input), normals[s] = N_s, each float4
// (n, c) with c the confidence (N_0: the support).
struct ScaleStack {
  std::vector<float> sigmas;  // sigma_1..sigma_n in texels
  std::vector<map::Map> normals;
  long long bad_normals = 0;  // NaN, infinite or zero-length input normals, masked
};

// `normals`: 3 or 4 channels; `support`: optional 1-channel mask (> 0.5 on the surface).
// The sigmas of `options` for a width x height map (checked: increasing, at least one).
std::vector<float> resolve_sigmas(const ExtractOptions& options, int width, int height);

// `large_scale`: optional normals (n, support) of the face's large scale (docs/method.md 4.1),
// which then stand for the coarsest scale N_n instead of the blur at the last sigma, so that
// the details add up from the large scale to the face exactly.
ScaleStack build_scales(const ops::Target& target, const map::Map& normals, const map::Map* support,
                        const ExtractOptions& options, const map::Map* large_scale = nullptr);

// How DetailMaps holds its details: unit quaternions (x y z w, 4 channels), as extraction makes
// them, or their logs (x y z, 3 channels; ops::log_map), what the detail files store and the
// transfer consumes (ops/quaternion_log_ops.hpp).
enum class DetailForm { quaternions, logs };

// An expression's cancelled detail maps: details[s-1] = qhat_s, frames[s-1] = its N_s (the
// example's frame at that scale, which the frame-form transfer carries from).
struct DetailMaps {
  std::vector<float> sigmas;
  std::vector<map::Map> details;
  std::vector<map::Map> frames;
  std::map<std::string, std::string> attributes;  // provenance read back from a file
  DetailForm form = DetailForm::quaternions;
  bool stored_half = false;  // read from a file that stores every layer as half
  // Held by tiles (pipeline/sparse_details.hpp): per scale the logs and frames as SparseMaps,
  // `details` and `frames` then empty.
  std::vector<map::SparseMap> sparse_details, sparse_frames;
  bool sparse() const { return !sparse_details.empty(); }
  std::size_t bytes() const;  // of its maps
  int size() const;           // the maps' width (square atlas maps), either way held
  std::size_t scale_count() const;
};

// `maps` with its details as logs (converted where they are quaternions).
DetailMaps as_logs(DetailMaps maps);
// `maps` with its details and frames held in precision p (map::Map::converted).
DetailMaps in_precision(DetailMaps maps, map::Precision p);
std::vector<DetailMaps> as_logs(std::vector<DetailMaps> maps);

// Raw (uncancelled) details q_s of a face.
std::vector<map::Map> raw_details(const ops::Target& target, const ScaleStack& face,
                                  const ExtractOptions& options);

// `stretch`: optional 1-channel map, per texel the factor by which the neutral's detail angles
// are scaled before cancelling (q_0^f: neutral_detail_scale()); none: 1 everywhere.
DetailMaps extract_expression(const ops::Target& target, const ScaleStack& neutral,
                              const ScaleStack& expression, const ExtractOptions& options,
                              const map::Map* stretch = nullptr);

// in_precision(as_logs(extract_expression(target, neutral, build_scales(target, normals,
// &support, options, large_scale), options, stretch)), precision): the same values, made one
// scale at a time. The face's maps are taken and let go once read; each of its scales is made
// when first read and let go when no later scale reads it, and each scale's quaternions as soon
// as its logs are made: at 8192 (1 GB a float map) the extraction holds two of the face's scales
// and three quaternion maps at most, not every scale's raw, neutral and cancelled maps at once.
// `support`, `large_scale`: empty for none.
DetailMaps extract_expression_logs(const ops::Target& target, const ScaleStack& neutral,
                                   map::Map normals, map::Map support, map::Map large_scale,
                                   const ExtractOptions& options, const map::Map* stretch,
                                   map::Precision precision);

}  // namespace furrow::pipeline
