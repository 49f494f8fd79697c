#include <doctest/doctest.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineOutputPart.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfTiledOutputFile.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>

#include "file_checks.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/map_info.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace furrow::map;
using furrow::test::ScratchDir;

using furrow::test::contains;
using furrow::test::message_of;
using furrow::test::read_bytes;
using furrow::test::write_bytes;

namespace {

const ChannelInfo& channel(const PartInfo& part, const std::string& name) {
  for (const ChannelInfo& c : part.channels) {
    if (c.name == name) return c;
  }
  FAIL("no channel " << name);
  return part.channels.front();
}

}  // namespace

TEST_CASE("inspect_map reports an EXR's windows, channels, compression, tiling and attributes") {
  ScratchDir dir;
  const std::string path = dir.file("info.exr");
  Map main(17, 9, 3), s1(17, 9, 4);
  for (std::size_t i = 0; i < main.value_count(); ++i) main.set(i, float(i % 7) - 2.0f);
  for (std::size_t i = 0; i < s1.value_count(); ++i) s1.set(i, 0.25f * float(i % 4));
  ExrWriteOptions options;
  options.precision = Precision::f16;
  options.compression = ExrCompression::piz;
  options.tiled = true;
  options.tile_width = 8;
  options.tile_height = 4;
  options.has_windows = true;
  options.data_window = Box2i{10, -2, 26, 6};
  options.display_window = Box2i{0, 0, 63, 31};
  options.attributes = {{"furrow:version", "0.1.0"}, {"furrow:precision", "half"}};
  write_exr(path, {{"", main}, {"s1", s1}}, options);

  const MapInfo info = inspect_map(path);
  CHECK(info.path == path);
  CHECK(info.format == "exr");
  CHECK(info.bit_depth == 0);
  REQUIRE(info.parts.size() == 1u);
  const PartInfo& part = info.parts[0];
  CHECK(part.name.empty());
  CHECK(part.type == "tiledimage");
  CHECK(part.supported);
  CHECK(part.data_window.min_x == 10);
  CHECK(part.data_window.min_y == -2);
  CHECK(part.data_window.width() == 17);
  CHECK(part.data_window.height() == 9);
  CHECK(part.display_window.width() == 64);
  CHECK(part.display_window.height() == 32);
  CHECK(part.compression == "piz");
  CHECK(part.tiled);
  CHECK(part.tile_width == 8);
  CHECK(part.tile_height == 4);
  CHECK(part.tile_levels == "one level");
  CHECK(part.line_order == "increasing y");
  CHECK(part.attributes == options.attributes);
  REQUIRE(part.channels.size() == 7u);
  for (const ChannelInfo& c : part.channels) {
    CHECK(c.type == "half");
    CHECK(c.x_sampling == 1);
  }
  CHECK(channel(part, "R").min == -2.0);
  CHECK(channel(part, "R").max == 4.0);
  CHECK(channel(part, "s1.x").max == 0.0);
  CHECK(channel(part, "s1.w").min == 0.75);
  CHECK(channel(part, "s1.w").max == 0.75);
}

TEST_CASE("value ranges count NaN and infinities apart from the finite range") {
  ScratchDir dir;
  const std::string path = dir.file("nan.exr");
  Map m(5, 3, 1);
  for (std::size_t i = 0; i < m.value_count(); ++i) m.set(i, 0.5f * float(i));
  m.set(1, 0, 0, std::numeric_limits<float>::quiet_NaN());
  m.set(2, 0, 0, std::numeric_limits<float>::infinity());
  m.set(3, 0, 0, -std::numeric_limits<float>::infinity());
  m.set(4, 2, 0, std::numeric_limits<float>::quiet_NaN());
  m.set(0, 0, 0, -3.0f);
  write_exr(path, m);
  const ChannelInfo y = inspect_map(path).parts.at(0).channels.at(0);
  CHECK(y.name == "Y");
  CHECK(y.type == "float");
  CHECK(y.nan_count == 2);
  CHECK(y.inf_count == 2);
  CHECK(y.min == -3.0);
  CHECK(y.max == 6.5);  // texel 13; texel 14 is NaN
}

