// The setup's details held by tiles (issue "Frames at the cost of their work", item 4): a tile
// of a scale whose detail angle stays within a bound everywhere is not stored, and reads as the
// identity (a zero log). The detail vanishes off the support and over smooth skin, so on
// ICT-FaceKit's expressions at 1e-3 degrees a quarter to a half of the tiles go.
//
// What dropping costs: at a texel of a dropped tile each scale's detail is at most the bound,
// so a frame's detail there moves by at most (sum over its scales of weight x gain) x bound;
// with bound 0 only tiles whose detail is exactly zero go and frames are the same bytes
// (tests/test_sparse_details.cpp).
#pragma once

#include "furrow/pipeline/extract.hpp"

namespace furrow::pipeline {

// The default bound: well inside half storage's own 0.02 degrees (docs/method.md 3).
constexpr double k_sparse_bound_degrees = 1e-3;
constexpr int k_sparse_tile = 64;

// `maps` (logs) held by tiles of `tile` texels: per scale, a tile is stored where some texel's
// detail angle exceeds bound_degrees (a NaN is kept), its frame's tile with it. Already sparse:
// returned as it is.
DetailMaps sparse_details(DetailMaps maps, double bound_degrees = k_sparse_bound_degrees,
                          int tile = k_sparse_tile);
// The same details held densely again (zero logs and frames where tiles were not stored).
DetailMaps dense_details(const DetailMaps& maps);

// Tiles stored and tiles in all, over the maps' scales (0, 0 when held densely).
struct TileCount {
  std::size_t kept = 0, total = 0;
  std::size_t dense_bytes = 0;  // what the tiled maps would take held densely
};
TileCount tile_count(const DetailMaps& maps);

}  // namespace furrow::pipeline
