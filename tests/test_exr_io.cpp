#include <doctest/doctest.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfDeepScanLineOutputPart.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfTiledOutputFile.h>
#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <set>

#include "file_checks.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/map_info.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace furrow::map;
using furrow::test::ScratchDir;

using furrow::test::contains;
using furrow::test::entries;
using furrow::test::FileSizeLimit;
using furrow::test::message_of;
using furrow::test::read_bytes;
using furrow::test::write_bytes;

namespace {

const ExrCompression k_lossless[] = {ExrCompression::none, ExrCompression::rle,
                                     ExrCompression::zips, ExrCompression::zip,
                                     ExrCompression::piz};
const ExrCompression k_lossy[] = {ExrCompression::pxr24, ExrCompression::b44, ExrCompression::b44a,
                                  ExrCompression::dwaa, ExrCompression::dwab};

// Random bit patterns: every value a channel can hold, NaN payloads and subnormals included.
Map random_bits(int w, int h, int c, Precision p, unsigned seed) {
  Map m(w, h, c, p);
  std::mt19937 rng(seed);
  auto* bytes = static_cast<unsigned char*>(m.data());
  for (std::size_t i = 0; i < m.byte_size(); ++i) bytes[i] = static_cast<unsigned char>(rng());
  return m;
}

// Finite values spread over many magnitudes, all exactly representable in half.
Map half_values(int w, int h, int c, unsigned seed) {
  Map m(w, h, c);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> e(-12, 12);
  for (std::size_t i = 0; i < m.value_count(); ++i) {
    m.set(i, half_to_float(float_to_half(std::ldexp(u(rng), e(rng)))));
  }
  return m;
}

// Smooth values in [0.1, 0.9], the kind of content lossy codecs are made for.
Map smooth(int w, int h, int c) {
  Map m(w, h, c);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int k = 0; k < c; ++k) {
        m.set(x, y, k,
              0.5f + 0.4f * std::sin(0.11f * float(x) + float(k)) *
                         std::cos(0.07f * float(y) - 0.5f * float(k)));
      }
    }
  }
  return m;
}

bool same_bits(const Map& a, const Map& b) {
  return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
         a.precision() == b.precision() && std::memcmp(a.data(), b.data(), a.byte_size()) == 0;
}

float max_abs_diff(const Map& a, const Map& b) {
  float d = 0.0f;
  for (std::size_t i = 0; i < a.value_count(); ++i) d = std::max(d, std::fabs(a.get(i) - b.get(i)));
  return d;
}

void write_deep_scanline(const std::string& path) {
  Imf::Header header(4, 3);
  header.setType(Imf::DEEPSCANLINE);
  header.compression() = Imf::ZIPS_COMPRESSION;
  header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
  std::vector<unsigned> counts(12, 1);
  std::vector<float> z(12, 2.5f);
  std::vector<float*> pointers(12);
  for (std::size_t i = 0; i < 12; ++i) pointers[i] = &z[i];
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()),
                                       sizeof(unsigned), 4 * sizeof(unsigned)));
  fb.insert("Z", Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(pointers.data()),
                                sizeof(float*), 4 * sizeof(float*), sizeof(float)));
  Imf::DeepScanLineOutputFile out(path.c_str(), header);
  out.setFrameBuffer(fb);
  out.writePixels(3);
}

