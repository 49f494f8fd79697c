#include "furrow/mesh/udim.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "furrow/error.hpp"

namespace furrow::mesh {

int udim_tile(const Vec2& uv) {
  const int column = std::clamp(int(std::floor(uv[0])), 0, 9);
  const int row = std::clamp(int(std::floor(uv[1])), 0, 99);
  return k_first_udim + column + 10 * row;
}

bool is_udim_tile(int tile) {
  return tile >= k_first_udim && tile < k_first_udim + 1000;
}

Vec2 udim_origin(int tile) {
  const int i = tile - k_first_udim;
  return {double(i % 10), double(i / 10)};
}

std::vector<int> triangle_udim_tiles(const Mesh& m) {
  std::vector<int> out;
  if (!m.has_uvs()) return out;
  out.reserve(m.triangles.size());
  for (const auto& t : m.triangle_uvs) {
    Vec2 c{0, 0};
    for (std::size_t k = 0; k < 3; ++k) {
      c[0] += m.uvs[t[k]][0] / 3;
      c[1] += m.uvs[t[k]][1] / 3;
    }
    out.push_back(udim_tile(c));
  }
  return out;
}

std::vector<int> udim_tiles(const Mesh& m) {
  const std::vector<int> per = triangle_udim_tiles(m);
  const std::set<int> tiles(per.begin(), per.end());
  if (tiles.empty()) return {k_first_udim};
  return {tiles.begin(), tiles.end()};
}

std::vector<int> parse_udim_tiles(const std::string& text) {
  if (text == "all") return {};
  const auto bad = [&] {
    return InputError("UDIM tiles '" + text +
                      "', expected all or tile numbers separated by commas (1001 to 1999)");
  };
  std::vector<int> out;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t end = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, end - at);
    if (item.empty() || item.size() > 4 ||
        !std::all_of(item.begin(), item.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw bad();
    const int tile = std::stoi(item);
    if (!is_udim_tile(tile)) throw bad();
    out.push_back(tile);
    at = end + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string udim_span(const std::vector<int>& tiles) {
  if (tiles.empty()) return "none";
  if (tiles.size() == 1) return std::to_string(tiles.front());
  return std::to_string(tiles.front()) + " to " + std::to_string(tiles.back());
}

}  // namespace furrow::mesh
