#include "off_reader.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/map/input_limits.hpp"

namespace furrow::mesh::detail {
namespace {

class OffLines {
 public:
  explicit OffLines(const std::string& path) : m_path(path), m_in(path, std::ios::binary) {
    if (!m_in) throw InputError("mesh::read_off(): cannot open '" + path + "'");
  }
  // The next line with content, its comment cut; false at the end of the file.
  bool next(std::string& line) {
    while (std::getline(m_in, line)) {
      ++m_line_no;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
      if (line.find_first_not_of(" \t\r\v\f") != std::string::npos) return true;
    }
    return false;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw InputError("mesh::read_off(): '" + m_path + "' line " + std::to_string(m_line_no) + ": " +
                     why);
  }
  std::size_t line_no() const { return m_line_no; }

 private:
  const std::string& m_path;
  std::ifstream m_in;
  std::size_t m_line_no = 0;
};

std::vector<std::string> words_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

bool to_double(const std::string& w, double& v) {
  const char* first = w.data() + (w.size() > 1 && w[0] == '+' ? 1 : 0);
  const auto r = std::from_chars(first, w.data() + w.size(), v);
  return r.ec == std::errc() && r.ptr == w.data() + w.size() && std::isfinite(v);
}

bool to_count(const std::string& w, std::uint64_t& v) {
  const auto r = std::from_chars(w.data(), w.data() + w.size(), v);
  return r.ec == std::errc() && r.ptr == w.data() + w.size();
}

}  // namespace

PolygonSoup read_off_soup(const std::string& path) {
  OffLines lines(path);
  std::string line;
  if (!lines.next(line)) lines.fail("the file ends before its counts; expected \"OFF\" and V F E");
  std::vector<std::string> words = words_of(line);
  // The keyword: OFF with optional prefixes (ST: texture coordinates, C: colours, N: normals,
  // 4: homogeneous, n: dimension), alone on its line or followed by the counts.
  const std::string& key = words.front();
  if (key.size() >= 3 && key.compare(key.size() - 3, 3, "OFF") == 0) {
    if (key.find('4') != std::string::npos || key.find('n') != std::string::npos)
      lines.fail("\"" + key + "\" is a homogeneous or n-dimensional OFF; expected 3D OFF");
    if (words.size() > 1 && words[1] == "BINARY")
      lines.fail("binary OFF is not read; expected ASCII OFF (or PLY, OBJ, glTF)");
    words.erase(words.begin());
    if (words.empty() && !lines.next(line))
      lines.fail("the file ends before its counts; expected V F E");
    if (words.empty()) words = words_of(line);
  }
  std::uint64_t counts[3] = {0, 0, 0};
  if (words.size() < 2 || words.size() > 3 || !to_count(words[0], counts[0]) ||
      !to_count(words[1], counts[1]) || (words.size() == 3 && !to_count(words[2], counts[2])))
    lines.fail("\"" + line + "\" is not the counts; expected V F E, whole numbers");
  // Each vertex line has at least 6 bytes ("0 0 0\n"), each face line 8 ("3 0 1 2\n").
  std::error_code ec;
  const std::uint64_t file_bytes = std::filesystem::file_size(path, ec);
  const std::uint64_t limit = map::input_limits().mesh_elements;
  map::check_limit("mesh::read_off()", path, "the vertex count", counts[0], limit, "mesh_elements");
  map::check_limit("mesh::read_off()", path, "the face count", counts[1], limit, "mesh_elements");
  if (counts[0] > file_bytes / 6 || counts[1] > file_bytes / 8 ||
      counts[0] * 6 + counts[1] * 8 > file_bytes)
    lines.fail("declares " + std::to_string(counts[0]) + " vertices and " +
               std::to_string(counts[1]) + " faces, more than its " + std::to_string(file_bytes) +
               " bytes can hold; expected a whole OFF file (truncated?)");

  PolygonSoup soup;
  soup.points.reserve(std::size_t(counts[0]));
  for (std::uint64_t v = 0; v < counts[0]; ++v) {
    if (!lines.next(line))
      lines.fail("the file ends after " + std::to_string(v) + " of its " +
                 std::to_string(counts[0]) + " vertices");
    words = words_of(line);
    std::array<double, 3> p{};
    for (int k = 0; k < 3; ++k)
      if (std::size_t(k) >= words.size() || !to_double(words[std::size_t(k)], p[std::size_t(k)]))
        lines.fail("vertex " + std::to_string(v) + " coordinate " + std::to_string(k + 1) +
                   " is \"" + (std::size_t(k) < words.size() ? words[std::size_t(k)] : "") +
                   "\", expected a finite number");
    soup.points.push_back(p);
  }
  soup.polygons.reserve(std::size_t(counts[1]));
  for (std::uint64_t f = 0; f < counts[1]; ++f) {
    if (!lines.next(line))
      lines.fail("the file ends after " + std::to_string(f) + " of its " +
                 std::to_string(counts[1]) + " faces");
    words = words_of(line);
    std::uint64_t n = 0;
    if (words.empty() || !to_count(words[0], n) || n < 3 || n > words.size() - 1)
      lines.fail("face " + std::to_string(f) + " is \"" + line +
                 "\"; expected a corner count of at least 3, then that many vertex indices");
    std::vector<std::size_t> polygon;
    for (std::uint64_t k = 1; k <= n; ++k) {
      std::uint64_t i = 0;
      if (!to_count(words[std::size_t(k)], i) || i >= counts[0])
        lines.fail("face " + std::to_string(f) + " uses vertex \"" + words[std::size_t(k)] +
                   "\", expected a whole number below " + std::to_string(counts[0]));
      polygon.push_back(std::size_t(i));
    }
    soup.polygons.push_back(std::move(polygon));
  }
  return soup;
}

}  // namespace furrow::mesh::detail
