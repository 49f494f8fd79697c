#include "exr_header.hpp"

#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTileDescription.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <vector>

#include "exr_channels.hpp"
#include "furrow/error.hpp"
#include "furrow/map/input_file.hpp"
#include "furrow/map/input_limits.hpp"

namespace furrow::map::detail {

// ExrCompression mirrors Imf::Compression value for value, so conversions are casts.
static_assert(int(ExrCompression::none) == Imf::NO_COMPRESSION);
static_assert(int(ExrCompression::rle) == Imf::RLE_COMPRESSION);
static_assert(int(ExrCompression::zips) == Imf::ZIPS_COMPRESSION);
static_assert(int(ExrCompression::zip) == Imf::ZIP_COMPRESSION);
static_assert(int(ExrCompression::piz) == Imf::PIZ_COMPRESSION);
static_assert(int(ExrCompression::pxr24) == Imf::PXR24_COMPRESSION);
static_assert(int(ExrCompression::b44) == Imf::B44_COMPRESSION);
static_assert(int(ExrCompression::b44a) == Imf::B44A_COMPRESSION);
static_assert(int(ExrCompression::dwaa) == Imf::DWAA_COMPRESSION);
static_assert(int(ExrCompression::dwab) == Imf::DWAB_COMPRESSION);

namespace {

// Attributes OpenEXR writes itself; a provenance entry under one of these names would clash.
const std::set<std::string> k_reserved_attributes = {"channels",
                                                     "compression",
                                                     "dataWindow",
                                                     "displayWindow",
                                                     "lineOrder",
                                                     "pixelAspectRatio",
                                                     "screenWindowCenter",
                                                     "screenWindowWidth",
                                                     "tiles",
                                                     "name",
                                                     "type",
                                                     "version",
                                                     "chunkCount",
                                                     "maxSamplesPerPixel",
                                                     "view",
                                                     "multiView"};

std::string box_text(const Box2i& b) {
  return "(" + std::to_string(b.min_x) + ", " + std::to_string(b.min_y) + ") - (" +
         std::to_string(b.max_x) + ", " + std::to_string(b.max_y) + ")";
}

Imath::Box2i to_imath(const Box2i& b) {
  return Imath::Box2i(Imath::V2i(b.min_x, b.min_y), Imath::V2i(b.max_x, b.max_y));
}

// Scanlines a chunk holds, per compression (OpenEXR's file layout).
int lines_per_chunk(int compression) {
  switch (compression) {
    case Imf::ZIP_COMPRESSION:
    case Imf::PXR24_COMPRESSION:
      return 16;
    case Imf::PIZ_COMPRESSION:
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
    case Imf::DWAA_COMPRESSION:
      return 32;
    case Imf::DWAB_COMPRESSION:
      return 256;
    default:
      return 1;
  }
}

// The most a compressor expands one stored byte into, where its format bounds it: zlib's 1032
// (ZIP; PXR24 also widens 24-bit floats to 32), RLE's 128-byte runs in 2 bytes, B44A's flat
// 4 x 4 half block in 3 bytes, PIZ's Huffman runs (at least 10 bits for 255 16-bit values). DWA
// nests zlib over Huffman: no useful bound (0).
double largest_ratio(int compression) {
  switch (compression) {
    case Imf::NO_COMPRESSION:
      return 1;
    case Imf::RLE_COMPRESSION:
      return 64;
    case Imf::ZIPS_COMPRESSION:
    case Imf::ZIP_COMPRESSION:
      return 1032;
    case Imf::PXR24_COMPRESSION:
      return 1032.0 * 4 / 3;
    case Imf::PIZ_COMPRESSION:
      return 410;
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
      return 32.0 / 3;
    default:
      return 0;
  }
}

// Our own walk over an EXR's headers, before OpenEXR sees them: OpenEXR reserves what they
// declare (a string attribute's bytes, a line offset table of one entry per chunk of the data
// window) before it reads any of it, so that a 100-byte file declaring a 2 GB attribute or a
// 2^31-line image took gigabytes. Every attribute must fit in the file and the attribute limit,
// every part's data window in the image limits, its chunk table and least chunk data in the
// file, and its texels in what the file's bytes can hold at its compressor's largest ratio.
class ExrHeaderWalk {
 public:
  struct NeedMore {};  // the headers go on past the bytes read so far

