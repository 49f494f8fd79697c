#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "furrow/error.hpp"
#include "furrow/mesh/blend_fit.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "furrow/pipeline/sequence_input.hpp"
#include "test_support.hpp"

using namespace furrow;
using mesh::operator+;
using mesh::operator-;
using mesh::operator*;

namespace {

std::string write_file(const std::filesystem::path& dir, const std::string& name,
                       const std::string& text) {
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

template <class F>
std::string error_of(const F& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

}  // namespace

TEST_CASE("frame ranges: the farm forms, and clear errors") {
  using V = std::vector<int>;
  CHECK(pipeline::parse_frame_range("1-5", "t") == V{1, 2, 3, 4, 5});
  CHECK(pipeline::parse_frame_range("1-10x3", "t") == V{1, 4, 7, 10});
  CHECK(pipeline::parse_frame_range("1,5,9-12", "t") == V{1, 5, 9, 10, 11, 12});
  CHECK(pipeline::parse_frame_range("7", "t") == V{7});
  CHECK(pipeline::parse_frame_range("3,1,2-3", "t") == V{1, 2, 3});
  CHECK(pipeline::parse_frame_range(" 0 - 2 ", "t") == V{0, 1, 2});
  CHECK(pipeline::parse_frame_range("1-100", "t").size() == 100);
  CHECK(pipeline::parse_frame_range("1-100x2", "t").size() == 50);
  for (const char* bad : {"", "a", "5-1", "1-", "1-10x0", "1-10xq", "1,,2", "1.5", "1-2,", ",1"}) {
    const std::string e = error_of([&] { pipeline::parse_frame_range(bad, "--frames"); });
    CHECK_MESSAGE(e.find("--frames: frame range \"" + std::string(bad) + "\"") != std::string::npos,
                  e);
  }
}

TEST_CASE("keyframes: interpolated per frame, per region, with errors naming file and value") {
  const test::ScratchDir scratch;
  const auto& dir = scratch.path();
  const std::vector<std::string> names{"smile", "brows"};
  const auto path = write_file(dir, "k.json", R"({"fps": 24, "keyframes": [
      {"frame": 1, "weights": {"smile": 0}},
      {"frame": 5, "weights": {"smile": 1, "brows": 0.5}, "regions": {"brow": {"brows": 1}}},
      {"frame": 7, "weights": {"smile": 1}}]})");
  const auto s = pipeline::read_keyframes(path, names);
  REQUIRE(s.size() == 7);
  CHECK(s.fps == 24);
  CHECK(s.frames.front() == 1);
  CHECK(s.frames.back() == 7);
  CHECK(s.weights[0][0] == doctest::Approx(0));
  CHECK(s.weights[2][0] == doctest::Approx(0.5));  // frame 3, halfway
  CHECK(s.weights[4][0] == doctest::Approx(1));
  CHECK(s.weights[4][1] == doctest::Approx(0.5));
  CHECK(s.weights[5][1] == doctest::Approx(0.25));  // frame 6, brows 0.5 -> 0 (not named)
  REQUIRE(s.regions == std::vector<std::string>{"brow"});
  // The brow region: frame 1 follows the keyframe's weights (0), frame 5 has brows 1.
  CHECK(s.region_weights[2][0][1] == doctest::Approx(0.5));
  CHECK(s.region_weights[4][0][1] == doctest::Approx(1));
  CHECK(s.region_weights[4][0][0] == doctest::Approx(1));  // smile not named in the region
  CHECK(s.region_map(4).at("brow").at("brows") == doctest::Approx(1));

