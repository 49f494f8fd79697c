// Tangent frames as MikkTSpace defines them (Mikkelsen, "Simulation of wrinkled surfaces
// revisited", 2008; the reference implementation mikktspace.c that Blender, xNormal, Substance
// and the glTF specification use), so that a tangent-space normal map furrow writes decodes to
// the same normals in those tools. No Debian package ships it; this follows the reference's
// steps with its default settings (angular threshold 180 degrees), on triangles:
//
//  1. corners are welded by value (the same position, normal and UV), and a triangle with two
//     corners at one position is degenerate and set aside;
//  2. per triangle, the UV-gradient tangent vOs and bitangent vOt, whether its UV mapping
//     preserves orientation (signed UV area > 0), and whether it has no UV area or derivative
//     (then it joins whatever group reaches it first, taking that group's orientation);
//  3. at each welded vertex, groups of triangles joined through the edges at it (edges walked in
//     opposite directions, each paired once) while their orientations match;
//  4. each corner's tangent is the angle-weighted sum over its group of the triangles' tangents
//     projected into the vertex normal's plane, normalized; the sign is +1 for
//     orientation-preserving groups, -1 for mirrored ones. A degenerate triangle's corner copies
//     the first good corner at its welded vertex; a corner no group reaches keeps the
//     reference's (1, 0, 0) with sign -1.
//
// Checked against the reference (npm mikktspace, a WebAssembly build of it) on grids, a mirrored
// seam, degenerate triangles, a UV sphere and the shared faces: within 0.01 degrees, the same
// signs (ctest mesh.mikktspace_reference, tests/mikktspace_golden.cpp).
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
// normals (the normals a renderer shades with; use the ones written with the mesh), which are
// normalized first.
std::vector<Tangent> mikktspace_tangents(const Mesh& mesh);

}  // namespace furrow::mesh