  ExrHeaderWalk(const char* fn, const std::string& path, std::vector<char> bytes)
      : m_fn(fn), m_path(path), m_bytes(std::move(bytes)) {}

  void walk(std::uint64_t file_bytes) {
    m_file_bytes = file_bytes;
    m_at = 4;
    const std::uint32_t version = u32("the version field");
    const bool multipart = version & 0x1000, tiled_single = version & 0x200;
    const bool deep = version & 0x800;
    for (int part = 0;; ++part) {
      if (multipart && peek() == 0) break;  // the empty header that ends a multipart file's list
      Part p;
      p.tiled = tiled_single;
      while (peek() != 0) attribute(p);
      ++m_at;  // the header's terminating null byte
      if (!deep) check_part(p, part);
      if (!multipart) break;
    }
  }

 private:
  struct Part {
    bool has_window = false, tiled = false, has_tiles = false;
    std::int64_t width = 0, height = 0;
    int compression = 0;
    double bytes_per_texel = 0;  // the channels' stored bytes, per texel of the window
    std::uint32_t tile_w = 0, tile_h = 0;
    std::int64_t chunk_count = -1;
  };

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(std::string(m_fn) + ": '" + m_path + "' " + why);
  }
  [[noreturn]] void truncated(const char* what) const {
    if (m_bytes.size() < m_file_bytes) throw NeedMore{};
    fail(std::string("ends inside its header (") + what +
         "); expected a whole OpenEXR file (truncated?)");
  }
  int peek() const {
    if (m_at >= m_bytes.size()) truncated("before the header's end");
    return static_cast<unsigned char>(m_bytes[m_at]);
  }
  std::uint32_t u32(const char* what) {
    if (m_bytes.size() < 4 || m_at > m_bytes.size() - 4) truncated(what);
    std::uint32_t v = 0;
    std::memcpy(&v, m_bytes.data() + m_at, 4);  // little-endian, as this machine
    m_at += 4;
    return v;
  }
  std::string text(const char* what) {
    const auto begin = m_bytes.begin() + std::ptrdiff_t(m_at);
    const auto end = std::find(begin, m_bytes.end(), '\0');
    if (end == m_bytes.end()) truncated(what);
    std::string t(begin, end);
    m_at += t.size() + 1;
    return t;
  }

