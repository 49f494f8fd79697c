// OFF read by furrow itself (private to the mesh layer): CGAL 5.5's OFF scanner reads past its
// buffer on a COFF vertex with fewer colour entries than its header implies (found by
// tests/fuzz/fuzz_off, AddressSanitizer: heap-buffer-overflow in File_scanner_OFF::scan_color).
// ASCII OFF in its usual forms: an optional header keyword ([ST][C][N][4][n]OFF), the counts
// "V F E", then one vertex per line (x y z, and whatever normals, colours or texture
// coordinates follow, ignored) and one face per line (n, n vertex indices, an optional colour),
// '#' comments and blank lines anywhere. Binary OFF is refused.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace furrow::mesh::detail {

struct PolygonSoup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::size_t>> polygons;
};

// Throws InputError naming the file, the line and what was expected.
PolygonSoup read_off_soup(const std::string& path);

}  // namespace furrow::mesh::detail