// Part 0 "beauty": R G B = 1, 2, 3; part 1 "detail": s1.x..s1.w = 10, 11, 12, 13; part 2
// "deep" (when asked): deep scanline Z.
void write_multi_part(const std::string& path, bool with_deep) {
  const int w = 8, h = 6;
  std::vector<Imf::Header> headers(with_deep ? 3 : 2, Imf::Header(w, h));
  headers[0].setName("beauty");
  headers[0].setType(Imf::SCANLINEIMAGE);
  for (const char* n : {"R", "G", "B"}) headers[0].channels().insert(n, Imf::Channel(Imf::FLOAT));
  headers[1].setName("detail");
  headers[1].setType(Imf::SCANLINEIMAGE);
  for (const char* n : {"s1.x", "s1.y", "s1.z", "s1.w"}) {
    headers[1].channels().insert(n, Imf::Channel(Imf::FLOAT));
  }
  if (with_deep) {
    headers[2].setName("deep");
    headers[2].setType(Imf::DEEPSCANLINE);
    headers[2].compression() = Imf::ZIPS_COMPRESSION;
    headers[2].channels().insert("Z", Imf::Channel(Imf::FLOAT));
  }
  Imf::MultiPartOutputFile file(path.c_str(), headers.data(), int(headers.size()));
  std::vector<float> beauty(std::size_t(w * h * 3));
  for (std::size_t i = 0; i < beauty.size(); ++i) beauty[i] = float(i % 3 + 1);
  std::vector<float> detail(std::size_t(w * h * 4));
  for (std::size_t i = 0; i < detail.size(); ++i) detail[i] = float(i % 4 + 10);
  {
    Imf::FrameBuffer fb;
    const char* names[] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(beauty.data() + c),
                                     3 * sizeof(float), 3 * sizeof(float) * w));
    }
    Imf::OutputPart part(file, 0);
    part.setFrameBuffer(fb);
    part.writePixels(h);
  }
  {
    Imf::FrameBuffer fb;
    const char* names[] = {"s1.x", "s1.y", "s1.z", "s1.w"};
    for (int c = 0; c < 4; ++c) {
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(detail.data() + c),
                                     4 * sizeof(float), 4 * sizeof(float) * w));
    }
    Imf::OutputPart part(file, 1);
    part.setFrameBuffer(fb);
    part.writePixels(h);
  }
  if (with_deep) {
    std::vector<unsigned> counts(std::size_t(w * h), 1);
    std::vector<float> z(std::size_t(w * h), 1.0f);
    std::vector<float*> pointers(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) pointers[i] = &z[i];
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()),
                                         sizeof(unsigned), w * sizeof(unsigned)));
    fb.insert("Z", Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(pointers.data()),
                                  sizeof(float*), w * sizeof(float*), sizeof(float)));
    Imf::DeepScanLineOutputPart part(file, 2);
    part.setFrameBuffer(fb);
    part.writePixels(h);
  }
}

}  // namespace

TEST_CASE(
    "every lossless compression round-trips float and half bits exactly, scanline and tiled") {
  ScratchDir dir;
  const int sizes[][2] = {{1, 1}, {17, 9}, {130, 67}};
  unsigned seed = 1;
  for (ExrCompression c : k_lossless) {
    for (Precision p : {Precision::f32, Precision::f16}) {
      for (bool tiled : {false, true}) {
        for (const auto& size : sizes) {
          CAPTURE(to_string(c));
          CAPTURE(to_string(p));
          CAPTURE(tiled);
          CAPTURE(size[0]);
          const Map m = random_bits(size[0], size[1], 4, p, seed++);
          ExrWriteOptions options;
          options.precision = p;
          options.compression = c;
          options.tiled = tiled;
          options.tile_width = 16;
          options.tile_height = 32;
          const std::string path = dir.file("lossless.exr");
          write_exr(path, m, options);
          const Map back = read_exr(path, "", p);
          REQUIRE(same_bits(back, m));
        }
      }
    }
  }
}

TEST_CASE("lossy compressions keep smooth maps close to the original") {
  ScratchDir dir;
  const Map m = smooth(130, 67, 4);
  for (ExrCompression c : k_lossy) {
    for (Precision p : {Precision::f32, Precision::f16}) {
      for (bool tiled : {false, true}) {
        CAPTURE(to_string(c));
        CAPTURE(to_string(p));
        CAPTURE(tiled);
        ExrWriteOptions options;
        options.precision = p;
        options.compression = c;
        options.tiled = tiled;
        const std::string path = dir.file("lossy.exr");
        write_exr(path, m, options);
        const Map back = read_exr(path);
        REQUIRE(back.width() == 130);
        REQUIRE(back.channels() == 4);
        // Half storage alone costs up to 2.4e-4 here; b44 quantizes 4x4 blocks; dwa is a DCT.
        const float tolerance = c == ExrCompression::pxr24                              ? 5e-4f
                                : c == ExrCompression::b44 || c == ExrCompression::b44a ? 5e-3f
                                                                                        : 2e-2f;
        CHECK(max_abs_diff(back, m) < tolerance);
      }
    }
  }
}

TEST_CASE("pxr24 keeps half exactly and rounds float to 24 bits") {
  ScratchDir dir;
  const Map h = random_bits(33, 20, 3, Precision::f16, 7);
  ExrWriteOptions options;
  options.compression = ExrCompression::pxr24;
  options.precision = Precision::f16;
  write_exr(dir.file("h.exr"), h, options);
  CHECK(same_bits(read_exr(dir.file("h.exr"), "", Precision::f16), h));

  const Map f = half_values(33, 20, 3, 8);
  Map fine(33, 20, 3);
  for (std::size_t i = 0; i < fine.value_count(); ++i) fine.set(i, f.get(i) * 1.0001234f);
  options.precision = Precision::f32;
  write_exr(dir.file("f.exr"), fine, options);
  const Map back = read_exr(dir.file("f.exr"));
  for (std::size_t i = 0; i < fine.value_count(); ++i) {
    REQUIRE(std::fabs(back.get(i) - fine.get(i)) <= std::fabs(fine.get(i)) * 1e-4f);
  }
}

