// Files that declare more than they hold, or more than the input limits allow, are refused
// before memory is reserved for them, with the file, the field and the limit named
// (map/input_limits.hpp); sizes that would wrap are caught before they wrap.
#include <doctest/doctest.h>
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>

#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/input_limits.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "mesh_fixtures.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void put_be32(std::string& s, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + std::size_t(i)] = char((v >> (24 - 8 * i)) & 255);
}

// A valid PNG whose IHDR says width x height (its CRC made right, so libpng takes the header).
std::string png_declaring(const test::ScratchDir& dir, std::uint32_t width, std::uint32_t height) {
  map::write_png(dir.file("small.png"), map::Map(4, 4, 1), 8);
  std::string png = read_bytes(dir.file("small.png"));
  put_be32(png, 16, width);
  put_be32(png, 20, height);
  const auto crc = crc32(0, reinterpret_cast<const Bytef*>(png.data() + 12), 17);  // "IHDR" + 13
  put_be32(png, 29, std::uint32_t(crc));
  return png;
}

// An EXR header of our own making: the attributes given, then the header's end.
struct ExrBytes {
  std::string s = std::string("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
  void attribute(const std::string& name, const std::string& type, const std::string& value,
                 std::uint32_t declared) {
    s += name + '\0' + type + '\0';
    s.append(reinterpret_cast<const char*>(&declared), 4);
    s += value;
  }
  void attribute(const std::string& name, const std::string& type, const std::string& value) {
    attribute(name, type, value, std::uint32_t(value.size()));
  }
  static std::string ints(std::initializer_list<std::int32_t> v) {
    std::string out;
    for (std::int32_t x : v) out.append(reinterpret_cast<const char*>(&x), 4);
    return out;
  }
  void window(std::int32_t max_x, std::int32_t max_y) {
    attribute("channels", "chlist", std::string("R\0", 2) + ints({1, 0, 1, 1}) + '\0');
    attribute("compression", "compression", std::string(1, '\0'));
    attribute("dataWindow", "box2i", ints({0, 0, max_x, max_y}));
    attribute("displayWindow", "box2i", ints({0, 0, max_x, max_y}));
  }
};

// Limits lowered for one test, restored after it.
struct LimitsFor {
  map::InputLimits saved = map::input_limits();
  explicit LimitsFor(const std::string& text) {
    map::set_input_limits(map::parse_input_limits(text, saved));
  }
  ~LimitsFor() { map::set_input_limits(saved); }
};

}  // namespace

TEST_CASE("--limits: named limits parsed from the defaults, bad entries refused with the names") {
  const map::InputLimits d;
  const map::InputLimits l = map::parse_input_limits("texels=1e6,frames=500", d);
  CHECK(l.texels == 1000000);
  CHECK(l.frames == 500);
  CHECK(l.image_side == d.image_side);
  CHECK(map::to_string(d).find("texels=268435456") != std::string::npos);
  for (const char* bad : {"pixels=5", "texels", "texels=0", "texels=-1", "texels=1.5", "frames=nan",
                          "frames=1e30", "texels=5x"}) {
    CAPTURE(bad);
    CHECK_THROWS_AS(map::parse_input_limits(bad, d), UsageError);
  }
  try {
    map::parse_input_limits("pixels=5", d);
  } catch (const UsageError& e) {
    CHECK(std::string(e.what()) ==
          "--limits 'pixels=5': expected NAME=VALUE with NAME one of texels, image_side, "
          "mesh_elements, attribute_bytes, frames");
  }
}

TEST_CASE("a PNG declaring 20000^2 is refused by the texel limit, a truncated one by its length") {
  test::ScratchDir dir;
  write_bytes(dir.file("huge.png"), png_declaring(dir, 20000, 20000));
  CHECK(error_of([&] { map::read_image(dir.file("huge.png")); }) ==
        "map::read_image(): '" + dir.file("huge.png") +
            "': width x height is 400000000, above the limit of 268435456 (raise it with "
            "--limits texels=N if the file is right)");
  // Within the limits, but 10^8 grey bytes cannot come out of a 70-byte file.
  write_bytes(dir.file("big.png"), png_declaring(dir, 10000, 10000));
  const std::string e = error_of([&] { map::read_image(dir.file("big.png")); });
  CHECK(e.find("'" + dir.file("big.png") + "' declares 10000 x 10000 texels") != std::string::npos);
  CHECK(e.find("at deflate's largest ratio of 1032") != std::string::npos);
  // The same file passes the size checks under a raised limit only to fail as truncated.
  LimitsFor raised("image_side=100000,texels=1e10");
  write_bytes(dir.file("wide.png"), png_declaring(dir, 70000, 1));
  CHECK(error_of([&] { map::read_image(dir.file("wide.png")); }).find("cannot read") !=
        std::string::npos);
}

