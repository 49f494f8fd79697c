// UDIM tiles: a mesh's own UVs laid out over several unit squares, each its own texture (tile
// 1001 is u, v in [0, 1), 1002 the square to its right, 1011 the one above 1001; ten to a row).
// furrow's own-UV maps are made per tile: the rasterizers take the tile whose square they fill
// (mesh::bind_own_uvs, BakeOptions::tile, ...), and a target's tiles are those its triangles lie
// in.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

constexpr int k_first_udim = 1001;

// The tile holding `uv`: 1001 + floor(u) + 10 floor(v), u's column kept to 0..9 and v's row to
// 0 and above (UVs left of or below the first tile count as its).
int udim_tile(const Vec2& uv);
// Whether `tile` names a UDIM tile (1001 to 1999, column 1 to 10).
bool is_udim_tile(int tile);
// The lower-left corner of `tile`'s square: subtracted from UVs, it puts the tile at 0-1.
Vec2 udim_origin(int tile);
// The tile of each triangle (its UV centroid's); empty where the mesh has no UVs.
std::vector<int> triangle_udim_tiles(const Mesh& m);
// The tiles the mesh's triangles lie in, increasing; {1001} where it has no UVs.
std::vector<int> udim_tiles(const Mesh& m);
// "1001 to 1007" / "1001".
std::string udim_span(const std::vector<int>& tiles);
// "all" -> {} (every tile); "1001,1004" -> {1001, 1004} (increasing, each once). Throws
// InputError naming the text otherwise.
std::vector<int> parse_udim_tiles(const std::string& text);

}  // namespace furrow::mesh
