// Tangent frames as MikkTSpace defines them (Mikkelsen, "Simulation of wrinkled surfaces
// revisited", 2008; the reference implementation mikktspace.c that Blender, xNormal, Substance
// and the glTF specification use), so that a tangent-space normal map furrow writes decodes to
// the same normals in those tools. No Debian package ships it; this follows the published
// algorithm with its default settings (angular threshold 180 degrees):
//
//  1. per triangle, the UV-gradient tangent vOs and bitangent vOt, and whether its UV mapping
//     preserves orientation (signed UV area > 0);
//  2. corners are welded by (vertex, UV, normal); at each welded vertex the triangles that share
//     it are grouped by connectivity through edges whose triangles have the same orientation;
//  3. each corner's tangent is the sum over its group of the triangles' tangents projected into
//     the corner normal's plane, normalized, each weighted by the triangle's corner angle (also
//     measured in that plane), then normalized; the sign is +1 for orientation-preserving
//     groups, -1 for mirrored ones.
//
// Decoding (a renderer's pixel shader, per pixel, vectors interpolated, not renormalized):
//   B = sign * cross(N, T);  n = normalize(t.x * T + t.y * B + t.z * N)
// with t the map's value; furrow encodes by the exact inverse of this. "Y+" (OpenGL, Blender,
// glTF) stores t.y as is; "Y-" (DirectX, Unreal) stores -t.y.
#pragma once

#include <array>
#include <vector>

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

// x y z: the unit tangent; w: the bitangent sign (+1 or -1).
using Tangent = std::array<double, 4>;

// One tangent per triangle corner (tangents[3 * t + c]). The mesh needs UVs and per-corner
// normals (the normals a renderer shades with; use the ones written with the mesh). Triangles
// with no UV area take the tangent of another corner at their vertex, else any tangent
// perpendicular to the normal.
std::vector<Tangent> mikktspace_tangents(const Mesh& mesh);

}  // namespace furrow::mesh