TEST_CASE("an EXR attribute declaring 2 GB is refused before OpenEXR reserves it") {
  test::ScratchDir dir;
  ExrBytes exr;
  exr.window(7, 7);
  exr.attribute("comments", "string", "tiny", 0x7fffffffu);
  write_bytes(dir.file("attr.exr"), exr.s);
  CHECK(error_of([&] { map::read_exr(dir.file("attr.exr")); }) ==
        "map::read_exr(): '" + dir.file("attr.exr") +
            "' declares its attribute 'comments' of 2147483647 bytes, more than the 4 bytes "
            "left in the file");
  // A real attribute above a lowered limit.
  map::ExrWriteOptions o;
  o.attributes["furrow.note"] = std::string(200, 'n');
  map::write_exr(dir.file("note.exr"), map::Map(4, 4, 3), o);
  LimitsFor low("attribute_bytes=100");
  const std::string e = error_of([&] { map::read_exr(dir.file("note.exr")); });
  CAPTURE(e);
  CHECK(e.find("the size of attribute 'furrow.note' is 200, above the limit of 100 (raise it with "
               "--limits attribute_bytes=N") != std::string::npos);
}

TEST_CASE("an EXR data window beyond the image limits, or beyond what the file holds, is refused") {
  test::ScratchDir dir;
  ExrBytes wide;
  wide.window(99999, 0);
  write_bytes(dir.file("wide.exr"), wide.s + '\0');
  CHECK(error_of([&] { map::read_exr(dir.file("wide.exr")); }) ==
        "map::read_exr(): '" + dir.file("wide.exr") +
            "': data window width is 100000, above the limit of 65536 (raise it with --limits "
            "image_side=N if the file is right)");
  ExrBytes tall;
  tall.window(9999, 9999);
  write_bytes(dir.file("tall.exr"), tall.s + '\0' + std::string(64, '\0'));
  const std::string e = error_of([&] { map::inspect_map(dir.file("tall.exr")); });
  CAPTURE(e);
  CHECK(e.find("declares 10000 chunks (10000 x 10000 texels), more than its") != std::string::npos);
  // Tiles of no height (a division by zero in `furrow info`, found by tests/fuzz fuzz_exr).
  ExrBytes flat;
  flat.s[5] = 0x02;  // the version field's single-part tiled flag (0x200)
  flat.window(7, 7);
  flat.attribute("tiles", "tiledesc", std::string("\x08\0\0\0\0\0\0\0\0", 9));
  write_bytes(dir.file("flat.exr"), flat.s + '\0' + std::string(64, '\0'));
  CHECK(error_of([&] {
          map::inspect_map(dir.file("flat.exr"));
        }).find("has tiles of 8 x 0 texels") != std::string::npos);
  // Every test EXR furrow writes passes: the checks refuse no real file.
  map::ExrWriteOptions tiled;
  tiled.tiled = true;
  tiled.tile_width = tiled.tile_height = 8;
  tiled.compression = map::ExrCompression::piz;
  map::write_exr(dir.file("ok.exr"), map::Map(40, 24, 4), tiled);
  CHECK(map::read_exr(dir.file("ok.exr")).width() == 40);
}