  void attribute(Part& p) {
    const std::string name = text("an attribute name"), type = text("an attribute type");
    const std::uint32_t size = u32("an attribute size");
    const std::uint64_t left = m_file_bytes - std::min<std::uint64_t>(m_at, m_file_bytes);
    if (size > left || std::int32_t(size) < 0)
      fail("declares its attribute " + quoted(name) + " of " + std::to_string(size) +
           " bytes, more than the " + std::to_string(left) + " bytes left in the file");
    check_limit(m_fn, m_path, "the size of attribute " + quoted(name), size,
                input_limits().attribute_bytes, "attribute_bytes");
    if (m_at + size > m_bytes.size()) truncated("an attribute's value");
    const char* v = m_bytes.data() + m_at;
    const auto i32 = [&](std::size_t k) {
      std::int32_t x = 0;
      std::memcpy(&x, v + 4 * k, 4);
      return x;
    };
    check_value_size(name, type, v, size);
    if (name == "dataWindow" && type == "box2i" && size == 16) {
      p.has_window = true;
      p.width = std::int64_t(i32(2)) - i32(0) + 1;
      p.height = std::int64_t(i32(3)) - i32(1) + 1;
    } else if (name == "compression" && type == "compression" && size == 1) {
      p.compression = static_cast<unsigned char>(v[0]);
    } else if (name == "tiles" && type == "tiledesc" && size == 9) {
      p.tiled = p.has_tiles = true;
      std::memcpy(&p.tile_w, v, 4);
      std::memcpy(&p.tile_h, v + 4, 4);
    } else if (name == "chunkCount" && type == "int" && size == 4) {
      p.chunk_count = i32(0);
    } else if (name == "channels" && type == "chlist") {
      // name\0, pixel type (int), pLinear + 3 reserved, x and y sampling (ints); then \0.
      for (std::size_t k = 0; k < size && v[k] != 0;) {
        const std::size_t name_end = std::find(v + k, v + size, '\0') - v;
        if (name_end + 17 > size) break;  // OpenEXR reports the broken list
        std::int32_t pixel_type = 0, xs = 1, ys = 1;
        std::memcpy(&pixel_type, v + name_end + 1, 4);
        std::memcpy(&xs, v + name_end + 9, 4);
        std::memcpy(&ys, v + name_end + 13, 4);
        // HALF, else UINT or FLOAT; a subsampled channel has a sample every xs x ys texels.
        p.bytes_per_texel += (pixel_type == 1 ? 2.0 : 4.0) / std::max(1.0, double(xs) * ys);
        k = name_end + 17;
      }
    }
    m_at += size;
  }

  // OpenEXR reads a value of a fixed-size type at that size whatever size the file gave it, and
  // a channel list or string vector by its own contents: a size that disagrees would make
  // OpenEXR read the rest of the header out of step with this walk (a 1.8 GB "attribute" it
  // then reserved, tests/fuzz fuzz_exr). So the sizes must agree.
  void check_value_size(const std::string& name, const std::string& type, const char* v,
                        std::uint32_t size) const {
    static const std::pair<const char*, std::uint32_t> k_fixed[] = {
        {"box2i", 16},    {"box2f", 16},   {"compression", 1},
        {"lineOrder", 1}, {"envmap", 1},   {"deepImageState", 1},
        {"float", 4},     {"int", 4},      {"double", 8},
        {"v2i", 8},       {"v2f", 8},      {"v2d", 16},
        {"v3i", 12},      {"v3f", 12},     {"v3d", 24},
        {"m33f", 36},     {"m33d", 72},    {"m44f", 64},
        {"m44d", 128},    {"tiledesc", 9}, {"chromaticities", 32},
        {"keycode", 28},  {"timecode", 8}, {"rational", 8}};
    const auto wrong = [&](const std::string& expected) {
      fail("has attribute " + quoted(name) + " of type " + quoted(type) + " and " +
           std::to_string(size) + " bytes, expected " + expected);
    };
    for (const auto& [t, bytes] : k_fixed)
      if (type == t && size != bytes) wrong(std::to_string(bytes) + " bytes");
    if (type == "preview") {
      std::uint32_t w = 0, h = 0;
      if (size >= 8) {
        std::memcpy(&w, v, 4);
        std::memcpy(&h, v + 4, 4);
      }
      if (size < 8 || std::uint64_t(w) * h * 4 + 8 != size)
        wrong("8 + 4 x its width x height bytes");
    } else if (type == "chlist") {
      // Entries of a name and 16 bytes, then the null byte that ends the list, at its end.
      std::size_t k = 0;
      while (k < size && v[k] != 0) {
        const std::size_t name_end = std::size_t(std::find(v + k, v + size, '\0') - v);
        k = name_end + 17;
      }
      if (k + 1 != size) wrong("its channel entries and their terminating null byte");
    } else if (type == "stringvector") {
      for (std::size_t k = 0; k < size;) {
        std::int32_t n = -1;
        if (size - k >= 4) std::memcpy(&n, v + k, 4);
        if (n < 0 || std::uint64_t(n) > size - k - 4) wrong("strings that fit in it");
        k += 4 + std::size_t(n);
      }
    }
  }

