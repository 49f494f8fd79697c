#include "furrow/pipeline/job.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "furrow/error.hpp"
#include "furrow/mesh/face_template.hpp"
#include "furrow/pipeline/batch.hpp"
#include "furrow/pipeline/large_scale.hpp"
#include "furrow/pipeline/names.hpp"
#include "furrow/pipeline/sculpt_evaluation.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {

// A job folder with the files a job names (their content is never read by read_job).
struct JobFolder {
  test::ScratchDir dir;
  JobFolder() {
    for (const char* f : {"e0.obj", "smile.obj", "frown.obj", "target.obj", "e0.landmarks.json",
                          "t.landmarks.json", "smile.exr"})
      std::ofstream(dir.file(f)) << "x";
    // validate() reads the keyframes.
    std::ofstream(dir.file("keys.json")) << R"({"keyframes": [{"frame": 1, "weights": {}}]})";
  }
  std::string job(const std::string& text) const {
    const std::string path = dir.file("job.json");
    std::ofstream(path) << text;
    return path;
  }
};

const char* k_minimal = R"({
  "examples": {"neutral": "e0.obj", "landmarks": "e0.landmarks.json",
               "expressions": {"smile": "smile.obj", "frown": "frown.obj"}},
  "target": {"mesh": "target.obj", "landmarks": "t.landmarks.json"},
  "sequence": {"keyframes": "keys.json"},
  "output": {"folder": "out"}
})";