TEST_CASE("glTF accessors whose offsets and counts would wrap are refused, not read past") {
  test::ScratchDir dir;
  // The position accessor replaced: a count whose byte length wraps 64 bits to a small number.
  for (
      const char* accessor :
      {R"({"bufferView":0,"componentType":5126,"count":1537228672809129302,"type":"VEC3"})",
       R"({"bufferView":0,"byteOffset":18446744073709551600,"componentType":5126,"count":3,"type":"VEC3"})",
       R"({"bufferView":0,"componentType":5126,"count":4,"type":"VEC3"})"}) {
    CAPTURE(accessor);
    std::string glb = test::tiny_glb();
    const std::string from =
        R"({"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]})";
    const auto at = glb.find(from);
    REQUIRE(at != std::string::npos);
    std::string replaced = accessor;
    replaced.resize(from.size(), ' ');  // the JSON chunk keeps its length
    if (std::string(accessor).size() > from.size()) continue;
    glb.replace(at, from.size(), replaced);
    write_bytes(dir.file("wrap.glb"), glb);
    const std::string e = error_of([&] { mesh::read_mesh(dir.file("wrap.glb")); });
    CHECK(e.find("wrap.glb': POSITION accessor 0 has ") != std::string::npos);
    CHECK(e.find("expected them inside it") != std::string::npos);
  }
}

TEST_CASE("OBJ face indices too big for an int are refused, naming the line") {
  test::ScratchDir dir;
  write_bytes(dir.file("big.obj"),
              "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 100000000000000000000\n");
  CHECK(error_of([&] { mesh::read_mesh(dir.file("big.obj")); }) ==
        "mesh::read_obj(): '" + dir.file("big.obj") +
            "' line 5: face index \"100000000000000000000\" in \"100000000000000000000\", "
            "expected a whole number from -2147483647 to 2147483647 other than 0");
  write_bytes(dir.file("ok.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 -1//1\n");
  CHECK(mesh::read_mesh(dir.file("ok.obj")).triangles.size() == 1);
}

TEST_CASE("frames: a range, a keyframe span or a resampling above the frame limit is refused") {
  test::ScratchDir dir;
  CHECK(error_of([] { pipeline::parse_frame_range("1-1000000000", "--frames"); }) ==
        "--frames: frame range \"1-1000000000\" selects more than 4194304 frames, the input "
        "limit (raise it with --limits frames=N); expected e.g. 1-100, 1-100x2 or 1,5,9-12");
  CHECK(pipeline::parse_frame_range("1-1000000000x1000", "--frames").size() == 1000000);
  write_bytes(dir.file("k.json"), R"({"keyframes": [{"frame": 1, "weights": {"smile": 0}},
      {"frame": 1000000000, "weights": {"smile": 1}}]})");
  CHECK(error_of([&] { pipeline::read_keyframes(dir.file("k.json"), {"smile"}); }) ==
        "pipeline::read_keyframes(): '" + dir.file("k.json") +
            "': the span from the first keyframe to the last is 1000000000, above the limit of "
            "4194304 (raise it with --limits frames=N if the file is right)");
  write_bytes(dir.file("far.json"), R"({"keyframes": [{"frame": 3000000000, "weights": {}}]})");
  CHECK(error_of([&] {
          pipeline::read_keyframes(dir.file("far.json"), {"smile"});
        }).find("is frame 3000000000, expected a frame number from") != std::string::npos);
  pipeline::Sequence s;
  s.names = {"smile"};
  s.frames = {1, 100};
  s.weights = {{0.f}, {1.f}};
  CHECK(error_of([&] { pipeline::resample(s, 1e9); }).find("more than the input limit") !=
        std::string::npos);
}

TEST_CASE("weights: a CSV cell, a keyframe or a name map scale beyond +-100 is refused") {
  test::ScratchDir dir;
  write_bytes(dir.file("w.csv"), "smile\n0.5\n1e30\n");
  CHECK(error_of([&] { pipeline::read_weight_curves(dir.file("w.csv"), {"smile"}); }) ==
        "pipeline::read_weight_curves(): '" + dir.file("w.csv") +
            "' line 3 gives 'smile' the weight 1e+30 (its "
            "columns times their name map scales), expected a number from -100 to 100");
  write_bytes(dir.file("k.json"), R"({"keyframes": [{"frame": 1, "weights": {"smile": -250}}]})");
  CHECK(error_of([&] {
          pipeline::read_keyframes(dir.file("k.json"), {"smile"});
        }).find("gives 'smile' the weight -250, expected a number from -100 to 100") !=
        std::string::npos);
  write_bytes(dir.file("ok.csv"), "smile\n2.5\n-1\n");
  CHECK(pipeline::read_weight_curves(dir.file("ok.csv"), {"smile"}).size() == 2);
}