  void check_part(const Part& p, int part) const {
    const InputLimits limits = input_limits();
    // Whether or not the version field says tiled: OpenEXR takes the attribute as it is.
    if (p.has_tiles && (p.tile_w < 1 || p.tile_h < 1 || p.tile_w > limits.image_side ||
                        p.tile_h > limits.image_side))
      fail("has tiles of " + std::to_string(p.tile_w) + " x " + std::to_string(p.tile_h) +
           " texels; expected 1 to " + std::to_string(limits.image_side) + " a side");
    // Without one, OpenEXR keeps its default window of 64 x 64.
    if (!p.has_window) return;
    const std::string which = part > 0 ? "part " + std::to_string(part) + "'s " : "";
    if (p.width < 1 || p.height < 1)
      fail("has a data window of " + std::to_string(p.width) + " x " + std::to_string(p.height) +
           " texels; expected at least 1 x 1");
    check_limit(m_fn, m_path, which + "data window width", std::uint64_t(p.width),
                limits.image_side, "image_side");
    check_limit(m_fn, m_path, which + "data window height", std::uint64_t(p.height),
                limits.image_side, "image_side");
    const std::uint64_t texels = std::uint64_t(p.width) * std::uint64_t(p.height);
    check_limit(m_fn, m_path, which + "data window (width x height)", texels, limits.texels,
                "texels");
    // One offset table entry (8 bytes) and at least a chunk header (8 bytes scanline, 20
    // tiled) per chunk.
    std::uint64_t chunks = 0;
    if (p.tiled && p.tile_w > 0 && p.tile_h > 0)
      chunks = ((std::uint64_t(p.width) + p.tile_w - 1) / p.tile_w) *
               ((std::uint64_t(p.height) + p.tile_h - 1) / p.tile_h);
    else if (!p.tiled)
      chunks = (std::uint64_t(p.height) + lines_per_chunk(p.compression) - 1) /
               std::uint64_t(lines_per_chunk(p.compression));
    if (p.chunk_count >= 0) chunks = std::max(chunks, std::uint64_t(p.chunk_count));
    const std::uint64_t per_chunk = p.tiled ? 28 : 16;
    if (chunks > m_file_bytes / per_chunk)
      fail("declares " + which + std::to_string(chunks) + " chunks (" + std::to_string(p.width) +
           " x " + std::to_string(p.height) + " texels), more than its " +
           std::to_string(m_file_bytes) + " bytes can hold at " + std::to_string(per_chunk) +
           " bytes a chunk at least; expected a whole OpenEXR file (truncated?)");
    const double ratio = largest_ratio(p.compression);
    const double stored = double(texels) * double(p.bytes_per_texel);
    if (ratio > 0 && stored > ratio * double(m_file_bytes) + 65536.0)
      fail("declares " + which + std::to_string(p.width) + " x " + std::to_string(p.height) +
           " texels of " + number_text(p.bytes_per_texel) + " bytes, more than its " +
           std::to_string(m_file_bytes) +
           " bytes can hold at its compression's largest ratio; expected a whole OpenEXR file "
           "(truncated?)");
  }

  const char* m_fn;
  const std::string& m_path;
  std::vector<char> m_bytes;
  std::uint64_t m_file_bytes = 0;
  std::size_t m_at = 0;
};

}  // namespace