TEST_CASE("half storage rounds float maps to nearest even, as float_to_half does") {
  ScratchDir dir;
  Map m(19, 7, 2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-300.0f, 300.0f);
  for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, u(rng));
  ExrWriteOptions options;
  options.precision = Precision::f16;
  write_exr(dir.file("h.exr"), m, options);
  const Map as_half = read_exr(dir.file("h.exr"), "", Precision::f16);
  const Map as_float = read_exr(dir.file("h.exr"), "", Precision::f32);
  for (std::size_t i = 0; i < m.value_count(); ++i) {
    REQUIRE(as_half.f16()[i] == float_to_half(m.get(i)));
    REQUIRE(as_float.get(i) == half_to_float(float_to_half(m.get(i))));
  }
  // A half map written as float widens exactly.
  const Map h = m.converted(Precision::f16);
  options.precision = Precision::f32;
  write_exr(dir.file("f.exr"), h, options);
  CHECK(same_bits(read_exr(dir.file("f.exr"), "", Precision::f16), h));
}

TEST_CASE("maps written in the other precision are converted by bands: the bytes of a whole map") {
  // Taller than a band (256 rows), not a whole number of bands, chunks or tiles; a float main
  // layer and a half named layer into a half file, and the reverse into a float file; scanline
  // and tiled, offset data windows; against the same layers converted beforehand (no band).
  ScratchDir dir;
  const Map main_layer = random_bits(37, 601, 3, Precision::f32, 21);
  const Map named = random_bits(37, 601, 4, Precision::f16, 22);
  for (const Precision file : {Precision::f16, Precision::f32}) {
    for (const bool tiled : {false, true}) {
      for (const ExrCompression codec : {ExrCompression::zip, ExrCompression::piz}) {
        ExrWriteOptions o;
        o.precision = file;
        o.compression = codec;
        o.tiled = tiled;
        o.tile_width = 16;
        o.tile_height = 48;
        o.has_windows = true;
        o.data_window = Box2i{-5, 7, 31, 607};
        o.display_window = Box2i{0, 0, 40, 620};
        CAPTURE(tiled);
        CAPTURE(to_string(file));
        write_exr(dir.file("banded.exr"), {NamedLayer{"", main_layer}, NamedLayer{"s1", named}}, o);
        const Map a = main_layer.converted(file), b = named.converted(file);
        write_exr(dir.file("whole.exr"), std::vector<LayerView>{{"", &a}, {"s1", &b}}, o);
        REQUIRE(read_bytes(dir.file("banded.exr")) == read_bytes(dir.file("whole.exr")));
        const auto back = read_exr_layers(dir.file("banded.exr"), {"", "s1"}, file);
        CHECK(same_bits(back[0].map, a));
        CHECK(same_bits(back[1].map, b));
      }
    }
  }
}

TEST_CASE("several named layers of 4 channels round trip beside the main layer") {
  ScratchDir dir;
  const std::string path = dir.file("layers.exr");
  const Map rgb = half_values(17, 9, 3, 11);
  const Map s1 = half_values(17, 9, 4, 12);
  const Map s2 = half_values(17, 9, 4, 13);
  const Map s3 = half_values(17, 9, 4, 14).converted(Precision::f16);
  ExrWriteOptions options;
  options.precision = Precision::f16;
  write_exr(path, {{"", rgb}, {"s1", s1}, {"s2", s2}, {"s3", s3}}, options);

  CHECK(list_exr_layers(path) == std::vector<std::string>{"", "s1", "s2", "s3"});
  const std::vector<NamedLayer> back = read_exr_layers(path, {"s3", "s1", "s2"});
  REQUIRE(back.size() == 3u);
  CHECK(back[0].name == "s3");
  CHECK(back[1].name == "s1");
  CHECK(same_bits(back[1].map, s1));
  CHECK(same_bits(back[2].map, s2));
  CHECK(same_bits(back[0].map, s3.converted(Precision::f32)));
  CHECK(same_bits(read_exr(path), rgb));
  CHECK(same_bits(read_exr(path, "s2", Precision::f16), s2.converted(Precision::f16)));

  const MapInfo info = inspect_map(path);
  std::vector<std::string> names;
  for (const ChannelInfo& c : info.parts.at(0).channels) names.push_back(c.name);
  CHECK(names == std::vector<std::string>{"B", "G", "R", "s1.w", "s1.x", "s1.y", "s1.z", "s2.w",
                                          "s2.x", "s2.y", "s2.z", "s3.w", "s3.x", "s3.y", "s3.z"});
  for (const ChannelInfo& c : info.parts.at(0).channels) CHECK(c.type == "half");
}