TEST_CASE("value ranges cover level 0 only of a mipmapped file") {
  ScratchDir dir;
  const std::string path = dir.file("mip.exr");
  {
    Imf::Header header(37, 21);
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    header.setTileDescription(Imf::TileDescription(16, 8, Imf::MIPMAP_LEVELS));
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::TiledOutputFile out(path.c_str(), header);
    for (int level = 0; level < out.numLevels(); ++level) {
      const int lw = out.levelWidth(level), lh = out.levelHeight(level);
      std::vector<float> pixels(std::size_t(lw * lh), level == 0 ? 1.0f : 100.0f);
      pixels[0] = level == 0 ? -1.0f : -100.0f;
      Imf::FrameBuffer fb;
      fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(pixels.data()), sizeof(float),
                                sizeof(float) * std::size_t(lw)));
      out.setFrameBuffer(fb);
      out.writeTiles(0, out.numXTiles(level) - 1, 0, out.numYTiles(level) - 1, level);
    }
  }
  const PartInfo part = inspect_map(path).parts.at(0);
  CHECK(part.tile_levels == "mipmap");
  CHECK(part.channels.at(0).min == -1.0);
  CHECK(part.channels.at(0).max == 1.0);
  // Cut inside its lower levels (level 0 whole): incomplete, not described as whole.
  const std::string bytes = read_bytes(path);
  const std::string cut = dir.file("mip_cut.exr");
  write_bytes(cut, bytes.substr(0, bytes.size() - 20));
  CHECK(contains(message_of<furrow::InputError>([&] { inspect_map(cut); }), cut));
}

TEST_CASE("subsampled channels are listed with their sampling and ranged") {
  ScratchDir dir;
  const std::string path = dir.file("sub.exr");
  const int w = 8, h = 6;
  std::vector<float> full(std::size_t(w * h), 0.5f), sub(std::size_t(w * h / 4));
  for (std::size_t i = 0; i < sub.size(); ++i) sub[i] = float(i);
  {
    Imf::Header header(w, h);
    header.channels().insert("Y", Imf::Channel(Imf::FLOAT));
    header.channels().insert("RY", Imf::Channel(Imf::FLOAT, 2, 2));
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(full.data()), sizeof(float),
                              sizeof(float) * w));
    fb.insert("RY", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(sub.data()), sizeof(float),
                               sizeof(float) * (w / 2), 2, 2));
    Imf::OutputFile out(path.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }
  const PartInfo part = inspect_map(path).parts.at(0);
  const ChannelInfo& ry = channel(part, "RY");
  CHECK(ry.x_sampling == 2);
  CHECK(ry.y_sampling == 2);
  CHECK(ry.min == 0.0);
  CHECK(ry.max == 11.0);
  CHECK(channel(part, "Y").max == 0.5);
  CHECK(contains(format_map_info(inspect_map(path)), "sampling 2 x 2"));
}

