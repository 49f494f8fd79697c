#include "ply_header.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/map/input_limits.hpp"

namespace furrow::mesh::detail {
namespace {

// Bytes of one value of a PLY scalar type in a binary file; 0 for a name that is not one.
int binary_size(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" ||
      type == "float32")
    return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

}  // namespace

void check_ply_header(const std::string& path) {
  const auto fail = [&](const std::string& why) {
    throw InputError("mesh::read_ply_or_off(): '" + path + "': " + why);
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot be opened");
  struct Element {
    std::string name;
    unsigned long long count = 0;
    unsigned long long min_row_bytes = 0;  // the fewest bytes one row can take
    std::vector<std::pair<std::string, std::string>> properties;  // name, type ("list" for one)
    std::size_t line = 0;
  };
  std::vector<Element> elements;
  bool binary = false, ended = false;
  std::string line;
  std::size_t line_no = 0, header_bytes = 0;
  constexpr std::size_t k_max_header = 1 << 20;
  while (!ended && std::getline(in, line)) {
    ++line_no;
    header_bytes += line.size() + 1;
    if (header_bytes > k_max_header) fail("its header is longer than 1 MB, expected end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string word;
    words >> word;
    const std::string at = "line " + std::to_string(line_no) + ": ";
    if (line_no == 1) {
      if (word != "ply") fail(at + "\"" + line + "\", expected \"ply\"");
      continue;
    }
    if (word.empty() || word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      std::string f;
      words >> f;
      if (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian")
        fail(at + "format \"" + f +
             "\", expected ascii, binary_little_endian or binary_big_endian");
      binary = f != "ascii";
    } else if (word == "element") {
      Element e;
      e.line = line_no;
      std::string count;
      words >> e.name >> count;
      std::size_t used = 0;
      try {
        if (count.empty() || count[0] == '-') throw std::invalid_argument(count);
        e.count = std::stoull(count, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != count.size())
        fail(at + "element " + e.name + " has the count \"" + count + "\", expected a number");
      if (e.count > 0xffffffffull)
        fail(at + "element " + e.name + " declares " + count + " rows, expected at most " +
             "4294967295");
      map::check_limit("mesh::read_ply_or_off()", path, "element " + e.name + "'s count", e.count,
                       map::input_limits().mesh_elements, "mesh_elements");
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) fail(at + "a property before any element, expected an element first");
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        std::string name;
        words >> count_type >> item_type >> name;
        elements.back().properties.emplace_back(name, "list");
        if (!binary_size(count_type) || !binary_size(item_type))
          fail(at + "a list of \"" + count_type + "\" and \"" + item_type +
               "\", expected PLY scalar types");
        elements.back().min_row_bytes += binary ? std::uint64_t(binary_size(count_type)) : 2;
      } else {
        if (!binary_size(type))
          fail(at + "property type \"" + type + "\", expected a PLY scalar type");
        std::string name;
        words >> name;
        elements.back().properties.emplace_back(name, type);
        elements.back().min_row_bytes += binary ? std::uint64_t(binary_size(type)) : 2;
      }
    } else if (word == "end_header") {
      ended = true;
    } else {
      fail(at + "\"" + word + "\", expected format, element, property, comment or end_header");
    }
  }
  if (!ended) fail("no end_header, expected a PLY header");
  // CGAL's reader takes a vertex's x, y and z as the first properties of those names, and as
  // float or double only: another type, or a list, was a null dereference inside it (tests/fuzz,
  // fuzz_ply).
  for (const auto& e : elements) {
    if (e.name != "vertex" && e.name != "vertices") continue;
    for (const char* axis : {"x", "y", "z"}) {
      const auto p = std::find_if(e.properties.begin(), e.properties.end(),
                                  [&](const auto& np) { return np.first == axis; });
      const std::string where = "line " + std::to_string(e.line) + ": element " + e.name;
      if (p == e.properties.end())
        fail(where + " has no property " + axis + ", expected float or double x, y and z");
      if (p->second != "float" && p->second != "float32" && p->second != "double" &&
          p->second != "float64")
        fail(where + "'s property " + axis + " is of type \"" + p->second +
             "\", expected float or double");
    }
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const unsigned long long body = ec || size < header_bytes ? 0 : size - header_bytes;
  long double need = 0;
  for (const auto& e : elements) {
    need += (long double)e.count * (long double)e.min_row_bytes;
    if (need > (long double)body + 1)  // an ASCII file's last row may lack its separator
      fail("element " + e.name + " declares " + std::to_string(e.count) + " rows, which need at " +
           "least " + std::to_string((unsigned long long)need) + " bytes, but the file has " +
           std::to_string(body) + " after its header");
  }
}

}  // namespace furrow::mesh::detail