TEST_CASE("layers of 1 to 3 channels are stored as .x .y .z - a 1-channel main layer as Y") {
  ScratchDir dir;
  const std::string path = dir.file("small.exr");
  const Map y = half_values(5, 4, 1, 1);
  const Map a = half_values(5, 4, 1, 2);
  const Map b = half_values(5, 4, 2, 3);
  const Map c = half_values(5, 4, 3, 4);
  write_exr(path, {{"", y}, {"a", a}, {"b", b}, {"c", c}});
  const MapInfo info = inspect_map(path);
  std::vector<std::string> names;
  for (const ChannelInfo& ch : info.parts.at(0).channels) names.push_back(ch.name);
  CHECK(names == std::vector<std::string>{"Y", "a.x", "b.x", "b.y", "c.x", "c.y", "c.z"});
  const auto back = read_exr_layers(path, {"", "a", "b", "c"});
  CHECK(same_bits(back[0].map, y));
  CHECK(same_bits(back[1].map, a));
  CHECK(same_bits(back[2].map, b));
  CHECK(same_bits(back[3].map, c));
  // One layer asked twice is read once and given twice.
  const auto twice = read_exr_layers(path, {"c", "c"});
  CHECK(same_bits(twice[0].map, c));
  CHECK(same_bits(twice[1].map, c));
}

TEST_CASE("a file without the asked layer gives InputError naming the file and the layer") {
  ScratchDir dir;
  const std::string path = dir.file("one.exr");
  write_exr(path, {{"s1", smooth(8, 8, 4)}});
  const std::string msg = message_of<furrow::InputError>([&] { read_exr(path, "s7"); });
  CHECK(contains(msg, path));
  CHECK(contains(msg, "'s7'"));
  CHECK(contains(msg, "map::read_exr()"));
  CHECK(contains(msg, "s1.x"));  // what the file has instead
  const std::string msg2 = message_of<furrow::InputError>([&] {
    read_exr_layers(path, {"s1", "s2"});
  });
  CHECK(contains(msg2, "'s2'"));
  CHECK(contains(msg2, "map::read_exr_layers()"));
}

TEST_CASE("the main layer of a file with only named layers is missing, not guessed") {
  ScratchDir dir;
  const std::string path = dir.file("named.exr");
  write_exr(path, {{"s1", smooth(8, 8, 4)}, {"s2", smooth(8, 8, 4)}});
  const std::string msg = message_of<furrow::InputError>([&] { read_exr(path); });
  CHECK(contains(msg, "main layer"));
  CHECK(contains(msg, path));
}

TEST_CASE("write_exr refuses layers of different sizes, duplicate and malformed names") {
  ScratchDir dir;
  const std::string path = dir.file("bad.exr");
  std::string msg = message_of<furrow::InputError>([&] {
    write_exr(path, {{"a", smooth(8, 8, 1)}, {"b", smooth(8, 9, 1)}});
  });
  CHECK(contains(msg, "8 x 9"));
  CHECK(contains(msg, path));
  msg = message_of<furrow::InputError>([&] {
    write_exr(path, {{"a", smooth(8, 8, 1)}, {"a", smooth(8, 8, 1)}});
  });
  CHECK(contains(msg, "a.x"));
  for (const char* name : {"a b", ".a", "a.", "a..b", "tab\t"}) {
    CAPTURE(name);
    CHECK_THROWS_AS(write_exr(path, {{name, smooth(4, 4, 1)}}), furrow::InputError);
  }
  CHECK_THROWS_AS(write_exr(path, std::vector<NamedLayer>{}), furrow::InputError);
  CHECK_THROWS_AS(write_exr(path, Map()), furrow::InputError);
  ExrWriteOptions options;
  options.tiled = true;
  options.tile_width = 0;
  CHECK_THROWS_AS(write_exr(path, smooth(4, 4, 1), options), furrow::UsageError);
  CHECK(entries(dir.path()) == 0u);
}

TEST_CASE("provenance attributes round trip as string attributes") {
  ScratchDir dir;
  const std::string path = dir.file("prov.exr");
  ExrWriteOptions options;
  options.attributes = {{"furrow:version", "0.1.0"},
                        {"furrow:command", "furrow extract --sigma 2,4,8 --precision half"},
                        {"furrow:numerics", "precision=half; blur=recursive"},
                        {"note", "two\nlines, ünïcode"},
                        {"empty", ""}};
  write_exr(path, smooth(9, 5, 3), options);
  ExrLayout layout;
  read_exr(path, "", Precision::f32, &layout);
  CHECK(layout.attributes == options.attributes);
  CHECK(inspect_map(path).parts.at(0).attributes == options.attributes);
}