TEST_CASE("every part of a multi-part file is listed - deep parts are marked unsupported") {
  ScratchDir dir;
  const std::string path = dir.file("parts.exr");
  {
    std::vector<Imf::Header> headers(2, Imf::Header(4, 3));
    headers[0].setName("flat");
    headers[0].setType(Imf::SCANLINEIMAGE);
    headers[0].channels().insert("R", Imf::Channel(Imf::FLOAT));
    headers[1].setName("deep");
    headers[1].setType(Imf::DEEPSCANLINE);
    headers[1].compression() = Imf::ZIPS_COMPRESSION;
    headers[1].channels().insert("Z", Imf::Channel(Imf::FLOAT));
    Imf::MultiPartOutputFile file(path.c_str(), headers.data(), 2);
    std::vector<float> r(12, 7.0f);
    Imf::FrameBuffer fb;
    fb.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(r.data()), sizeof(float),
                              4 * sizeof(float)));
    Imf::OutputPart flat(file, 0);
    flat.setFrameBuffer(fb);
    flat.writePixels(3);
    std::vector<unsigned> counts(12, 2);
    std::vector<float> z(24, 1.0f);
    std::vector<float*> pointers(12);
    for (std::size_t i = 0; i < 12; ++i) pointers[i] = &z[2 * i];
    Imf::DeepFrameBuffer dfb;
    dfb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()),
                                          sizeof(unsigned), 4 * sizeof(unsigned)));
    dfb.insert("Z", Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(pointers.data()),
                                   sizeof(float*), 4 * sizeof(float*), sizeof(float)));
    Imf::DeepScanLineOutputPart deep(file, 1);
    deep.setFrameBuffer(dfb);
    deep.writePixels(3);
  }
  const MapInfo info = inspect_map(path);
  REQUIRE(info.parts.size() == 2u);
  CHECK(info.parts[0].name == "flat");
  CHECK(info.parts[0].type == "scanlineimage");
  CHECK(info.parts[0].supported);
  CHECK(info.parts[0].channels.at(0).max == 7.0);
  CHECK(info.parts[1].name == "deep");
  CHECK(info.parts[1].type == "deepscanline");
  CHECK_FALSE(info.parts[1].supported);
  CHECK(contains(info.parts[1].unsupported_why, "deep"));
  CHECK(info.parts[1].channels.at(0).name == "Z");
  const std::string text = format_map_info(info);
  CHECK(contains(text, "2 parts"));
  CHECK(contains(text, "'flat'"));
  CHECK(contains(text, "'deep'"));
  CHECK(contains(text, "unsupported"));
}

TEST_CASE("PNG files give one part of uint8 or uint16 channels with ranges in [0, 1]") {
  ScratchDir dir;
  Map rgba(6, 4, 4), ya(3, 2, 2);
  for (std::size_t i = 0; i < rgba.value_count(); ++i) rgba.set(i, float(i % 5) / 4.0f);
  for (std::size_t i = 0; i < ya.value_count(); ++i) ya.set(i, i % 2 == 0 ? 0.2f : 0.6f);
  write_png(dir.file("rgba.png"), rgba, 16);
  write_png(dir.file("ya.png"), ya, 8);

  const MapInfo a = inspect_map(dir.file("rgba.png"));
  CHECK(a.format == "png");
  CHECK(a.bit_depth == 16);
  REQUIRE(a.parts.size() == 1u);
  CHECK(a.parts[0].compression == "png");
  CHECK(a.parts[0].data_window.width() == 6);
  CHECK(a.parts[0].data_window.height() == 4);
  REQUIRE(a.parts[0].channels.size() == 4u);
  const char* names[] = {"R", "G", "B", "A"};
  for (int c = 0; c < 4; ++c) {
    CHECK(a.parts[0].channels[std::size_t(c)].name == names[c]);
    CHECK(a.parts[0].channels[std::size_t(c)].type == "uint16");
    CHECK(a.parts[0].channels[std::size_t(c)].min == 0.0);
    CHECK(a.parts[0].channels[std::size_t(c)].max == 1.0);
  }
  const MapInfo b = inspect_map(dir.file("ya.png"));
  CHECK(b.bit_depth == 8);
  REQUIRE(b.parts.at(0).channels.size() == 2u);
  CHECK(b.parts[0].channels[0].name == "Y");
  CHECK(b.parts[0].channels[1].name == "A");
  CHECK(b.parts[0].channels[0].type == "uint8");
  CHECK(b.parts[0].channels[0].max == doctest::Approx(51.0 / 255.0));
  CHECK(b.parts[0].channels[1].min == doctest::Approx(153.0 / 255.0));
  const std::string text = format_map_info(b);
  CHECK(contains(text, "png"));
  CHECK(contains(text, "3 x 2"));
}

