#include <doctest/doctest.h>

#include <png.h>
#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "file_checks.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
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

// Values on the grid k / top, so that a round trip through `top`-level samples is exact.
Map quantized(int w, int h, int c, unsigned top, unsigned seed) {
  Map m(w, h, c);
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, float(rng() % (top + 1)) / float(top));
  return m;
}

// A PNG written by libpng's classic API, independent of furrow's writer.
void write_png_raw(const std::string& path, int w, int h, int depth, int color_type,
                   const std::vector<std::vector<unsigned char>>& rows, bool interlaced = false,
                   const png_color* palette = nullptr, int palette_size = 0,
                   const unsigned char* trans = nullptr, int trans_count = 0,
                   const png_color_16* trans_color = nullptr) {
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  REQUIRE(fp != nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, fp);
  png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), depth, color_type,
               interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (palette != nullptr) png_set_PLTE(png, info, palette, palette_size);
  if (trans != nullptr || trans_color != nullptr) {
    png_set_tRNS(png, info, trans, trans_count, trans_color);
  }
  png_write_info(png, info);
  std::vector<png_bytep> pointers;
  for (const auto& r : rows) pointers.push_back(const_cast<png_bytep>(r.data()));
  png_write_image(png, pointers.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(fp);
}

}  // namespace

TEST_CASE("the file format is told by magic bytes, not by the name") {
  ScratchDir dir;
  write_exr(dir.file("really_exr.png"), Map(2, 2, 1));
  write_png(dir.file("really_png.jpg"), Map(2, 2, 1));
  write_bytes(dir.file("really_jpeg.exr"), std::string("\xff\xd8\xff\xe0", 4) + "rest");
  CHECK(detect_format(dir.file("really_exr.png")) == FileFormat::exr);
  CHECK(detect_format(dir.file("really_png.jpg")) == FileFormat::png);
  CHECK(detect_format(dir.file("really_jpeg.exr")) == FileFormat::jpeg);
}

TEST_CASE("unknown, empty and missing files give InputError naming the file") {
  ScratchDir dir;
  write_bytes(dir.file("text.png"), "GIF89a, not a format furrow reads");
  write_bytes(dir.file("empty.png"), "");
  write_bytes(dir.file("short.png"), "\x89P");
  for (const char* name : {"text.png", "empty.png", "short.png", "missing.png"}) {
    CAPTURE(name);
    const std::string path = dir.file(name);
    const std::string msg = message_of<furrow::InputError>([&] { detect_format(path); });
    CHECK(contains(msg, path));
    CHECK(contains(msg, "map::detect_format()"));
    CHECK_THROWS_AS(read_image(path), furrow::InputError);
  }
  CHECK(contains(message_of<furrow::InputError>([&] { read_image(dir.file("empty.png")); }),
                 "empty"));
}

TEST_CASE("8-bit PNGs of 1 to 4 channels round trip exactly on the k / 255 grid") {
  ScratchDir dir;
  for (int c = 1; c <= 4; ++c) {
    CAPTURE(c);
    const Map m = quantized(17, 9, c, 255, unsigned(c));
    write_png(dir.file("p8.png"), m, 8);
    const Map back = read_image(dir.file("p8.png"));
    REQUIRE(back.width() == 17);
    REQUIRE(back.height() == 9);
    REQUIRE(back.channels() == c);
    for (std::size_t i = 0; i < m.value_count(); ++i) REQUIRE(back.get(i) == m.get(i));
  }
}

TEST_CASE("16-bit PNGs of 1 to 4 channels round trip exactly on the k / 65535 grid") {
  ScratchDir dir;
  for (int c = 1; c <= 4; ++c) {
    CAPTURE(c);
    const Map m = quantized(130, 67, c, 65535, unsigned(10 + c));
    write_png(dir.file("p16.png"), m, 16);
    const Map back = read_image(dir.file("p16.png"));
    REQUIRE(back.channels() == c);
    for (std::size_t i = 0; i < m.value_count(); ++i) REQUIRE(back.get(i) == m.get(i));
  }
}