  const auto smooth = pipeline::read_keyframes(
      write_file(dir, "s.json",
                 R"({"interpolation": "smooth", "keyframes": [{"frame": 0, "weights": {}},
                     {"frame": 4, "weights": {"smile": 1}}]})"),
      names);
  CHECK(smooth.weights[1][0] == doctest::Approx(0.15625));  // smoothstep(0.25)
  CHECK(smooth.weights[2][0] == doctest::Approx(0.5));

  const auto expect = [&](const std::string& text, const std::string& part) {
    const auto p = write_file(dir, "bad.json", text);
    const std::string e = error_of([&] { pipeline::read_keyframes(p, names); });
    CHECK_MESSAGE(e.find(p) != std::string::npos, e);
    CHECK_MESSAGE(e.find(part) != std::string::npos, e);
  };
  expect(R"({"keyframes": []})", "no keyframes");
  expect(R"({"frames": []})", "no \"keyframes\"");
  expect(R"({"keyframes": [{"frame": 1, "weights": {"grin": 1}}]})", "'grin'");
  expect(R"({"keyframes": [{"frame": 1, "weights": {"smile": "lots"}}]})", "\"lots\"");
  expect(R"({"keyframes": [{"frame": 3}, {"frame": 2}]})", "increasing");
  expect(R"({"keyframes": [{"weights": {}}]})", "\"frame\"");
  expect(R"({"keyframes": [{"frame": 2.5}]})", "is frame 2.5, expected a whole frame number");
  expect(R"({"keyframes": [{"frame": 1e20}]})", "expected a frame number from -1000000000");
  expect(R"({"keyframes": [{"frame": 1, "weights": {"smile": 1, "smile": 0}}]})",
         "the key \"smile\" is given twice");
  // 6e0 is the whole number 6 (JSON does not tell them apart).
  CHECK(pipeline::read_keyframes(write_file(dir, "e.json", R"({"keyframes": [{"frame": 6e0}]})"),
                                 names)
            .frames == std::vector<int>{6});
  expect("{not json", "not JSON");
  expect(R"({"keyframes": [{"frame": 1, "weights": {"smile": 1e999}}]})", "not JSON");
  // Typos are refused, not read as the default (frame 1's smile 0, 30 fps).
  expect(R"({"fsp": 30, "keyframes": [{"frame": 1}]})", "\"fsp\" is not a known key");
  expect(R"({"keyframes": [{"frame": 1, "wieghts": {"smile": 1}}]})",
         "keyframe 1 \"wieghts\" is not a known key");
  CHECK(error_of([&] {
          pipeline::read_keyframes((dir / "none.json").string(), names);
        }).find("cannot open") != std::string::npos);
}