TEST_CASE("the shared tangent-space JPEG inspects as 1024 x 1024 uint8 RGB") {
  const fs::path path =
      furrow::test::shared_data_or_skip("leeperrysmith/Infinite-Level_02_Tangent_SmoothUV.jpg");
  if (path.empty()) return;
  const MapInfo info = inspect_map(path.string());
  CHECK(info.format == "jpeg");
  CHECK(info.bit_depth == 8);
  REQUIRE(info.parts.size() == 1u);
  CHECK(info.parts[0].data_window.width() == 1024);
  CHECK(info.parts[0].data_window.height() == 1024);
  REQUIRE(info.parts[0].channels.size() == 3u);
  for (const ChannelInfo& c : info.parts[0].channels) {
    CHECK(c.type == "uint8");
    CHECK(c.min >= 0.0);
    CHECK(c.max <= 1.0);
    CHECK(c.min < c.max);
  }
  // Blue holds z, which points out of the surface: never below 0.5 by much.
  CHECK(info.parts[0].channels[2].name == "B");
  CHECK(info.parts[0].channels[2].min > 0.4);
}

TEST_CASE("format_map_info names the path, format, size, windows, channels and attributes") {
  ScratchDir dir;
  const std::string path = dir.file("report.exr");
  ExrWriteOptions options;
  options.attributes = {{"furrow:command", "furrow extract\n  --sigma 2"}};
  Map m(5, 4, 1);
  m.set(2, 2, 0, 0.75f);
  write_exr(path, {{"mask", m}}, options);
  const std::string text = format_map_info(inspect_map(path));
  CHECK(contains(text, path));
  CHECK(contains(text, "exr"));
  CHECK(contains(text, "5 x 4"));
  CHECK(contains(text, "data window: (0, 0) - (4, 3)"));
  CHECK(contains(text, "compression: zip"));
  CHECK(contains(text, "mask.x"));
  CHECK(contains(text, "float"));
  CHECK(contains(text, "max 0.75"));
  CHECK(contains(text, "furrow:command = furrow extract"));
  CHECK(contains(text, "--sigma 2"));
  CHECK(text.back() == '\n');
}

TEST_CASE("inspect_map of missing, empty, foreign, truncated or corrupt files gives InputError") {
  ScratchDir dir;
  write_bytes(dir.file("empty.exr"), "");
  write_bytes(dir.file("text.exr"), "plain text");
  write_bytes(dir.file("random.exr"),
              std::string("\x76\x2f\x31\x01\x02\x00\x00\x00", 8) + std::string(300, '\x37'));
  write_exr(dir.file("whole.exr"), Map(64, 64, 4));
  write_bytes(dir.file("cut.exr"), read_bytes(dir.file("whole.exr")).substr(0, 200));
  write_png(dir.file("whole.png"), Map(64, 64, 3));
  write_bytes(dir.file("cut.png"), read_bytes(dir.file("whole.png")).substr(0, 40));
  write_bytes(dir.file("short.png"), read_bytes(dir.file("whole.png")).substr(0, 12));
  for (const char* name :
       {"missing.exr", "empty.exr", "text.exr", "random.exr", "cut.exr", "cut.png", "short.png"}) {
    CAPTURE(name);
    const std::string path = dir.file(name);
    CHECK(contains(message_of<furrow::InputError>([&] { inspect_map(path); }), path));
  }
}