TEST_CASE("16-bit PNG samples are stored big-endian, as other readers expect") {
  ScratchDir dir;
  Map m(3, 1, 1);
  m.set(0, 0, 0, float(0x1234) / 65535.0f);
  m.set(1, 0, 0, float(0xff01) / 65535.0f);
  m.set(2, 0, 0, float(0x00fe) / 65535.0f);
  write_png(dir.file("be.png"), m, 16);
  // libpng's own reader, no transformations: the bytes as they are in the file.
  std::FILE* fp = std::fopen(dir.file("be.png").c_str(), "rb");
  REQUIRE(fp != nullptr);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, fp);
  png_read_info(png, info);
  CHECK(png_get_bit_depth(png, info) == 16);
  CHECK(png_get_color_type(png, info) == PNG_COLOR_TYPE_GRAY);
  std::vector<unsigned char> row(png_get_rowbytes(png, info));
  png_read_row(png, row.data(), nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(fp);
  REQUIRE(row.size() == 6u);
  CHECK(row[0] == 0x12);
  CHECK(row[1] == 0x34);
  CHECK(row[2] == 0xff);
  CHECK(row[3] == 0x01);
  CHECK(row[4] == 0x00);
  CHECK(row[5] == 0xfe);

  // And the other way: a 16-bit grey + alpha file from libpng reads in the right order.
  write_png_raw(dir.file("ga16.png"), 1, 1, 16, PNG_COLOR_TYPE_GRAY_ALPHA,
                {{0xab, 0xcd, 0x01, 0x02}});
  const Map ga = read_image(dir.file("ga16.png"));
  REQUIRE(ga.channels() == 2);
  CHECK(ga.get(0, 0, 0) == float(0xabcd) / 65535.0f);
  CHECK(ga.get(0, 0, 1) == float(0x0102) / 65535.0f);
}

TEST_CASE("write_png clamps to [0, 1], writes NaN as 0 and rounds to the nearest level") {
  ScratchDir dir;
  Map m(5, 1, 1);
  const float values[] = {-0.5f, 1.5f, std::nanf(""), 0.5f / 255.0f + 1e-4f, 0.4f / 255.0f};
  for (int x = 0; x < 5; ++x) m.set(x, 0, 0, values[x]);
  write_png(dir.file("c.png"), m, 8);
  const Map back = read_image(dir.file("c.png"));
  CHECK(back.get(0, 0, 0) == 0.0f);
  CHECK(back.get(1, 0, 0) == 1.0f);
  CHECK(back.get(2, 0, 0) == 0.0f);
  CHECK(back.get(3, 0, 0) == 1.0f / 255.0f);
  CHECK(back.get(4, 0, 0) == 0.0f);
}

TEST_CASE("normal encoding round trips unit normals within 1/255 and leaves alpha alone") {
  ScratchDir dir;
  Map n(31, 17, 4);
  std::mt19937 rng(5);
  std::normal_distribution<float> g;
  for (int y = 0; y < n.height(); ++y) {
    for (int x = 0; x < n.width(); ++x) {
      float v[3] = {g(rng), g(rng), std::fabs(g(rng)) + 0.1f};
      const float len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      for (int c = 0; c < 3; ++c) n.set(x, y, c, v[c] / len);
      n.set(x, y, 3, float(x % 2));
    }
  }
  for (int depth : {8, 16}) {
    CAPTURE(depth);
    write_png(dir.file("n.png"), n, depth, Encoding::normal);
    const Map back = read_image(dir.file("n.png"), Encoding::normal);
    const Map stored = read_image(dir.file("n.png"));
    const float tolerance = (depth == 8 ? 1.0f / 255.0f : 1.0f / 65535.0f) + 1e-6f;
    for (int y = 0; y < n.height(); ++y) {
      for (int x = 0; x < n.width(); ++x) {
        for (int c = 0; c < 3; ++c) {
          REQUIRE(std::fabs(back.get(x, y, c) - n.get(x, y, c)) <= tolerance);
          REQUIRE(stored.get(x, y, c) == doctest::Approx((back.get(x, y, c) + 1.0f) / 2.0f));
        }
        REQUIRE(back.get(x, y, 3) == n.get(x, y, 3));
      }
    }
  }
}

TEST_CASE("normal encoding needs RGB: grey maps and files are refused with InputError") {
  ScratchDir dir;
  CHECK_THROWS_AS(write_png(dir.file("g.png"), Map(4, 4, 2), 8, Encoding::normal),
                  furrow::InputError);
  write_png(dir.file("g.png"), Map(4, 4, 1), 8);
  const std::string msg =
      message_of<furrow::InputError>([&] { read_image(dir.file("g.png"), Encoding::normal); });
  CHECK(contains(msg, dir.file("g.png")));
  CHECK(contains(msg, "RGB"));
}