TEST_CASE("weight curves: Live Link Face columns through a name map, warnings and errors") {
  const test::ScratchDir scratch;
  const auto& dir = scratch.path();
  const std::vector<std::string> names{"jawOpen", "browInnerUp_L", "browInnerUp_R"};
  const auto map_path = write_file(
      dir, "map.json",
      R"({"JawOpen": "jawOpen", "BrowInnerUp": ["browInnerUp_L", {"expression": "browInnerUp_R", "scale": 0.5}]})");
  const auto map = pipeline::read_name_map(map_path);
  pipeline::CurveOptions o;
  o.name_map = &map;
  const auto csv =
      write_file(dir, "take.csv",
                 "Timecode,BlendShapeCount,JawOpen,BrowInnerUp,HeadYaw,EyeBlinkLeft\r\n"
                 "00:00:00:00.000,61,0.1,0.4,0.01,0\r\n"
                 "00:00:00:01.000,61,0.2,0.6,0.02,0\r\n"
                 "00:00:00:02.000,61,0.3,0.8,0.03,1\r\n");
  const auto s = pipeline::read_weight_curves(csv, names, o);
  REQUIRE(s.size() == 3);
  CHECK(s.fps == 60);
  CHECK(s.frames == std::vector<int>{1, 2, 3});
  CHECK(s.weights[1][0] == doctest::Approx(0.2));
  CHECK(s.weights[1][1] == doctest::Approx(0.6));
  CHECK(s.weights[1][2] == doctest::Approx(0.3));
  REQUIRE(s.warnings.size() == 1);  // one warning listing both unknown columns
  CHECK(s.warnings[0].find("HeadYaw, EyeBlinkLeft") != std::string::npos);

  // Without a name map, a column drives the expression of its own name (any case).
  const auto same = write_file(dir, "same.csv", "jawopen\n0.5\n");
  CHECK(pipeline::read_weight_curves(same, names).weights[0][0] == doctest::Approx(0.5));

  const auto expect = [&](const std::string& text, const std::string& part) {
    const auto p = write_file(dir, "bad.csv", text);
    const std::string e = error_of([&] { pipeline::read_weight_curves(p, names, o); });
    CHECK_MESSAGE(e.find(p) != std::string::npos, e);
    CHECK_MESSAGE(e.find(part) != std::string::npos, e);
  };
  expect("", "empty");
  expect("JawOpen,BrowInnerUp\n", "no frames");
  expect("HeadYaw,EyeBlinkLeft\n0,0\n", "no column maps");
  expect("JawOpen,BrowInnerUp\n0.1,abc\n", "line 2 column 'BrowInnerUp' is \"abc\"");
  expect("JawOpen,BrowInnerUp\n0.1,nan\n", "\"nan\"");
  expect("JawOpen,BrowInnerUp\n0.1\n", "line 2 has 1 cells, expected 2");
  expect("JawOpen,BrowInnerUp\n0.1,1e39\n", "line 2 column 'BrowInnerUp' is \"1e39\"");
  expect(std::string("\xFF\xFEJ\0a\0w\0", 8), "is UTF-16 or binary, not text");
  // A row is a frame: a blank line between rows would shift the later ones; hex is no weight.
  expect("JawOpen,BrowInnerUp\n0.1,0.2\n\n0.3,0.4\n", "line 3 is blank, between rows");
  expect("JawOpen,BrowInnerUp\n0x1,0.2\n", "line 2 column 'JawOpen' is \"0x1\"");
  // Blank lines before the header and after the last row change nothing.
  const auto tail = write_file(dir, "tail.csv", "\nJawOpen,BrowInnerUp\n0.1,0.2\n+0.3,-1e-1\n\n\n");
  const auto ts = pipeline::read_weight_curves(tail, names, o);
  REQUIRE(ts.size() == 2);
  CHECK(ts.weights[1][0] == doctest::Approx(0.3));
  // The old Mac's lone CR ends lines too; a trailing comma's column has a name in the warning.
  const auto cr = write_file(dir, "cr.csv", "JawOpen,BrowInnerUp,\r0.1,0.2,\r0.3,0.4,\r");
  const auto crs = pipeline::read_weight_curves(cr, names, o);
  REQUIRE(crs.size() == 2);
  CHECK(crs.weights[1][0] == doctest::Approx(0.3));
  REQUIRE(crs.warnings.size() == 1);
  CHECK_MESSAGE(crs.warnings[0].find("(unnamed column 3)") != std::string::npos, crs.warnings[0]);
  const auto bad_map =
      write_file(dir, "badmap.json", R"({"JawOpen": "mouthOpen", "BrowInnerUp": "browInnerUp_L"})");
  const auto bm = pipeline::read_name_map(bad_map);
  pipeline::CurveOptions ob;
  ob.name_map = &bm;
  // A name map sending a column to an expression the set lacks: that column drives nothing.
  const auto partly = pipeline::read_weight_curves(csv, names, ob);
  REQUIRE(partly.warnings.size() == 1);
  CHECK(partly.warnings[0].find("JawOpen") != std::string::npos);
  CHECK(partly.weights[0][0] == 0.0f);
  CHECK(partly.weights[0][1] == doctest::Approx(0.4));
  CHECK(error_of([&] {
          pipeline::read_name_map(write_file(dir, "m2.json", R"({"JawOpen": 3})"));
        }).find("column 'JawOpen'") != std::string::npos);
  const std::string typo = error_of([&] {
    pipeline::read_name_map(
        write_file(dir, "m3.json", R"({"JawOpen": {"expression": "jawOpen", "scael": 2}})"));
  });
  CHECK_MESSAGE(typo.find("column 'JawOpen' \"scael\" is not a known key") != std::string::npos,
                typo);
}

