#include "vertex_weld.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace furrow::mesh::detail {

void weld_split_vertices(Mesh& mesh) {
  struct Key {
    std::array<std::uint64_t, 3> bits;
    bool operator==(const Key& o) const { return bits == o.bits; }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (std::uint64_t b : k.bits) h = (h ^ b) * 1099511628211ull;
      return std::size_t(h ^ (h >> 29));
    }
  };
  std::unordered_map<Key, std::uint32_t, Hash> first;
  first.reserve(mesh.positions.size());
  std::vector<std::uint32_t> to(mesh.positions.size());
  std::vector<Vec3> positions;
  positions.reserve(mesh.positions.size());
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    Key k;
    for (std::size_t a = 0; a < 3; ++a) {
      const double x = mesh.positions[v][a] == 0 ? 0.0 : mesh.positions[v][a];  // -0 is 0
      std::memcpy(&k.bits[a], &x, sizeof x);
    }
    const auto [it, added] = first.emplace(k, std::uint32_t(positions.size()));
    if (added) positions.push_back(mesh.positions[v]);
    to[v] = it->second;
  }
  if (positions.size() == mesh.positions.size()) return;
  mesh.positions = std::move(positions);
  for (Tri& t : mesh.triangles)
    for (std::uint32_t& v : t) v = to[v];
}

}  // namespace furrow::mesh::detail
