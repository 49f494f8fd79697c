#include "ply_header.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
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

// The body after the header, read through a buffer: values skipped, a list's length read, in a
// binary file's byte order or as an ASCII token; what is left counted.
class Body {
 public:
  Body(std::istream& in, unsigned long long bytes) : m_in(in), m_unread(bytes) {}
  unsigned long long left() const { return m_unread + (m_end - m_pos); }
  // Skips n bytes; false where the body ends first.
  bool skip(unsigned long long n) {
    const std::size_t here = std::min<std::size_t>(m_end - m_pos, n);
    m_pos += here;
    n -= here;
    if (n == 0) return true;
    if (n > m_unread) return false;
    m_in.seekg(std::streamoff(n), std::ios::cur);
    m_unread -= n;
    return true;
  }
  bool read(unsigned char* out, int n) {
    for (int k = 0; k < n; ++k) {
      if (m_pos == m_end && !fill()) return false;
      out[k] = static_cast<unsigned char>(m_buf[m_pos++]);
    }
    return true;
  }
  // The next whitespace-separated token; false at the end.
  bool token(std::string& t) {
    t.clear();
    for (;;) {
      if (m_pos == m_end && !fill()) return !t.empty();
      const char c = m_buf[m_pos];
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++m_pos;
        if (!t.empty()) return true;
      } else {
        t.push_back(c);
        ++m_pos;
      }
    }
  }

 private:
  bool fill() {
    if (m_unread == 0) return false;
    const std::size_t n = std::min<unsigned long long>(m_buf.size(), m_unread);
    m_in.read(m_buf.data(), std::streamsize(n));
    if (std::size_t(m_in.gcount()) != n) return false;
    m_unread -= n;
    m_pos = 0;
    m_end = n;
    return true;
  }
  std::istream& m_in;
  unsigned long long m_unread;
  std::vector<char> m_buf = std::vector<char>(1 << 16);
  std::size_t m_pos = 0, m_end = 0;
};