void check_exr_file(const char* fn, const std::string& path) {
  require_input_file(fn, path);
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(magic), 4);
  if (!in) {
    throw InputError(std::string(fn) + ": '" + path + "' is " +
                     (in.gcount() == 0 ? "empty" : "too short to be an OpenEXR file") +
                     ", expected an OpenEXR file");
  }
  if (magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 || magic[3] != 0x01) {
    throw InputError(std::string(fn) + ": '" + path +
                     "' is not an OpenEXR file (expected the magic bytes 76 2f 31 01)");
  }
  // The headers are at the file's start, usually a few kB: read 64 kB, and more while they go
  // on (each attribute's size already checked against the file and the limit).
  std::error_code ec;
  const std::uint64_t file_bytes = std::filesystem::file_size(path, ec);
  for (std::uint64_t head = 65536;; head *= 4) {
    std::vector<char> bytes(std::size_t(std::min(head, file_bytes)));
    in.clear();
    in.seekg(0);
    in.read(bytes.data(), std::streamsize(bytes.size()));
    bytes.resize(std::size_t(in.gcount()));
    try {
      ExrHeaderWalk(fn, path, std::move(bytes)).walk(file_bytes);
      break;
    } catch (const ExrHeaderWalk::NeedMore&) {
      if (head >= file_bytes) throw InternalError("check_exr_file(): header walk past the file");
    }
  }
  // OpenEXR's own limits too, for what it reads itself.
  const InputLimits limits = input_limits();
  const int side = int(std::min<std::uint64_t>(limits.image_side, 0x7fffffff));
  Imf::Header::setMaxImageSize(side, side);
  Imf::Header::setMaxTileSize(side, side);
}

Imf::Header make_header(const char* fn, const std::string& path, int width, int height,
                        const ExrWriteOptions& options) {
  Box2i data_window{0, 0, width - 1, height - 1};
  Box2i display_window = data_window;
  if (options.has_windows) {
    data_window = options.data_window;
    display_window = options.display_window;
    if (data_window.width() != width || data_window.height() != height) {
      throw InputError(std::string(fn) + ": data window " + box_text(data_window) + " for '" +
                       path + "' is " + std::to_string(data_window.width()) + " x " +
                       std::to_string(data_window.height()) + ", expected the maps' size " +
                       std::to_string(width) + " x " + std::to_string(height));
    }
    if (display_window.width() < 1 || display_window.height() < 1) {
      throw InputError(std::string(fn) + ": display window " + box_text(display_window) + " for '" +
                       path + "' is empty; expected max >= min");
    }
  }
  if (options.tiled && (options.tile_width < 1 || options.tile_height < 1)) {
    throw UsageError(std::string(fn) + ": tile size " + std::to_string(options.tile_width) + " x " +
                     std::to_string(options.tile_height) + " for '" + path + "' is not positive");
  }
  if (options.zip_level < 0 || options.zip_level > 9) {
    throw UsageError(std::string(fn) + ": zip level " + std::to_string(options.zip_level) +
                     " for '" + path + "', expected 1 to 9 (0: OpenEXR's default)");
  }
  if (options.threads < 0) {
    throw UsageError(std::string(fn) + ": " + std::to_string(options.threads) +
                     " codec threads for '" + path + "', expected 0 (global setting) or more");
  }

  Imf::Header header(to_imath(display_window), to_imath(data_window), 1.0f, Imath::V2f(0, 0), 1.0f,
                     Imf::INCREASING_Y, Imf::Compression(int(options.compression)));
  if (options.zip_level > 0) header.zipCompressionLevel() = options.zip_level;
  for (const auto& [key, value] : options.attributes) {
    if (key.empty() || k_reserved_attributes.count(key) != 0) {
      throw InputError(std::string(fn) + ": attribute name " + quoted(key) + " for '" + path +
                       "' is " + (key.empty() ? "empty" : "reserved by OpenEXR") +
                       "; expected a name like 'furrow:version'");
    }
    header.insert(key, Imf::StringAttribute(value));
  }
  if (options.tiled) {
    header.setTileDescription(Imf::TileDescription(unsigned(options.tile_width),
                                                   unsigned(options.tile_height), Imf::ONE_LEVEL));
  }
  return header;
}

Box2i from_imath(const Imath::Box2i& b) {
  return Box2i{b.min.x, b.min.y, b.max.x, b.max.y};
}

Imf::PixelType pixel_type(Precision p) {
  return p == Precision::f16 ? Imf::HALF : Imf::FLOAT;
}

}  // namespace furrow::map::detail
