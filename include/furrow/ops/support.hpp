// Preparing a normal map for the blur: the float4 (m n, m) of METHOD.md section 2.
//
// normals: 3 or 4 channels (xyz used); support: optional 1-channel map, > 0.5 = on the surface
// (else the normals' validity mask, else every texel). NaN, infinite or zero-length normals are
// treated as masked and counted (bad_count), never propagated. Normals are renormalized.
#pragma once

#include "furrow/map/map.hpp"

namespace furrow::ops {

struct SupportedNormals {
  map::Map map;             // 4 channels float: (m nx, m ny, m nz, m), m in {0, 1}
  long long bad_count = 0;  // texels on the support whose normal was NaN, infinite or ~zero
};

SupportedNormals supported_normals(const map::Map& normals, const map::Map* support = nullptr);

}  // namespace furrow::ops