TEST_CASE("attribute names OpenEXR reserves, or empty ones, are refused") {
  ScratchDir dir;
  for (const char* key : {"channels", "dataWindow", "compression", "name", ""}) {
    CAPTURE(key);
    ExrWriteOptions options;
    options.attributes[key] = "x";
    CHECK_THROWS_AS(write_exr(dir.file("r.exr"), smooth(4, 4, 1), options), furrow::InputError);
  }
  CHECK(entries(dir.path()) == 0u);
}

TEST_CASE("a data window unlike the display window is read as it is") {
  ScratchDir dir;
  const std::string path = dir.file("window.exr");
  const Map m = half_values(17, 9, 3, 5);
  ExrWriteOptions options;
  options.has_windows = true;
  options.data_window = Box2i{-3, 5, 13, 13};
  options.display_window = Box2i{0, 0, 31, 31};
  options.tiled = true;
  options.tile_width = options.tile_height = 8;
  write_exr(path, m, options);
  ExrLayout layout;
  const Map back = read_exr(path, "", Precision::f32, &layout);
  CHECK(same_bits(back, m));
  CHECK(layout.data_window.min_x == -3);
  CHECK(layout.data_window.min_y == 5);
  CHECK(layout.data_window.max_x == 13);
  CHECK(layout.data_window.max_y == 13);
  CHECK(layout.display_window.width() == 32);
  CHECK(layout.display_window.height() == 32);

  ExrLayout plain;
  write_exr(dir.file("plain.exr"), m);
  read_exr(dir.file("plain.exr"), "", Precision::f32, &plain);
  CHECK(plain.data_window.min_x == 0);
  CHECK(plain.data_window.max_x == 16);
  CHECK(plain.display_window.max_y == 8);
}

TEST_CASE("a data window of another size than the maps, or an empty display window, is refused") {
  ScratchDir dir;
  ExrWriteOptions options;
  options.has_windows = true;
  options.data_window = Box2i{0, 0, 15, 8};
  options.display_window = Box2i{0, 0, 31, 31};
  const std::string msg = message_of<furrow::InputError>(
      [&] { write_exr(dir.file("w.exr"), smooth(17, 9, 1), options); });
  CHECK(contains(msg, "16 x 9"));
  CHECK(contains(msg, "17 x 9"));
  options.data_window = Box2i{0, 0, 16, 8};
  options.display_window = Box2i{};
  CHECK_THROWS_AS(write_exr(dir.file("w.exr"), smooth(17, 9, 1), options), furrow::InputError);
}

TEST_CASE("tiled files are written as one level with the asked tile size") {
  ScratchDir dir;
  ExrWriteOptions options;
  options.tiled = true;
  options.tile_width = 32;
  options.tile_height = 16;
  options.compression = ExrCompression::piz;
  write_exr(dir.file("t.exr"), smooth(130, 67, 2), options);
  const PartInfo part = inspect_map(dir.file("t.exr")).parts.at(0);
  CHECK(part.tiled);
  CHECK(part.type == "tiledimage");
  CHECK(part.tile_width == 32);
  CHECK(part.tile_height == 16);
  CHECK(part.tile_levels == "one level");
  CHECK(part.compression == "piz");
}

TEST_CASE("a tiled mipmapped file is read at level 0") {
  ScratchDir dir;
  const std::string path = dir.file("mip.exr");
  const int w = 40, h = 24;
  {
    Imf::Header header(w, h);
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    header.setTileDescription(Imf::TileDescription(16, 16, Imf::MIPMAP_LEVELS));
    Imf::TiledOutputFile out(path.c_str(), header);
    for (int level = 0; level < out.numLevels(); ++level) {
      const int lw = out.levelWidth(level), lh = out.levelHeight(level);
      std::vector<float> pixels(std::size_t(lw * lh));
      for (int i = 0; i < lw * lh; ++i) pixels[std::size_t(i)] = level == 0 ? float(i) : -1.0f;
      Imf::FrameBuffer fb;
      fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(pixels.data()), sizeof(float),
                                sizeof(float) * std::size_t(lw)));
      out.setFrameBuffer(fb);
      out.writeTiles(0, out.numXTiles(level) - 1, 0, out.numYTiles(level) - 1, level);
    }
  }
  const Map m = read_exr(path);
  REQUIRE(m.width() == w);
  REQUIRE(m.height() == h);
  REQUIRE(m.channels() == 1);
  for (std::size_t i = 0; i < m.value_count(); ++i) REQUIRE(m.get(i) == float(i));
  CHECK(inspect_map(path).parts.at(0).tile_levels == "mipmap");
}