// A length as the file wrote it (540000000, 2.5).
std::string token_of(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

// A binary list length in its count type's bytes (in the file's byte order).
double binary_count(unsigned char* b, int bytes, bool big_endian, const std::string& type) {
  if (big_endian) std::reverse(b, b + bytes);
  const auto as = [&](auto v) {
    std::memcpy(&v, b, sizeof v);
    return double(v);
  };
  if (type == "char" || type == "int8") return as(std::int8_t());
  if (type == "uchar" || type == "uint8") return as(std::uint8_t());
  if (type == "short" || type == "int16") return as(std::int16_t());
  if (type == "ushort" || type == "uint16") return as(std::uint16_t());
  if (type == "int" || type == "int32") return as(std::int32_t());
  if (type == "uint" || type == "uint32") return as(std::uint32_t());
  if (type == "float" || type == "float32") return as(float());
  return as(double());
}

// The range of a PLY integer type's values; {0, 0} for a floating type.
std::pair<double, double> integer_range(const std::string& type) {
  if (type == "char" || type == "int8") return {-128, 127};
  if (type == "uchar" || type == "uint8") return {0, 255};
  if (type == "short" || type == "int16") return {-32768, 32767};
  if (type == "ushort" || type == "uint16") return {0, 65535};
  if (type == "int" || type == "int32") return {-2147483648.0, 2147483647.0};
  if (type == "uint" || type == "uint32") return {0, 4294967295.0};
  return {0, 0};
}

// Whether an ASCII token is one whole value of the type, as CGAL's stream reads take it: a
// decimal integer within the type's range, or a finite decimal number for float and double.
// CGAL's `>>` stops inside a token such as "1-540024880" and reads the rest as the next value, so
// a token it would split is refused here, and the walk below sees the values CGAL sees.
bool ascii_value(const std::string& token, const std::string& type, double& value) {
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t from = i;
    while (i < token.size() && std::isdigit(static_cast<unsigned char>(token[i]))) ++i;
    return i - from;
  };
  if (i < token.size() && (token[i] == '+' || token[i] == '-')) ++i;
  const auto [low, high] = integer_range(type);
  const bool integer = low != high;
  std::size_t whole = digits();
  if (integer) {
    if (whole == 0 || i != token.size() || whole > 20) return false;
  } else {
    std::size_t fraction = 0;
    if (i < token.size() && token[i] == '.') {
      ++i;
      fraction = digits();
    }
    if (whole + fraction == 0) return false;
    if (i < token.size() && (token[i] == 'e' || token[i] == 'E')) {
      ++i;
      if (i < token.size() && (token[i] == '+' || token[i] == '-')) ++i;
      if (digits() == 0) return false;
    }
    if (i != token.size()) return false;
  }
  value = std::strtod(token.c_str(), nullptr);
  if (!std::isfinite(value)) return false;
  if (integer) return value >= low && value <= high;
  if (type == "float" || type == "float32") return std::fabs(value) <= 3.4028234663852886e38;
  return true;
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
    // Per property: its scalar type, or for a list the type of its count and of its items.
    std::vector<std::pair<std::string, std::string>> types;
    std::size_t line = 0;
  };
  std::vector<Element> elements;
  bool binary = false, big_endian = false, ended = false;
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
    // CGAL's reader takes line 2 as the format line, whatever it says, and ignores a format
    // line elsewhere: a comment on line 2 naming binary_little_endian made it read as binary a
    // file walked here as ASCII (tests/fuzz, fuzz_ply). So the format is on line 2, only there.
    if (line_no == 2 && word != "format")
      fail(at + "\"" + line + "\", expected the format line (format ascii 1.0) right after ply");
    if (word.empty() || word == "comment" || word == "obj_info") continue;
    if (word == "format") {
      if (line_no != 2) fail(at + "a second format line, expected one, on line 2");
      std::string f, version;
      words >> f >> version;
      if (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian")
        fail(at + "format \"" + f +
             "\", expected ascii, binary_little_endian or binary_big_endian");
      if (version.empty()) fail(at + "format " + f + " has no version, expected one (1.0)");
      binary = f != "ascii";
      big_endian = f == "binary_big_endian";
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
        elements.back().types.emplace_back(count_type, item_type);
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
        elements.back().types.emplace_back(type, "");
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
  // The lists' lengths are in the body, and CGAL's reader makes room for whatever a list says
  // (an int32 length of 540 million in a 437-byte file was 2.2 GB, tests/fuzz, fuzz_ply): every
  // list is walked first, its length held to the bytes left and to the mesh limit.
  in.clear();
  in.seekg(std::streamoff(header_bytes));
  Body b(in, body);
  const unsigned long long limit = map::input_limits().mesh_elements;
  std::string token;
  for (const auto& e : elements) {
    bool has_list = false;
    unsigned long long row_bytes = 0;
    for (const auto& [type, item] : e.types) {
      has_list = has_list || !item.empty();
      row_bytes += std::uint64_t(binary_size(type));
    }
    if (binary && !has_list) {  // rows of a fixed size
      if (!b.skip(e.count * row_bytes))
        fail("element " + e.name + ": the file ends inside its rows");
      continue;
    }
    for (unsigned long long row = 0; row < e.count; ++row)
      for (std::size_t p = 0; p < e.types.size(); ++p) {
        const auto& [type, item] = e.types[p];
        const auto where = [&] {
          return "element " + e.name + " row " + std::to_string(row) + " property " +
                 e.properties[p].first;
        };
        // An ASCII value that is not one whole value of its type.
        const auto check_value = [&](const std::string& of) {
          double v = 0;
          if (!ascii_value(token, of, v))
            fail(where() + ": \"" + token + "\", expected one " + of + " value" +
                 (integer_range(of).first != integer_range(of).second
                      ? " (a whole number from " + token_of(integer_range(of).first) + " to " +
                            token_of(integer_range(of).second) + ")"
                      : " (a finite decimal number)"));
        };
        if (item.empty()) {
          if (!(binary ? b.skip(std::uint64_t(binary_size(type))) : b.token(token)))
            fail(where() + ": the file ends, expected more values");
          if (!binary) check_value(type);
          continue;
        }
        double length = 0;
        if (binary) {
          unsigned char bytes[8] = {0};
          if (!b.read(bytes, binary_size(type)))
            fail(where() + ": the file ends, expected a list's length");
          length = binary_count(bytes, binary_size(type), big_endian, type);
        } else {
          if (!b.token(token)) fail(where() + ": the file ends, expected a list's length");
          // Read as a number of any kind, so that "2.5" is named as a length that is not whole.
          if (!ascii_value(token, "double", length))
            fail(where() + ": a list's length \"" + token + "\", expected a number");
        }
        // CGAL casts a length to its count type: 300 as uchar is 44, a list it would read short.
        const auto [low, high] = integer_range(type);
        if (low != high && !(length >= low && length <= high))
          fail(where() + ": a list's length " + token_of(length) + ", expected a " + type +
               " (at most " + token_of(high) + ")");
        const int item_bytes = binary ? binary_size(item) : 2;  // an ASCII value and a space
        if (!(length >= 0) || length != std::floor(length) || length > double(limit) ||
            length * item_bytes > double(b.left()) + 1)
          fail(where() + ": a list of " + token_of(length) + " items, expected a whole number " +
               "of at most " +
               std::to_string(std::min<unsigned long long>(
                   limit, (b.left() + 1) / std::uint64_t(item_bytes))) +
               " (the bytes left and the mesh_elements limit)");
        const auto n = (unsigned long long)length;
        if (binary) {
          if (!b.skip(n * std::uint64_t(item_bytes)))
            fail(where() + ": the file ends inside a list");
        } else {
          for (unsigned long long k = 0; k < n; ++k) {
            if (!b.token(token)) fail(where() + ": the file ends inside a list");
            check_value(item);
          }
        }
      }
  }
}

}  // namespace furrow::mesh::detail