TEST_CASE("capture patterns: the files found are those the pattern names, one frame number") {
  const test::ScratchDir scratch;
  const auto& dir = scratch.path();
  for (const char* f : {"f.0001.obj", "f.0002.obj", "f.0005.obj", "f.0003.txt", "g.1.obj"})
    std::ofstream(dir / f) << "x";
  const auto at = [&](const char* pattern) { return (dir / pattern).string(); };
  CHECK(pipeline::frames_on_disk(at("f.####.obj")) == std::vector<int>{1, 2, 5});
  CHECK(pipeline::frames_on_disk(at("f.%04d.obj")) == std::vector<int>{1, 2, 5});
  CHECK(pipeline::frames_on_disk(at("g.%d.obj")) == std::vector<int>{1});
  CHECK(pipeline::frame_path(at("f.####.obj"), 7) == at("f.0007.obj"));
  CHECK(pipeline::frame_path(at("g.%d.obj"), 7) == at("g.7.obj"));
  // f.%d.obj names f.1.obj: the files on disk have another width, said so (they were found,
  // then not there).
  const std::string width = error_of([&] { pipeline::frames_on_disk(at("f.%d.obj")); });
  CHECK_MESSAGE(width.find("another width of frame number") != std::string::npos, width);
  CHECK(error_of([&] { pipeline::frames_on_disk(at("f.#.obj")); }).find("another width") !=
        std::string::npos);
  const std::string two = error_of([&] { pipeline::frames_on_disk(at("a.####.b.####.obj")); });
  CHECK_MESSAGE(two.find("has 2 frame numbers in it; expected one") != std::string::npos, two);
}

TEST_CASE("sequences: smoothing keeps constants, resampling and frame selection") {
  pipeline::Sequence s;
  s.names = {"a"};
  s.fps = 10;
  for (int f = 1; f <= 11; ++f) {
    s.frames.push_back(f);
    s.weights.push_back({float(f - 1) / 10.0f});
  }
  // A linear ramp is kept by a symmetric kernel away from the ends; a constant everywhere.
  const auto sm = pipeline::smooth(s, 1.5);
  CHECK(sm.weights[5][0] == doctest::Approx(0.5).epsilon(1e-5));
  pipeline::Sequence c = s;
  for (auto& w : c.weights) w = {0.7f};
  for (const auto& w : pipeline::smooth(c, 3).weights) CHECK(w[0] == doctest::Approx(0.7));
  // A step is softened.
  pipeline::Sequence step = s;
  for (std::size_t i = 0; i < step.size(); ++i) step.weights[i] = {i < 5 ? 0.0f : 1.0f};
  const auto soft = pipeline::smooth(step, 1.0);
  CHECK(soft.weights[4][0] > 0.1f);
  CHECK(soft.weights[5][0] < 0.9f);
  // A tiny sigma keeps every weight (not 0 / 0); one past the bound is refused, not a kernel of
  // billions of taps.
  const auto tiny = pipeline::smooth(step, 1e-300);
  for (std::size_t i = 0; i < step.size(); ++i) CHECK(tiny.weights[i][0] == step.weights[i][0]);
  const std::string wide = error_of([&] { pipeline::smooth(step, 1e9); });
  CHECK_MESSAGE(
      wide.find("smoothing sigma 1e+09 frames, expected 0 (none) to 10000") != std::string::npos,
      wide);

  // 10 fps over 1 s -> 30 fps: 31 frames, the ramp kept.
  const auto r = pipeline::resample(s, 30);
  REQUIRE(r.size() == 31);
  CHECK(r.fps == 30);
  CHECK(r.weights[15][0] == doctest::Approx(0.5));
  CHECK(r.weights[1][0] == doctest::Approx(1.0 / 30.0));
  CHECK(r.weights[30][0] == doctest::Approx(1.0));
  const auto down = pipeline::resample(s, 5);
  REQUIRE(down.size() == 6);
  CHECK(down.weights[3][0] == doctest::Approx(0.6));

  const auto sel = pipeline::select_frames(r, pipeline::parse_frame_range("1-31x10", "t"));
  REQUIRE(sel.size() == 4);
  CHECK(sel.weights[3][0] == doctest::Approx(1.0));
  const std::string e = error_of([&] { pipeline::select_frames(s, {12}); });
  CHECK_MESSAGE(e.find("frame 12 is not in the sequence") != std::string::npos, e);

  const test::ScratchDir scratch;
  const auto& dir = scratch.path();
  pipeline::write_weights_csv((dir / "w.csv").string(), sel);
  std::ifstream in(dir / "w.csv");
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  CHECK(header == "frame,a");
  CHECK(first == "1,0");
}