TEST_CASE("multi-part files: the first part by default, a named part on request") {
  ScratchDir dir;
  const std::string path = dir.file("parts.exr");
  write_multi_part(path, false);
  const Map beauty = read_exr(path);
  REQUIRE(beauty.channels() == 3);
  CHECK(beauty.get(3, 2, 0) == 1.0f);
  CHECK(beauty.get(3, 2, 2) == 3.0f);
  const auto detail = read_exr_layers(path, {"s1"}, Precision::f32, nullptr, "detail");
  REQUIRE(detail.at(0).map.channels() == 4);
  CHECK(detail[0].map.get(7, 5, 0) == 10.0f);
  CHECK(detail[0].map.get(7, 5, 3) == 13.0f);
  const auto by_name = read_exr_layers(path, {""}, Precision::f32, nullptr, "beauty");
  CHECK(same_bits(by_name.at(0).map, beauty));
  const std::string msg = message_of<furrow::InputError>(
      [&] { read_exr_layers(path, {""}, Precision::f32, nullptr, "nope"); });
  CHECK(contains(msg, "'nope'"));
  CHECK(contains(msg, "'detail'"));
  CHECK(contains(msg, path));
  // Layers are listed from the first part.
  CHECK(list_exr_layers(path) == std::vector<std::string>{""});
}

TEST_CASE("deep parts are refused with InputError, flat parts beside them still read") {
  ScratchDir dir;
  const std::string deep = dir.file("deep.exr");
  write_deep_scanline(deep);
  std::string msg = message_of<furrow::InputError>([&] { read_exr(deep); });
  CHECK(contains(msg, deep));
  CHECK(contains(msg, "deep"));

  const std::string mixed = dir.file("mixed.exr");
  write_multi_part(mixed, true);
  CHECK(read_exr(mixed).get(0, 0, 1) == 2.0f);
  msg = message_of<furrow::InputError>(
      [&] { read_exr_layers(mixed, {""}, Precision::f32, nullptr, "deep"); });
  CHECK(contains(msg, "deepscanline"));
  CHECK(contains(msg, mixed));
}

TEST_CASE("subsampled channels are refused, full-resolution ones beside them still read") {
  ScratchDir dir;
  const std::string path = dir.file("sub.exr");
  const int w = 8, h = 6;
  std::vector<float> full(std::size_t(w * h), 0.5f), sub(std::size_t(w * h / 4), 0.25f);
  {
    Imf::Header header(w, h);
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    header.channels().insert("c.x", Imf::Channel(Imf::FLOAT, 2, 2));
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(full.data()), sizeof(float),
                              sizeof(float) * w));
    fb.insert("c.x", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(sub.data()), sizeof(float),
                                sizeof(float) * (w / 2), 2, 2));
    Imf::OutputFile out(path.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }
  CHECK(read_exr(path).get(7, 5, 0) == 0.5f);
  const std::string msg = message_of<furrow::InputError>([&] { read_exr(path, "c"); });
  CHECK(contains(msg, "subsampled"));
  CHECK(contains(msg, "'c.x'"));
  CHECK(contains(msg, path));
}

TEST_CASE("truncated EXR files give InputError naming the file") {
  ScratchDir dir;
  const Map m = smooth(64, 48, 4);
  for (bool tiled : {false, true}) {
    ExrWriteOptions options;
    options.tiled = tiled;
    options.tile_width = options.tile_height = 16;
    const std::string whole = dir.file("whole.exr");
    write_exr(whole, m, options);
    const std::string bytes = read_bytes(whole);
    for (std::size_t keep : {bytes.size() / 2, bytes.size() - 1, std::size_t(40), std::size_t(5)}) {
      CAPTURE(tiled);
      CAPTURE(keep);
      const std::string path = dir.file("cut.exr");
      write_bytes(path, bytes.substr(0, keep));
      const std::string msg = message_of<furrow::InputError>([&] { read_exr(path); });
      CHECK(contains(msg, path));
      CHECK_THROWS_AS(inspect_map(path), furrow::InputError);
    }
  }
}

