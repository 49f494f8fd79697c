// Pictures a person can judge at a glance (PNG previews): a normal map shaded under a light,
// the rotation angle of a detail map as a heat map (the paper's Figure 3), and labelled sheets
// of such pictures side by side. All return RGB maps with display values in [0, 1].
#pragma once

#include <string>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/mesh/mesh.hpp"

namespace furrow::pipeline {

// Lambert shading of unit normals (3 or 4 channels; a 4th channel is the support, 0 drawn as
// background) under a light from `light` (object space, towards the light), with a little
// ambient light so that faces turned away stay readable; gamma 2.2 for display.
map::Map shade_normals(const map::Map& normals, const mesh::Vec3& light = {-0.35, 0.45, 1.0});

// The angle 2 acos|w| of unit quaternions (x y z w), or 2 |l| of their logs (3 channels),
// 0 .. `max_degrees`, in the "inferno" colour ramp (black, purple, orange, pale yellow); values
// past the top are drawn at the top.
map::Map angle_heat(const map::Map& quaternions, float max_degrees);

// The `percentile` (0..100) of the rotation angle in degrees over the texels of `quaternions`
// (or logs; every `stride`-th texel, for speed): the top of a heat map's ramp that the maps fill.
float angle_percentile(const std::vector<const map::Map*>& quaternions, double percentile,
                       std::size_t stride = 7);

// A 1-channel map (e.g. an angle in degrees) in the same ramp, 0 .. `top`.
map::Map value_heat(const map::Map& values, float top);

// A row of the ramp angle_heat() uses, `width` x `height`, for a legend.
map::Map heat_legend(int width, int height);

struct SheetCell {
  const map::Map* image = nullptr;  // RGB (3 channels) or grey (1); any size, fitted to the cell
  std::string label;                // drawn above the image; '\n' starts a second line
};

// Rows of cells, each image fitted into `cell` x `cell` pixels, its aspect kept (box filter
// down, nearest up),
// labels in a 5 x 7 pixel font at `text_scale`, on a dark background.
map::Map contact_sheet(const std::vector<std::vector<SheetCell>>& rows, int cell,
                       const std::string& title = {}, int text_scale = 2);

}  // namespace furrow::pipeline
