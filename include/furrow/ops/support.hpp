// Preparing a normal map for the blur: the float4 (m n, m) of docs/method.md 2.
//
// normals: 3 or 4 channels (xyz used); support: optional 1-channel map, > 0.5 = on the surface
// (else the normals' validity mask, else every texel). NaN, infinite or zero-length normals are
// treated as masked and counted (bad_count), never propagated. Normals are renormalized.
#pragma once

#include "furrow/map/map.hpp"
#include "furrow/ops/tile_chain.hpp"

namespace furrow::ops {

struct SupportedNormals {
  map::Map map;             // 4 channels float: (m nx, m ny, m nz, m), m in {0, 1}
  long long bad_count = 0;  // texels on the support whose normal was NaN, infinite or ~zero
};

SupportedNormals supported_normals(const map::Map& normals, const map::Map* support = nullptr);

// On a chain (ops/tile_chain.hpp): supported_normals() of a 4-channel tile that holds the
// support in its fourth channel (n, s), as mesh::normal_and_support makes it: (n / |n|, 1) where
// s > 0.5 and n is finite and not ~zero, else 0. Float arithmetic where the reference uses
// double for the length (tests: within 1 ulp).
void supported_normals(TileChain& chain, const DeviceTile& normals_and_support,
                       const DeviceTile& out);

// The texels that supported_normals() masks and counts (its bad_count is total()), for rows
// [y0, y1) alone: NaN or infinite normals (a damaged map) apart from zero-length ones (where a
// map without a support mask has no surface, as furrow bake writes it).
struct BadNormals {
  long long non_finite = 0, zero = 0;
  long long total() const { return non_finite + zero; }
  BadNormals& operator+=(const BadNormals& o) {
    non_finite += o.non_finite;
    zero += o.zero;
    return *this;
  }
};
BadNormals count_bad_normals(const map::Map& normals, const map::Map* support, int y0, int y1);

}  // namespace furrow::ops