TEST_CASE("corrupt, empty, foreign and missing files give InputError naming the file") {
  ScratchDir dir;
  const std::string empty = dir.file("empty.exr");
  write_bytes(empty, "");
  CHECK(contains(message_of<furrow::InputError>([&] { read_exr(empty); }), empty));
  const std::string text = dir.file("text.exr");
  write_bytes(text, "this is not an image at all");
  CHECK(contains(message_of<furrow::InputError>([&] { read_exr(text); }), text));
  const std::string missing = dir.file("missing.exr");
  const std::string msg = message_of<furrow::InputError>([&] { read_exr(missing); });
  CHECK(contains(msg, missing));
  CHECK(contains(msg, "does not exist"));
  CHECK_THROWS_AS(list_exr_layers(missing), furrow::InputError);
  CHECK_THROWS_AS(read_exr(dir.path().string()), furrow::InputError);

  std::mt19937 rng(99);
  for (int trial = 0; trial < 40; ++trial) {
    std::string bytes = "\x76\x2f\x31\x01";
    if (trial % 2 == 1) bytes += std::string("\x02\x00\x00\x00", 4);  // a plausible version
    const std::size_t n = std::size_t(rng() % 3000);
    for (std::size_t i = 0; i < n; ++i) bytes += char(rng());
    const std::string path = dir.file("random.exr");
    write_bytes(path, bytes);
    CAPTURE(trial);
    CHECK(contains(message_of<furrow::InputError>([&] { read_exr(path); }), path));
    CHECK_THROWS_AS(inspect_map(path), furrow::InputError);
  }
}

TEST_CASE("damaged compressed pixel data gives InputError naming the file") {
  ScratchDir dir;
  const std::string whole = dir.file("whole.exr");
  write_exr(whole, smooth(64, 64, 4));  // zip
  std::string bytes = read_bytes(whole);
  for (std::size_t i = bytes.size() * 6 / 10; i < bytes.size() * 8 / 10; ++i) bytes[i] = '\xa5';
  const std::string path = dir.file("damaged.exr");
  write_bytes(path, bytes);
  CHECK(contains(message_of<furrow::InputError>([&] { read_exr(path); }), path));
  CHECK_THROWS_AS(inspect_map(path), furrow::InputError);
}

TEST_CASE("a failed EXR write leaves no file and no temporary behind") {
  ScratchDir dir;
  const std::string path = dir.file("big.exr");
  ExrWriteOptions options;
  options.compression = ExrCompression::none;
  const Map m = random_bits(256, 256, 4, Precision::f32, 1);
  std::string msg;
  {
    FileSizeLimit limit(64 * 1024);
    msg = message_of<furrow::OutputError>([&] { write_exr(path, m, options); });
  }
  CHECK(contains(msg, path));
  CHECK(entries(dir.path()) == 0u);
}

TEST_CASE("a failed EXR write keeps the file it would have replaced") {
  ScratchDir dir;
  const std::string path = dir.file("out.exr");
  const Map old_map = smooth(16, 16, 3);
  write_exr(path, old_map);
  for (bool tiled : {false, true}) {
    ExrWriteOptions options;
    options.compression = ExrCompression::none;
    options.tiled = tiled;
    const Map m = random_bits(256, 256, 4, Precision::f32, 2);
    {
      FileSizeLimit limit(64 * 1024);
      CHECK_THROWS_AS(write_exr(path, m, options), furrow::OutputError);
    }
    CHECK(same_bits(read_exr(path), old_map));
    CHECK(entries(dir.path()) == 1u);
  }
}

TEST_CASE("a write into a missing folder gives OutputError naming the path") {
  ScratchDir dir;
  const std::string path = dir.file("no/such/out.exr");
  CHECK(contains(message_of<furrow::OutputError>([&] { write_exr(path, smooth(4, 4, 1)); }), path));
}

TEST_CASE("codec threads change neither the written values nor the read ones") {
  ScratchDir dir;
  const int before = Imf::globalThreadCount();
  set_exr_threads(3);
  CHECK(Imf::globalThreadCount() == 3);
  const Map m = random_bits(130, 67, 4, Precision::f16, 21);
  ExrWriteOptions options;
  options.precision = Precision::f16;
  options.threads = 2;
  options.compression = ExrCompression::piz;
  write_exr(dir.file("t.exr"), m, options);
  CHECK(same_bits(read_exr(dir.file("t.exr"), "", Precision::f16), m));
  options.tiled = true;
  write_exr(dir.file("tt.exr"), m, options);
  CHECK(same_bits(read_exr(dir.file("tt.exr"), "", Precision::f16), m));
  set_exr_threads(before);
  CHECK(Imf::globalThreadCount() == before);
  CHECK_THROWS_AS(set_exr_threads(-1), furrow::UsageError);
  options.threads = -2;
  CHECK_THROWS_AS(write_exr(dir.file("n.exr"), m, options), furrow::UsageError);
}

