// What a map a user gives must hold to be what it is given as: normals or heights.
//
// Whether a map a user gives as normals holds unit normals: a colour picture, a height map, or
// a normal map stored as colour (0 to 1, to be decoded as 2c - 1) read as normals gives wrong
// details and frames with nothing to say so. Texels that are zero (no surface, the background
// of a bake) are left out; a map passes when at most `max_fraction` of the others are more than
// `tolerance` off unit length (8-bit files round by about 0.01, lossy EXR codecs by a few
// hundredths; a gutter filtered by another tool may be shorter).
#pragma once

#include <cstddef>
#include <string>

#include "furrow/map/map.hpp"

namespace furrow::map {

struct NormalCheck {
  double tolerance = 0.1;
  double max_fraction = 0.05;
  std::size_t nonzero = 0;   // texels whose x y z are not all zero
  std::size_t off_unit = 0;  // of those, more than `tolerance` off unit length
  // The first texel off unit: where and what.
  int x = -1, y = -1;
  float value[3] = {0, 0, 0};

  // Counts rows of the map (3 or more channels, x y z first) whose first row is row y0 of it.
  void add(const Map& rows, int y0);
  bool passes() const;
  // Throws InputError naming `file` unless passes(): the first texel off unit, its length, the
  // share off unit, and what was expected.
  void require(const std::string& file) const;
};

// The whole map's check (add over all rows, then require).
void require_unit_normals(const Map& m, const std::string& file);

// A height (displacement) map is one channel, or grey where it has colour channels: a map
// whose first three channels differ (by more than 0.05, beyond a grey file's noise) at more
// than 5% of its texels
// is a normal map or a picture, whose channel 0 read as heights gives wrong normals. Its
// heights (channel 0) are finite: a NaN or infinite height gives NaN normals around it. Throws
// InputError naming `file` and its first such texel.
void require_height_map(const Map& m, const std::string& file);

}  // namespace furrow::map