TEST_CASE("EXR files read through read_image give their main layer as it is stored") {
  ScratchDir dir;
  Map m(6, 5, 3);
  for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, -0.75f + 0.01f * float(i));
  write_exr(dir.file("n.exr"), m);
  const Map plain = read_image(dir.file("n.exr"));
  const Map normal = read_image(dir.file("n.exr"), Encoding::normal);
  for (std::size_t i = 0; i < m.value_count(); ++i) {
    REQUIRE(plain.get(i) == m.get(i));
    REQUIRE(normal.get(i) == m.get(i));
  }
}

TEST_CASE("palette, low-bit grey, tRNS and interlaced PNGs are expanded to plain samples") {
  ScratchDir dir;
  const png_color palette[3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 51}};
  const unsigned char alpha[3] = {255, 0, 102};
  write_png_raw(dir.file("pal.png"), 3, 1, 8, PNG_COLOR_TYPE_PALETTE, {{0, 1, 2}}, false, palette,
                3, alpha, 3);
  const Map pal = read_image(dir.file("pal.png"));
  REQUIRE(pal.channels() == 4);
  CHECK(pal.get(0, 0, 0) == 1.0f);
  CHECK(pal.get(0, 0, 3) == 1.0f);
  CHECK(pal.get(1, 0, 1) == 1.0f);
  CHECK(pal.get(1, 0, 3) == 0.0f);
  CHECK(pal.get(2, 0, 2) == 0.2f);
  CHECK(pal.get(2, 0, 3) == 0.4f);

  // 2-bit grey: 4 texels 0, 1, 2, 3 packed in one byte, most significant first.
  write_png_raw(dir.file("g2.png"), 4, 1, 2, PNG_COLOR_TYPE_GRAY, {{0x1b}});
  const Map g2 = read_image(dir.file("g2.png"));
  REQUIRE(g2.channels() == 1);
  for (int x = 0; x < 4; ++x) CHECK(g2.get(x, 0, 0) == doctest::Approx(float(x) / 3.0f));

  png_color_16 transparent{};
  transparent.gray = 7;
  write_png_raw(dir.file("gt.png"), 2, 1, 8, PNG_COLOR_TYPE_GRAY, {{7, 9}}, false, nullptr, 0,
                nullptr, 0, &transparent);
  const Map gt = read_image(dir.file("gt.png"));
  REQUIRE(gt.channels() == 2);
  CHECK(gt.get(0, 0, 1) == 0.0f);
  CHECK(gt.get(1, 0, 1) == 1.0f);
  CHECK(gt.get(1, 0, 0) == 9.0f / 255.0f);

  std::vector<std::vector<unsigned char>> rows(9, std::vector<unsigned char>(11 * 3));
  for (int y = 0; y < 9; ++y) {
    for (int x = 0; x < 33; ++x) rows[std::size_t(y)][std::size_t(x)] = (unsigned char)(y * 33 + x);
  }
  write_png_raw(dir.file("i.png"), 11, 9, 8, PNG_COLOR_TYPE_RGB, rows, true);
  const Map inter = read_image(dir.file("i.png"));
  REQUIRE(inter.width() == 11);
  REQUIRE(inter.channels() == 3);
  for (int y = 0; y < 9; ++y) {
    for (int x = 0; x < 11; ++x) {
      REQUIRE(inter.get(x, y, 2) == float((y * 33 + x * 3 + 2) % 256) / 255.0f);
    }
  }
}

TEST_CASE("write_png refuses bit depths other than 8 and 16, and empty maps") {
  ScratchDir dir;
  const std::string msg =
      message_of<furrow::UsageError>([&] { write_png(dir.file("x.png"), Map(2, 2, 1), 12); });
  CHECK(contains(msg, "12"));
  CHECK(contains(msg, dir.file("x.png")));
  CHECK_THROWS_AS(write_png(dir.file("x.png"), Map()), furrow::InputError);
  CHECK(entries(dir.path()) == 0u);
}