TEST_CASE("every shared sample EXR is inspected with its real sizes, channels and ranges") {
  const fs::path exr = furrow::test::shared_data_or_skip("exr");
  if (exr.empty()) return;
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(exr)) {
    if (entry.path().extension() != ".exr") continue;
    ++files;
    const std::string path = entry.path().string();
    CAPTURE(path);
    const MapInfo info = inspect_map(path);
    CHECK(info.format == "exr");
    REQUIRE_FALSE(info.parts.empty());
    for (const PartInfo& part : info.parts) {
      CHECK(part.data_window.width() > 0);
      CHECK(part.data_window.height() > 0);
      CHECK_FALSE(part.channels.empty());
      CHECK_FALSE(part.compression.empty());
      for (const ChannelInfo& c : part.channels) {
        CHECK(c.min <= c.max);
        CHECK(std::set<std::string>{"half", "float", "uint"}.count(c.type) == 1u);
      }
    }
    CHECK(contains(format_map_info(info), path));
  }
  CHECK(files > 0);

  const auto inspect = [&](const char* name, MapInfo& out) {
    if (!fs::exists(exr / name)) return false;
    out = inspect_map((exr / name).string());
    return true;
  };
  MapInfo info;
  if (inspect("Beachball_singlepart.0001.exr", info)) {
    const PartInfo& p = info.parts.at(0);
    CHECK(p.data_window.min_x == 654);
    CHECK(p.data_window.min_y == 245);
    CHECK(p.data_window.max_x == 1564);
    CHECK(p.data_window.max_y == 1120);
    CHECK(p.display_window.width() == 2048);
    CHECK(p.display_window.height() == 1556);
    CHECK(p.channels.size() == 20u);
    CHECK(p.compression == "zips");
    CHECK(channel(p, "A").max == 1.0);
  }
  if (inspect("TestImages_AllHalfValues.exr", info)) {
    // Every half bit pattern once per channel: 2046 NaNs, 2 infinities, +-65504 finite.
    for (const ChannelInfo& c : info.parts.at(0).channels) {
      CHECK(c.type == "half");
      CHECK(c.nan_count == 2046);
      CHECK(c.inf_count == 2);
      CHECK(c.min == -65504.0);
      CHECK(c.max == 65504.0);
    }
  }
  if (inspect("MultiResolution_ColorCodedLevels.exr", info)) {
    const PartInfo& p = info.parts.at(0);
    CHECK(p.type == "tiledimage");
    CHECK(p.tile_levels == "mipmap");
    CHECK(p.tile_width == 64);
    CHECK(p.data_window.width() == 512);
    CHECK(p.compression == "pxr24");
  }
  if (inspect("Chromaticities_Rec709_YC.exr", info)) {
    const PartInfo& p = info.parts.at(0);
    CHECK(channel(p, "RY").x_sampling == 2);
    CHECK(channel(p, "BY").y_sampling == 2);
    CHECK(channel(p, "Y").x_sampling == 1);
    CHECK(p.data_window.width() == 610);
    CHECK(p.data_window.height() == 406);
  }
  if (inspect("oiio-testsuite/testsuite_iinfo_src_tiny-az.exr", info)) {
    const PartInfo& p = info.parts.at(0);
    CHECK(p.data_window.min_x == 2);
    CHECK(p.data_window.width() == 4);
    CHECK(p.display_window.min_x == 1);
    CHECK(p.display_window.width() == 20);
    CHECK(channel(p, "R").min == 0.25);
    CHECK(channel(p, "G").max == 0.5);
    CHECK(channel(p, "B").min == 0.75);
    CHECK(p.attributes.count("Software") == 1u);
  }
  if (inspect("oiio-testsuite/testsuite_maketx_ref_bumpslope.exr", info)) {
    const PartInfo& p = info.parts.at(0);
    CHECK(p.channels.size() == 6u);
    CHECK(p.tile_levels == "mipmap");
    CHECK(channel(p, "b0_h").type == "float");
  }
  if (inspect("blender-data/studio.exr", info)) {
    const PartInfo& p = info.parts.at(0);
    CHECK(p.compression == "dwab");
    CHECK(p.data_window.width() == 1024);
    CHECK(p.data_window.height() == 512);
    CHECK(channel(p, "R").type == "float");
  }
}