TEST_CASE("the shared sample EXR files read as their headers say, or are refused clearly") {
  const fs::path exr = furrow::test::shared_data_or_skip("exr");
  if (exr.empty()) return;
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(exr)) {
    if (entry.path().extension() != ".exr") continue;
    ++files;
    const std::string path = entry.path().string();
    CAPTURE(path);
    const MapInfo info = inspect_map(path);
    REQUIRE_FALSE(info.parts.empty());
    const PartInfo& part = info.parts.front();
    for (const std::string& layer : list_exr_layers(path)) {
      CAPTURE(layer);
      try {
        ExrLayout layout;
        const auto maps = read_exr_layers(path, {layer}, Precision::f32, &layout);
        CHECK(maps.at(0).map.width() == part.data_window.width());
        CHECK(maps.at(0).map.height() == part.data_window.height());
        CHECK(layout.data_window.min_x == part.data_window.min_x);
        CHECK(layout.display_window.max_y == part.display_window.max_y);
      } catch (const furrow::InputError& e) {
        // A layer of channel names furrow does not map (u v, b0_h, mask) or chroma.
        CHECK(contains(e.what(), path));
      }
    }
  }
  CHECK(files > 0);

  const auto sample = [&](const char* name) { return (exr / name).string(); };
  const auto have = [&](const char* name) { return fs::exists(exr / name); };
  if (have("Beachball_singlepart.0001.exr")) {
    const std::string path = sample("Beachball_singlepart.0001.exr");
    ExrLayout layout;
    const Map main = read_exr(path, "", Precision::f16, &layout);
    CHECK(main.width() == 911);
    CHECK(main.height() == 876);
    CHECK(main.channels() == 4);
    CHECK(layout.data_window.min_x == 654);
    CHECK(layout.data_window.min_y == 245);
    CHECK(layout.display_window.width() == 2048);
    CHECK(layout.display_window.height() == 1556);
    CHECK(read_exr(path, "left").channels() == 4);
    CHECK(read_exr(path, "disparityL").channels() == 2);
    CHECK_THROWS_AS(read_exr(path, "forward.left"), furrow::InputError);  // u v channels
  }
  if (have("TestImages_AllHalfValues.exr")) {
    // Each channel holds every one of the 65536 half bit patterns once.
    const Map m = read_exr(sample("TestImages_AllHalfValues.exr"), "", Precision::f16);
    REQUIRE(m.width() == 256);
    REQUIRE(m.height() == 256);
    std::set<std::uint16_t> seen;
    for (std::size_t t = 0; t < m.texel_count(); ++t) seen.insert(m.f16()[t * 3]);
    CHECK(seen.size() == 65536u);
  }
  if (have("oiio-testsuite/testsuite_iinfo_src_tiny-az.exr")) {
    ExrLayout layout;
    const Map m = read_exr(sample("oiio-testsuite/testsuite_iinfo_src_tiny-az.exr"), "",
                           Precision::f32, &layout);
    CHECK(m.width() == 4);
    CHECK(layout.data_window.min_x == 2);
    CHECK(layout.display_window.min_x == 1);
    CHECK(layout.display_window.max_x == 20);
    CHECK(m.get(3, 3, 0) == 0.25f);
    CHECK(m.get(0, 0, 1) == 0.5f);
    CHECK(m.get(2, 1, 2) == 0.75f);
  }
  if (have("oiio-testsuite/testsuite_maketx_ref_bumpslope.exr")) {
    const std::string path = sample("oiio-testsuite/testsuite_maketx_ref_bumpslope.exr");
    const std::string msg = message_of<furrow::InputError>([&] { read_exr(path); });
    CHECK(contains(msg, "b0_h"));
  }
  if (have("Chromaticities_Rec709_YC.exr")) {
    const std::string msg =
        message_of<furrow::InputError>([&] { read_exr(sample("Chromaticities_Rec709_YC.exr")); });
    CHECK(contains(msg, "RY"));
  }
  if (have("MultiResolution_ColorCodedLevels.exr")) {
    const Map m = read_exr(sample("MultiResolution_ColorCodedLevels.exr"));
    CHECK(m.width() == 512);
    CHECK(m.channels() == 4);
  }
  if (have("TestImages_WideFloatRange.exr")) {
    const Map m = read_exr(sample("TestImages_WideFloatRange.exr"));
    CHECK(m.width() == 500);
    CHECK(m.channels() == 1);  // a single channel G read as the main layer
  }
  if (have("blender-data/check_normal_plus_y.exr")) {
    const Map m = read_exr(sample("blender-data/check_normal_plus_y.exr"));
    CHECK(m.width() == 512);
    CHECK(m.channels() == 3);
  }
}