TEST_CASE("truncated and corrupt PNG files give InputError naming the file") {
  ScratchDir dir;
  write_png(dir.file("whole.png"), quantized(64, 64, 3, 255, 3), 8);
  const std::string bytes = read_bytes(dir.file("whole.png"));
  for (std::size_t keep : {bytes.size() / 2, bytes.size() - 4, std::size_t(30), std::size_t(8)}) {
    CAPTURE(keep);
    const std::string path = dir.file("cut.png");
    write_bytes(path, bytes.substr(0, keep));
    const std::string msg = message_of<furrow::InputError>([&] { read_image(path); });
    CHECK(contains(msg, path));
  }
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = char(flipped[bytes.size() / 2] ^ 0x40);  // inside IDAT: bad CRC
  write_bytes(dir.file("flipped.png"), flipped);
  CHECK(contains(message_of<furrow::InputError>([&] { read_image(dir.file("flipped.png")); }),
                 dir.file("flipped.png")));
  std::mt19937 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    std::string garbage = bytes.substr(0, 8);
    for (int i = 0; i < 500; ++i) garbage += char(rng());
    write_bytes(dir.file("garbage.png"), garbage);
    CHECK_THROWS_AS(read_image(dir.file("garbage.png")), furrow::InputError);
  }
}

TEST_CASE("a failed PNG write leaves no file and keeps the file it would have replaced") {
  ScratchDir dir;
  const std::string path = dir.file("out.png");
  const Map noise = quantized(256, 256, 4, 65535, 8);
  {
    FileSizeLimit limit(16 * 1024);
    const std::string msg = message_of<furrow::OutputError>([&] { write_png(path, noise, 16); });
    CHECK(contains(msg, path));
  }
  CHECK(entries(dir.path()) == 0u);

  const Map old_map = quantized(8, 8, 3, 255, 9);
  write_png(path, old_map);
  {
    FileSizeLimit limit(16 * 1024);
    CHECK_THROWS_AS(write_png(path, noise, 16), furrow::OutputError);
  }
  const Map back = read_image(path);
  REQUIRE(back.width() == 8);
  for (std::size_t i = 0; i < old_map.value_count(); ++i) REQUIRE(back.get(i) == old_map.get(i));
  CHECK(entries(dir.path()) == 1u);
}

TEST_CASE("the shared tangent-space JPEG reads as a 1024 x 1024 RGB normal map") {
  const std::string path =
      furrow::test::shared_data_or_skip("leeperrysmith/Infinite-Level_02_Tangent_SmoothUV.jpg")
          .string();
  if (path.empty()) return;
  CHECK(detect_format(path) == FileFormat::jpeg);
  const Map stored = read_image(path);
  CHECK(stored.width() == 1024);
  CHECK(stored.height() == 1024);
  REQUIRE(stored.channels() == 3);
  const Map n = read_image(path, Encoding::normal);
  double mean_z = 0.0;
  float lowest = 1.0f, highest = 0.0f, worst_decode = 0.0f;
  for (std::size_t i = 0; i < n.value_count(); ++i) {
    lowest = std::min(lowest, stored.get(i));
    highest = std::max(highest, stored.get(i));
    worst_decode = std::max(worst_decode, std::fabs(n.get(i) - (2.0f * stored.get(i) - 1.0f)));
    if (i % 3 == 2) mean_z += n.get(i);
  }
  CHECK(lowest >= 0.0f);
  CHECK(highest <= 1.0f);
  CHECK(worst_decode < 1e-6f);
  // Tangent-space normals point mostly out of the surface.
  CHECK(mean_z / double(n.texel_count()) > 0.5);
}

TEST_CASE("truncated and corrupt JPEG files give InputError naming the file") {
  ScratchDir dir;
  const std::string garbage = dir.file("garbage.jpg");
  std::string bytes = std::string("\xff\xd8\xff\xe0", 4);
  std::mt19937 rng(6);
  for (int i = 0; i < 2000; ++i) bytes += char(rng());
  write_bytes(garbage, bytes);
  CHECK(contains(message_of<furrow::InputError>([&] { read_image(garbage); }), garbage));
  write_bytes(dir.file("magic.jpg"), std::string("\xff\xd8\xff", 3));
  CHECK_THROWS_AS(read_image(dir.file("magic.jpg")), furrow::InputError);

  // The rest truncates a real JPEG.
  const std::string shared =
      furrow::test::shared_data_or_skip("leeperrysmith/Infinite-Level_02_Tangent_SmoothUV.jpg")
          .string();
  if (shared.empty()) return;
  const std::string whole = read_bytes(shared);
  for (std::size_t keep : {whole.size() / 2, std::size_t(600), std::size_t(100)}) {
    CAPTURE(keep);
    const std::string path = dir.file("cut.jpg");
    write_bytes(path, whole.substr(0, keep));
    const std::string msg = message_of<furrow::InputError>([&] { read_image(path); });
    CHECK(contains(msg, path));
  }
}