std::string input_error(const std::string& path) {
  try {
    pipeline::read_job(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string with(const std::string& base, const std::string& from, const std::string& to) {
  std::string s = base;
  s.replace(s.find(from), from.size(), to);
  return s;
}

}  // namespace

TEST_CASE("a job file: paths resolved against its folder, the contract's defaults") {
  const JobFolder f;
  const auto job = pipeline::read_job(f.job(k_minimal));
  CHECK(job.neutral == f.dir.file("e0.obj"));
  CHECK(job.neutral_placement.landmarks == f.dir.file("e0.landmarks.json"));
  CHECK(job.names() == std::vector<std::string>{"smile", "frown"});  // in the file's order
  CHECK_FALSE(job.has_details());
  CHECK(job.target == f.dir.file("target.obj"));
  CHECK(job.sequence.keyframes == f.dir.file("keys.json"));
  CHECK(job.output_folder == f.dir.file("out"));
  CHECK(job.map_size == 1024);       // docs/cli.md "Map size"
  CHECK_FALSE(job.output.previews);  // off unless asked, as on the command line
  CHECK(job.output.tangent_space);
  CHECK(job.transfer.feather == doctest::Approx(0.5));  // 5 mm in cm
  CHECK(job.sheet == job.names());
  CHECK_NOTHROW(pipeline::validate(job, mesh::default_face_template()));
}

TEST_CASE("a job file: unknown keys, missing files and bad values are refused naming the key") {
  const JobFolder f;
  const std::string m = k_minimal;
  CHECK(input_error(f.job(with(m, "\"output\"", "\"outputs\": {}, \"output\"")))
            .find("\"outputs\"") != std::string::npos);
  CHECK(input_error(f.job(with(m, "\"folder\": \"out\"", "\"folder\": \"out\", \"preview\": true")))
            .find("output.preview is not a known key") != std::string::npos);
  CHECK(input_error(f.job(with(m, "smile.obj", "nothing.obj"))).find("nothing.obj") !=
        std::string::npos);
  CHECK(input_error(f.job(with(m, "\"landmarks\": \"t.landmarks.json\"", "\"mesh2\": 1")))
            .find("target") != std::string::npos);
  CHECK(input_error(f.job(with(m, "\"output\"", "\"maps\": {\"size\": 10}, \"output\"")))
            .find("maps.size") != std::string::npos);
  // Not a whole size, sigmas that do not increase or are not positive, a gain per scale missing:
  // refused, not rounded or filled with defaults.
  const auto refused = [&](const std::string& insert, const std::string& part) {
    const std::string e = input_error(f.job(with(m, "\"output\"", insert + ", \"output\"")));
    CHECK_MESSAGE(e.find(part) != std::string::npos, e);
  };
  refused("\"maps\": {\"size\": 128.5}", "maps.size is 128.5, expected a whole number");
  refused("\"maps\": {\"sigmas\": [-1, 2]}", "maps.sigmas is [-1,2], expected increasing");
  refused("\"maps\": {\"sigmas\": [4, 2]}", "maps.sigmas is [4,2]");
  refused("\"transfer\": {\"gain\": [1, 2]}", "transfer.gain has 2 values, expected one per scale");
  refused("\"maps\": {\"sigmas\": [1, 2]}, \"transfer\": {\"gain\": [1, 2, 3]}",
          "transfer.gain has 3 values, expected one per scale, finest first (2");
  CHECK(input_error(f.job(with(m, "\"output\"", "\"transfer\": {\"gain\": [1, 2, 1]}, \"output\"")))
            .empty());
  CHECK(
      input_error(f.job(with(m, "\"output\"", "\"frames\": \"9-1\", \"output\""))).find("frames") !=
      std::string::npos);
  CHECK(input_error(f.job(with(m, "{\"keyframes\": \"keys.json\"}",
                               "{\"keyframes\": \"keys.json\", \"weights\": {\"smile\": 1}}")))
            .find("exactly one of") != std::string::npos);
  CHECK(
      input_error(f.job(with(m, "{\"keyframes\": \"keys.json\"}", "{\"weights\": {\"grin\": 1}}")))
          .find("sequence.weights.grin") != std::string::npos);
  CHECK(input_error(f.job(with(m, "\"output\"",
                               "\"transfer\": {\"region_weights\": {\"brow\": {\"grin\": 1}}}, "
                               "\"output\"")))
            .find("grin") != std::string::npos);
  CHECK(input_error(f.job("[1, 2]")).find("not a JSON object") != std::string::npos);
  // A number JSON cannot hold is bad input naming the file, not an internal error.
  CHECK(input_error(f.job(with(m, "\"output\"", "\"maps\": {\"size\": 1e999}, \"output\"")))
            .find("job.json' is not JSON (") != std::string::npos);
  CHECK(input_error(f.dir.file("none.json")).find("cannot open") != std::string::npos);
  // A region the template does not have is caught with the template, in the job or in its
  // keyframes (read then, before the setup).
  std::ofstream(f.dir.file("keys.json")) << R"({"keyframes": [{"frame": 1, "weights": {}}]})";
  const auto job = pipeline::read_job(
      f.job(with(m, "\"output\"",
                 "\"transfer\": {\"region_weights\": {\"ears\": {\"smile\": 1}}}, \"output\"")));
  const auto validation_error = [](const pipeline::Job& j) {
    try {
      pipeline::validate(j, mesh::default_face_template());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(validation_error(job).find("region_weights.ears") != std::string::npos);
  std::ofstream(f.dir.file("keys.json"))
      << R"({"keyframes": [{"frame": 1, "weights": {}, "regions": {"elbow": {"smile": 1}}}]})";
  const std::string keyed = validation_error(pipeline::read_job(f.job(m)));
  CHECK_MESSAGE(
      keyed.find("keys.json: keyframe 1 (frame 1) names region 'elbow'") != std::string::npos,
      keyed);
  std::ofstream(f.dir.file("keys.json"))
      << R"({"keyframes": [{"frame": 1, "weights": {}, "regions": {"mouth": {"smile": 1}}}]})";
  CHECK(validation_error(pipeline::read_job(f.job(m))).empty());
  // Counted without a setup (a batch's chunks): no template, and no null one read.
  CHECK(pipeline::take_frames(pipeline::read_job(f.job(m))) == std::vector<int>{1});

  // A capture in the frames folder would be overwritten by the frames: refused.
  pipeline::Job captured = pipeline::read_job(f.job(m));
  captured.sequence = {};
  captured.sequence.capture = f.dir.file("out/frames/mesh.####.obj");
  const std::string over = validation_error(captured);
  CHECK_MESSAGE(over.find("is in the folder the frames are written to") != std::string::npos, over);
  // A job built from a command's options (animate) names the input, not a job file's key.
  captured.file.clear();
  CHECK_MESSAGE(validation_error(captured).rfind("the capture '", 0) == 0,
                validation_error(captured));
  captured.file = "job.json";
  captured.sequence.capture = f.dir.file("capture/mesh.####.obj");
  CHECK(validation_error(captured).empty());
  // So is any other input named as a frame's file there; under another name it may stay.
  pipeline::Job named = pipeline::read_job(f.job(m));
  for (const char* name : {"mesh.0003.obj", "normal.1001.0001.exr", "weights.csv"}) {
    CAPTURE(name);
    named.target = f.dir.file(std::string("out/frames/") + name);
    const std::string why = validation_error(named);
    CHECK_MESSAGE(why.find("target.mesh '") != std::string::npos, why);
    CHECK_MESSAGE(why.find("under a name a frame's file takes") != std::string::npos, why);
  }
  named.target = f.dir.file("out/frames/identity.obj");
  CHECK(validation_error(named).empty());
}

TEST_CASE("a job file: expression names that could leave the output folder are refused") {
  const JobFolder f;
  const std::string m = k_minimal;
  // x/../../../name wrote a file outside output.folder; an empty name was accepted.
  for (const char* bad : {"x/../../../name", "", "..", "a.b", "smile:x", "sm ile"}) {
    CAPTURE(bad);
    const std::string e = input_error(
        f.job(with(m, "\"smile\": \"smile.obj\"", "\"" + std::string(bad) + "\": \"smile.obj\"")));
    CHECK(e.find("job.json': examples.expressions has the name \"") != std::string::npos);
    CHECK(e.find(std::string(bad).empty()
                     ? "may not be empty"
                     : "may hold only letters, digits, _ and -") != std::string::npos);
  }
  CHECK(input_error(f.job(with(m, "\"smile\": \"smile.obj\"",
                               "\"" + std::string(200, 's') + "\": \"smile.obj\"")))
            .find("128 characters at most") != std::string::npos);
  CHECK_NOTHROW(pipeline::read_job(
      f.job(with(m, "\"smile\": \"smile.obj\"", "\"mouthSmile_L-2\": \"smile.obj\""))));
  // And where a path is made from a name, it is checked to stay inside its folder.
  CHECK(pipeline::path_inside("out/details", "detail_smile.exr") == "out/details/detail_smile.exr");
  for (const char* bad : {"../x.exr", "a/b.exr", "..", "", "/etc/passwd"})
    CHECK_THROWS_AS(pipeline::path_inside("out/details", bad), InternalError);
}

TEST_CASE("a job file: details given for every expression, weights as one frame") {
  const JobFolder f;
  std::ofstream(f.dir.file("frown.exr")) << "x";
  const auto job = pipeline::read_job(f.job(with(
      with(k_minimal, "\"expressions\"",
           "\"details\": {\"smile\": \"smile.exr\", \"frown\": \"frown.exr\"}, \"expressions\""),
      "{\"keyframes\": \"keys.json\"}", "{\"weights\": {\"smile\": 0.5}}")));
  CHECK(job.has_details());
  CHECK(job.expressions[0].details == f.dir.file("smile.exr"));
  CHECK(job.fixed_weights.at("smile") == 0.5f);
  CHECK(job.sequence.given() == 0);
}

TEST_CASE("a job file: the examples' split and their coarse meshes") {
  const JobFolder f;
  for (const char* c : {"c0.obj", "c_smile.obj", "c_frown.obj"})
    std::ofstream(f.dir.file(c)) << "x";
  CHECK(pipeline::read_job(f.job(k_minimal)).large_scale.mode ==
        pipeline::LargeScaleMode::automatic);
  const std::string ex = R"("expressions": {"smile": "smile.obj", "frown": "frown.obj"})";
  const auto off = pipeline::read_job(f.job(with(k_minimal, ex, ex + R"(, "split": "off")")));
  CHECK(off.large_scale.mode == pipeline::LargeScaleMode::off);
  CHECK(input_error(f.job(with(k_minimal, ex, ex + R"(, "split": "blur")"))) ==
        "'" + f.dir.file("job.json") + "': examples.split is 'blur', expected auto, smooth or off");
  const auto coarse = pipeline::read_job(f.job(with(
      k_minimal, ex,
      ex +
          R"(, "coarse": {"neutral": "c0.obj", "smile": "c_smile.obj", "frown": "c_frown.obj"})")));
  CHECK(coarse.coarse_neutral == f.dir.file("c0.obj"));
  CHECK(coarse.expressions[0].coarse == f.dir.file("c_smile.obj"));
  // Every expression needs its coarse mesh, and no other name is taken.
  CHECK(
      input_error(f.job(with(k_minimal, ex,
                             ex + R"(, "coarse": {"neutral": "c0.obj", "smile": "c_smile.obj"})")))
          .find("examples.coarse.frown is missing") != std::string::npos);
  CHECK(input_error(f.job(with(k_minimal, ex,
                               ex + R"(, "coarse": {"neutral": "c0.obj", "smile": "c_smile.obj",
                                  "frown": "c_frown.obj", "jaw": "c0.obj"})")))
            .find("examples.coarse.jaw has no mesh") != std::string::npos);
}

TEST_CASE("a job file: a face whose own UVs are the atlas") {
  const JobFolder f;
  const std::string lm = R"("landmarks": "t.landmarks.json")";
  const auto job = pipeline::read_job(f.job(with(k_minimal, lm, R"("atlas_uvs": true)")));
  CHECK(job.target_placement.atlas_uvs);
  CHECK(job.target_placement.given() == 1);
  CHECK(input_error(f.job(with(k_minimal, lm, lm + R"(, "atlas_uvs": true)")))
            .find("target needs exactly one of") != std::string::npos);
  CHECK(input_error(f.job(with(k_minimal, lm, R"("atlas_uvs": "yes")")))
            .find("target.atlas_uvs is \"yes\", expected true or false") != std::string::npos);
}

TEST_CASE("the large scale a detail file records reads back, and nothing else does") {
  pipeline::LargeScaleRecord r;
  CHECK(r.attribute() == "none");
  CHECK(!pipeline::LargeScaleRecord::parse("none", "f").split());
  r.kind = pipeline::LargeScaleRecord::Kind::diffusion;
  r.sigma = 0.375;
  r.time = 0.0703125;
  r.steps = 4;
  const auto back = pipeline::LargeScaleRecord::parse(r.attribute(), "f");
  CHECK(back.kind == pipeline::LargeScaleRecord::Kind::diffusion);
  CHECK(back.sigma == r.sigma);
  CHECK(back.time == r.time);
  CHECK(back.steps == 4);
  // Any double comes back exactly, so that a transfer from the detail files replays the very
  // large scale the run extracted against (the same frames, byte for byte).
  r.sigma = 0.38770882300106163;
  r.time = 0.1 * 0.7515906571643427;
  const auto exact = pipeline::LargeScaleRecord::parse(r.attribute(), "f");
  CHECK(exact.sigma == r.sigma);
  CHECK(exact.time == r.time);
  CHECK(pipeline::LargeScaleRecord::parse("given coarse meshes", "f").kind ==
        pipeline::LargeScaleRecord::Kind::given);
  for (const char* bad : {"", "diffusion", "diffusion sigma=1 time=-1 steps=4",
                          "diffusion sigma=1 time=1 steps=4 more", "smooth"})
    CHECK_THROWS_WITH_AS(pipeline::LargeScaleRecord::parse(bad, "'d.exr'"),
                         doctest::Contains("'d.exr': furrow.large_scale is"), InputError);
}

TEST_CASE("a sculpt set: the rest and every other PREFIX_NAME mesh beside it") {
  test::ScratchDir dir;
  for (const char* f : {"bs_rest.obj", "bs_smile.obj", "bs_blink.OBJ", "notes.txt", "other.obj"})
    std::ofstream(dir.file(f)) << "x";
  const auto s = pipeline::find_sculpts(dir.path().string(), "bs_rest.obj");
  CHECK(s.rest == dir.file("bs_rest.obj"));
  REQUIRE(s.expressions.size() == 2);
  CHECK(s.expressions[0].first == "blink");
  CHECK(s.expressions[1].first == "smile");
  CHECK_THROWS_AS(pipeline::find_sculpts(dir.path().string(), "rest.obj"), InputError);
  test::ScratchDir lonely;
  std::ofstream(lonely.file("bs_rest.obj")) << "x";
  CHECK_THROWS_AS(pipeline::find_sculpts(lonely.path().string(), "bs_rest.obj"), InputError);
}

TEST_CASE("the example jobs read and validate") {
  if (test::shared_data_or_skip().empty()) return;
  const std::filesystem::path examples = std::filesystem::path(FURROW_SOURCE_DIR) / "examples";
  int read = 0;
  for (const auto& e : std::filesystem::directory_iterator(examples)) {
    const std::string name = e.path().filename().string();
    // Keyframe and landmark files live beside the jobs; a job names an output folder.
    if (e.path().extension() != ".json" || name.find("keyframes") != std::string::npos ||
        name.find("landmarks") != std::string::npos)
      continue;
    INFO(name);
    try {
      const auto job = pipeline::read_job(e.path().string());
      CHECK_NOTHROW(pipeline::validate(job, mesh::default_face_template()));
      CHECK_FALSE(job.expressions.empty());
      ++read;
    } catch (const InputError& error) {
      // A job that takes another job's outputs (ict-capture.json the correspondence that
      // ict-to-identity000.json writes) reads once that one has run.
      const std::string what = error.what();
      if (what.find("/examples/out/") == std::string::npos) FAIL(what);
      MESSAGE(name << " needs another job's outputs: " << what);
    }
  }
  CHECK(read >= 3);
}
