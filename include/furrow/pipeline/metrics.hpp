// How far two normal maps are apart, as the ground-truth evaluation measures it
// (docs/method.md "Ground-truth evaluation"):
// the angle in degrees between unit normals, area-weighted over a region, its mean and 95th
// percentile.
#pragma once

#include "furrow/map/map.hpp"

namespace furrow::pipeline {

struct AngleStats {
  double mean = 0, p95 = 0;  // degrees
  double area = 0;           // of the region measured (the weights' sum)
  std::size_t texels = 0;
};

// `a`, `b`: normal maps (3 or more channels) of one size; `area`: per-texel weights (1 channel,
// e.g. the surface area each texel covers); `mask`: optional, texels with mask > 0.5 count.
// Texels whose normals are not finite or zero in either map are left out. Throws InputError
// on maps of different sizes.
AngleStats angle_error(const map::Map& a, const map::Map& b, const map::Map& area,
                       const map::Map* mask = nullptr);

// The per-texel angle (1 channel, degrees), for heat maps.
map::Map angle_map(const map::Map& a, const map::Map& b);

}  // namespace furrow::pipeline
