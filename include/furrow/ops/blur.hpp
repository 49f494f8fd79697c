// The support-masked separable Gaussian blur (docs/method.md 2).
//
// Input: a float4 map of (m nx, m ny, m nz, m), m the support (0 off the surface). Output: the
// blurred float4 B = G_sigma * input, optionally normalized to (normalize(B.xyz), B.w) so that
// .w is the confidence c_s (the share of the kernel on the surface). Texels outside the map
// count as off the surface (zero), so no background is pulled in and tiles with halos give the
// untiled result exactly. Kernel: weights exp(-k^2 / (2 sigma^2)) for |k| <= ceil(3 sigma),
// normalized to sum 1.
#pragma once

#include <array>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/ops/tile_chain.hpp"

namespace furrow::ops {

int blur_radius(float sigma);  // ceil(3 sigma); throws UsageError for sigma <= 0 or > 512
std::vector<float> gaussian_weights(float sigma);  // 2 radius + 1 taps, summing to 1

// CPU reference; `in` has 4 channels (any precision), the result is a float map.
map::Map blur_reference(const map::Map& in, float sigma, bool normalize_xyz);

// box5 (Numerics::blur): the radii of the k_box_passes boxes whose repeated averaging
// approximates a Gaussian of `sigma` (widths after Kovesi, "Fast almost-Gaussian filtering",
// 2010); a tile's halo is their sum.
constexpr int k_box_passes = 5;
std::vector<int> box_radii(float sigma);
// The CPU reference of box5: the running-sum box passes along x, then along y. The sums run in
// fixed point (values clamped to [-4, 4], beyond anything an (m n, m) map holds), so they are
// exact and the device gives the same bits on any tiling.
map::Map box_blur_reference(const map::Map& in, float sigma, bool normalize_xyz);

// The halo a tile needs around the texels it keeps for a blur of `sigma` with numerics.blur's
// algorithm: blur_radius(sigma) for the direct blur, the box radii's sum for box5.
int blur_halo(float sigma, const Numerics& numerics);

// On a chain (ops/tile_chain.hpp): out's rect, inside in's, blurred from in's texels, both 4
// channels; texels outside in.rect count as zero, so its edges must be the map's or at least
// blur_halo() from out.rect. The same texels whatever the tiles, for both algorithms.
void blur(TileChain& chain, const DeviceTile& in, const DeviceTile& out, float sigma,
          bool normalize_xyz);

// On the device, tile by tile, with numerics.blur's algorithm; the result has numerics.storage
// precision.
map::Map blur(const Target& target, const map::Map& in, float sigma, bool normalize_xyz,
              const Numerics& numerics = {}, const Schedule& schedule = {});

}  // namespace furrow::ops