TEST_CASE("nonnegative least squares: the unconstrained answer when feasible, else clamped right") {
  // A = identity: w = max(b, 0).
  const auto id = mesh::nonnegative_least_squares({1, 0, 0, 1}, {0.5, -2}, 2);
  CHECK(id[0] == doctest::Approx(0.5));
  CHECK(id[1] == 0.0);
  // Correlated columns A = [[1, 1], [0, 1]], b = (1, -1): unconstrained w = (2, -1); with
  // w >= 0 the answer is w = (1, 0) (then |Aw - b|^2 = 1; w2 > 0 only makes it worse).
  const std::vector<double> G{1, 1, 1, 2}, h{1, 0};
  const auto w = mesh::nonnegative_least_squares(G, h, 2);
  CHECK(w[0] == doctest::Approx(1));
  CHECK(w[1] == doctest::Approx(0));
  CHECK(mesh::nonnegative_least_squares({0, 0, 0, 0}, {0, 0}, 2) == std::vector<double>{0, 0});
}

TEST_CASE("blend fit: a posed blend of known weights gives its weights and head motion back") {
  // A bumpy sheet with two "expressions": one lifts the left half, one pushes the right half.
  std::vector<mesh::Vec3> neutral;
  const int n = 20;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      neutral.push_back({x * 0.1, y * 0.1, 0.05 * std::sin(x * 0.7) * std::cos(y * 0.5)});
  std::vector<std::vector<mesh::Vec3>> shapes(2, neutral);
  std::vector<int> group(neutral.size());
  for (std::size_t v = 0; v < neutral.size(); ++v) {
    const bool left = neutral[v][0] < 0.95;
    group[v] = left ? 0 : 1;
    if (left)
      shapes[0][v][2] += 0.2 * std::sin(neutral[v][1] * 3);
    else
      shapes[1][v][1] += 0.1 * neutral[v][0];
    shapes[0][v][2] += 0.02 * neutral[v][0];  // smile moves a little everywhere
  }
  // Left half at smile 0.8, right half pushed 0.3, the whole turned 20 degrees and moved.
  const double a = 20 * 3.14159265358979 / 180;
  mesh::Similarity head;
  head.rotation = {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
  head.translation = {1, -2, 0.5};
  std::vector<mesh::Vec3> frame(neutral.size());
  for (std::size_t v = 0; v < neutral.size(); ++v)
    frame[v] = head.apply(neutral[v] + 0.8 * (shapes[0][v] - neutral[v]) +
                          0.3 * (shapes[1][v] - neutral[v]));
  const auto fit = mesh::fit_blend(neutral, shapes, frame, group, 2, "frame 1");
  CHECK(fit.weights[0] == doctest::Approx(0.8).epsilon(1e-3));
  CHECK(fit.weights[1] == doctest::Approx(0.3).epsilon(1e-3));
  CHECK(fit.group_weights[0][0] == doctest::Approx(0.8).epsilon(1e-3));
  CHECK(fit.rms < 1e-6);
  MESSAGE("blend fit rounds: " << fit.rounds);
  CHECK(fit.head.translation[0] == doctest::Approx(1).epsilon(1e-4));
  CHECK(fit.head.rotation[1] == doctest::Approx(-std::sin(a)).epsilon(1e-4));

  // A frame where the left half frowns against the smile: its weight stays 0, not negative.
  std::vector<mesh::Vec3> against(neutral.size());
  for (std::size_t v = 0; v < neutral.size(); ++v)
    against[v] = neutral[v] - 0.5 * (shapes[0][v] - neutral[v]);
  const auto f2 = mesh::fit_blend(neutral, shapes, against, group, 2, "frame 2");
  CHECK(f2.group_weights[0][0] == 0.0);
  CHECK(error_of([&] {
          mesh::fit_blend(neutral, shapes, std::vector<mesh::Vec3>(3), group, 2, "frame 3");
        }).find("frame 3 has 3 vertices") != std::string::npos);
}
