// Batches and resuming (docs/jobs.md "Batches", "Resuming", "The setup cache"): frame file
// names, chunks, content hashes, frames' records, layered jobs, manifests and the setup cache,
// without a device.
#include <doctest/doctest.h>

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "file_checks.hpp"
#include "furrow/error.hpp"
#include "furrow/map/content_hash.hpp"
#include "furrow/pipeline/batch.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/frame_record.hpp"
#include "furrow/pipeline/job.hpp"
#include "furrow/pipeline/render.hpp"
#include "furrow/pipeline/setup_cache.hpp"
#include "furrow/temporary_files.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace furrow;
using furrow::test::contains;
using furrow::test::message_of;
using furrow::test::read_bytes;
using furrow::test::ScratchDir;

namespace {

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// `path` as the readers resolve it.
std::string normal(const fs::path& path) {
  return path.lexically_normal().string();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  return text;
}

// A process id that runs nowhere here: above this machine's pid_max.
constexpr long k_dead_pid = 999999;

bool pid_is_gone(long pid) {
  return kill(pid_t(pid), 0) != 0 && errno == ESRCH;
}

// An environment variable set for a scope, restored after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : m_name(name) {
    if (const char* old = std::getenv(name)) m_old = old;
    if (value)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (m_old)
      setenv(m_name.c_str(), m_old->c_str(), 1);
    else
      unsetenv(m_name.c_str());
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string m_name;
  std::optional<std::string> m_old;
};

}  // namespace

TEST_SUITE("batch") {
  TEST_CASE("frame_file_stem: four digits at least, a minus before negative frames, stills bare") {
    using pipeline::frame_file_stem;
    CHECK(frame_file_stem("normal", 7) == "normal.0007");
    CHECK(frame_file_stem("normal", -12) == "normal.-0012");
    CHECK(frame_file_stem("normal", 123456) == "normal.123456");
    CHECK(frame_file_stem("normal", 0) == "normal.0000");
    CHECK(frame_file_stem("normal", 9999) == "normal.9999");
    CHECK(frame_file_stem("normal", 10000) == "normal.10000");
    CHECK(frame_file_stem("normal", pipeline::k_still) == "normal");
    CHECK(frame_file_stem("normal", INT_MIN + 1) == "normal.-2147483647");
    CHECK(frame_file_stem("normal", INT_MAX) == "normal.2147483647");
    CHECK(pipeline::frame_record_path("d", 5) == (fs::path("d") / "frame.0005.json").string());
  }

  TEST_CASE("chunk_parts: every frame in exactly one chunk, take-major runs as equal as can be") {
    const std::vector<std::vector<std::size_t>> cases = {{6, 12, 4},   {1}, {0, 5, 0}, {3},
                                                         {1000000, 7}, {0}, {2, 0, 3}};
    for (const auto& frames : cases) {
      std::size_t total = 0;
      for (std::size_t n : frames) total += n;
      for (const std::size_t chunks : {std::size_t(1), std::size_t(2), std::size_t(3),
                                       std::size_t(4), std::size_t(7), std::size_t(8)}) {
        CAPTURE(frames.size());
        CAPTURE(total);
        CAPTURE(chunks);
        // The chunks' frames one after another, as positions in the take-major list of all.
        std::vector<std::size_t> all;
        std::size_t smallest = SIZE_MAX, largest = 0;
        for (std::size_t c = 0; c < chunks; ++c) {
          const auto parts = pipeline::chunk_parts(frames, c, chunks);
          std::size_t size = 0;
          std::size_t previous_take = 0;
          for (std::size_t p = 0; p < parts.size(); ++p) {
            const auto& part = parts[p];
            REQUIRE(part.take < frames.size());
            CHECK_FALSE(part.indices.empty());  // no empty parts
            if (p > 0) CHECK(part.take > previous_take);
            previous_take = part.take;
            std::size_t first = 0;
            for (std::size_t t = 0; t < part.take; ++t) first += frames[t];
            bool inside = true, consecutive = true;  // asserted once per part, not per frame
            for (std::size_t k = 0; k < part.indices.size(); ++k) {
              inside = inside && part.indices[k] < frames[part.take];
              consecutive = consecutive && (k == 0 || part.indices[k] == part.indices[k - 1] + 1);
              all.push_back(first + part.indices[k]);
            }
            CHECK(inside);
            CHECK(consecutive);
            if (part.indices.empty()) continue;
            // A part that does not end its take ends the chunk; one that does not start its take
            // starts it.
            if (part.indices.back() + 1 < frames[part.take]) CHECK(p + 1 == parts.size());
            if (part.indices.front() > 0) CHECK(p == 0);
            size += part.indices.size();
          }
          smallest = std::min(smallest, size);
          largest = std::max(largest, size);
          // The same chunk made again is the same frames.
          const auto again = pipeline::chunk_parts(frames, c, chunks);
          REQUIRE(again.size() == parts.size());
          for (std::size_t p = 0; p < parts.size(); ++p) {
            CHECK(again[p].take == parts[p].take);
            CHECK(again[p].indices == parts[p].indices);
          }
        }
        // Exactly once each, in order: contiguous chunks in take-major order.
        REQUIRE(all.size() == total);
        bool in_order = true;
        for (std::size_t i = 0; i < all.size(); ++i) in_order = in_order && all[i] == i;
        CHECK(in_order);
        CHECK(largest - smallest <= 1);
        CHECK(largest == (total + chunks - 1) / chunks);
      }
    }
    CHECK_THROWS_AS(pipeline::chunk_parts({6, 12, 4}, 3, 3), UsageError);
    CHECK_THROWS_AS(pipeline::chunk_parts({6, 12, 4}, 4, 3), UsageError);
    CHECK_THROWS_AS(pipeline::chunk_parts({6, 12, 4}, 0, 0), UsageError);
    CHECK_THROWS_AS(pipeline::chunk_parts({}, 0, 0), UsageError);
    CHECK(pipeline::chunk_parts({}, 0, 1).empty());
  }

  TEST_CASE("frame_list_text: increasing frames as runs") {
    CHECK(pipeline::frame_list_text({1, 2, 3, 7, 9, 10}) == "1-3, 7, 9-10");
    CHECK(pipeline::frame_list_text({}) == "");
    CHECK(pipeline::frame_list_text({-2, -1, 0}) == "-2-0");
    CHECK(pipeline::frame_list_text({5}) == "5");
    CHECK(pipeline::frame_list_text({1, 3, 5}) == "1, 3, 5");
  }

  TEST_CASE("sha256_hex and hash_file: the known digests, a 3 MB file over several reads") {
    CHECK(map::sha256_hex("abc") ==
          "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    CHECK(map::sha256_hex("") ==
          "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    CHECK(map::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
          "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    {
      map::Sha256 h;  // in pieces: the same digest
      h.update("a");
      h.update(std::string_view("bc"));
      CHECK(h.hex() == map::sha256_hex("abc"));
    }
    ScratchDir dir;
    std::string content(3'000'000, '\0');
    for (std::size_t i = 0; i < content.size(); ++i)
      content[i] = char((i * 131 + (i >> 11) * 7) & 0xff);
    write_text(dir.file("big.bin"), content);
    REQUIRE(read_bytes(dir.file("big.bin")).size() == content.size());
    const auto h = map::hash_file(dir.file("big.bin"));
    CHECK(h.bytes == 3'000'000);
    CHECK(h.sha256 == map::sha256_hex(content));
    CHECK(h.sha256.size() == 64);
    write_text(dir.file("empty.bin"), "");
    const auto e = map::hash_file(dir.file("empty.bin"));
    CHECK(e.bytes == 0);
    CHECK(e.sha256 == map::sha256_hex(""));
    const std::string missing = dir.file("missing.bin");
    CHECK(contains(message_of<InputError>([&] { map::hash_file(missing); }), "missing.bin"));
  }

  TEST_CASE("frame records: complete, other settings, damaged, missing, weights gathered") {
    using pipeline::FrameState;
    ScratchDir dir;
    const std::string d = dir.path().string();
    write_text(dir.file("normal.0005.exr"), "normal map bytes");
    write_text(dir.file("mesh.0005.obj"), "v 0 0 0\n");
    pipeline::FrameRecord r;
    r.frame = 5;
    r.settings = "S";
    r.names = {"a", "b"};
    r.weights = {0.25f, 1.0f};
    pipeline::write_frame_record(d, r, {dir.file("normal.0005.exr"), dir.file("mesh.0005.obj")});
    REQUIRE(fs::exists(dir.file("frame.0005.json")));

    pipeline::FrameRecord back;
    REQUIRE(pipeline::read_frame_record(d, 5, back));
    CHECK(back.frame == 5);
    CHECK(back.settings == "S");
    CHECK(back.names == std::vector<std::string>{"a", "b"});
    CHECK(back.weights == std::vector<float>{0.25f, 1.0f});
    REQUIRE(back.files.size() == 2);
    CHECK(back.files[0].name == "normal.0005.exr");
    CHECK(back.files[0].bytes == 16);
    CHECK(back.files[0].sha256 == map::sha256_hex("normal map bytes"));
    CHECK(back.files[1].name == "mesh.0005.obj");

    CHECK(pipeline::check_frame(d, 5, "S").state == FrameState::complete);
    CHECK(pipeline::check_frame(d, 5, "T").state == FrameState::other_settings);
    CHECK(pipeline::check_frame(d, 6, "S").state == FrameState::missing);
    // Files of a frame without its record (killed before the record was written).
    write_text(dir.file("mesh.0012.obj"), "v 0 0 0");
    const auto unrecorded = pipeline::check_frame(d, 12, "S");
    CHECK(unrecorded.state == FrameState::damaged);
    CHECK(contains(unrecorded.why, "mesh.0012.obj is there but the frame has no record"));

    // Weights from the records: every frame needs one.
    REQUIRE(pipeline::gather_weights(d, {5}));
    CHECK(read_bytes(dir.file("weights.csv")) == "frame,a,b\n5,0.25,1\n");
    fs::remove(dir.file("weights.csv"));
    CHECK_FALSE(pipeline::gather_weights(d, {5, 6}));
    CHECK_FALSE(fs::exists(dir.file("weights.csv")));

    // One byte changed, the size kept: only the hash tells.
    write_text(dir.file("normal.0005.exr"), "normal map bytez");
    const auto hashed = pipeline::check_frame(d, 5, "S");
    CHECK(hashed.state == FrameState::damaged);
    CHECK(contains(hashed.why, "normal.0005.exr"));
    CHECK(pipeline::check_frame(d, 5, "S", false).state == FrameState::complete);
    // Truncated: the size tells.
    write_text(dir.file("normal.0005.exr"), "normal");
    const auto truncated = pipeline::check_frame(d, 5, "S", false);
    CHECK(truncated.state == FrameState::damaged);
    CHECK(contains(truncated.why, "normal.0005.exr"));
    CHECK(pipeline::check_frame(d, 5, "S").state == FrameState::damaged);
    // Deleted.
    write_text(dir.file("normal.0005.exr"), "normal map bytes");
    CHECK(pipeline::check_frame(d, 5, "S").state == FrameState::complete);
    fs::remove(dir.file("mesh.0005.obj"));
    const auto deleted = pipeline::check_frame(d, 5, "S", false);
    CHECK(deleted.state == FrameState::damaged);
    CHECK(contains(deleted.why, "mesh.0005.obj"));
    CHECK(pipeline::check_frame(d, 5, "S").state == FrameState::damaged);

    // A record that is not one is no record: the frame is made again, and the log says why.
    write_text(dir.file("frame.0007.json"), "{\"format\": \"furrow-frame\", garbage");
    const auto garbage = pipeline::check_frame(d, 7, "S");
    CHECK(garbage.state == FrameState::damaged);
    CHECK(contains(garbage.why, "its record frame.0007.json cannot be read"));
    write_text(dir.file("frame.0008.json"),
               R"({"format": "furrow-frame", "version": 1, "frame": 8, "settings": 3})");
    CHECK(pipeline::check_frame(d, 8, "S").state == FrameState::damaged);
    // Numbers no record holds: a frame beyond int, a weight beyond any sequence's.
    write_text(dir.file("frame.0010.json"),
               R"({"format": "furrow-frame", "version": 1, "frame": 1e300, "settings": "S",)"
               R"( "names": ["a"], "weights": [0], "files": []})");
    CHECK(pipeline::check_frame(d, 10, "S").state == FrameState::damaged);
    write_text(dir.file("frame.0011.json"),
               R"({"format": "furrow-frame", "version": 1, "frame": 11, "settings": "S",)"
               R"( "names": ["a"], "weights": [1e300], "files": []})");
    CHECK(pipeline::check_frame(d, 11, "S").state == FrameState::damaged);
    write_text(pipeline::frame_record_path(d, std::numeric_limits<int>::max()),
               R"({"format": "furrow-frame", "version": 1, "frame": 1, "settings": "S",)"
               R"( "names": ["a"], "weights": [0], "files": []})");
    CHECK(pipeline::check_frame(d, std::numeric_limits<int>::max(), "S").state ==
          FrameState::damaged);
    // A record of another frame under this one's name.
    fs::copy_file(dir.file("frame.0005.json"), dir.file("frame.0009.json"));
    CHECK(pipeline::check_frame(d, 9, "S").state == FrameState::damaged);

    // Negative frames have their own record names.
    r.frame = -3;
    write_text(dir.file("normal.-0003.exr"), "n");
    pipeline::write_frame_record(d, r, {dir.file("normal.-0003.exr")});
    CHECK(fs::exists(dir.file("frame.-0003.json")));
    CHECK(pipeline::check_frame(d, -3, "S").state == FrameState::complete);
    REQUIRE(pipeline::gather_weights(d, {-3, 5}));
    CHECK(read_bytes(dir.file("weights.csv")) == "frame,a,b\n-3,0.25,1\n5,0.25,1\n");
  }

  namespace {

  // Layer 1 of a layered job, in its own folder with the files it names (never read).
  const char* k_layer_a = R"({
  "examples": {"neutral": "neutral.obj", "landmarks": "lm.json",
               "expressions": {"smile": "smile.obj"}},
  "target": {"mesh": "target.obj", "landmarks": "lm.json"},
  "sequence": {"keyframes": "keys.json"},
  "output": {"folder": "outA"}
})";

  void write_layer_a_files(const ScratchDir& a) {
    for (const char* f : {"neutral.obj", "smile.obj", "target.obj", "lm.json", "keys.json"})
      write_text(a.file(f), "");
  }

  }  // namespace

  TEST_CASE("read_job_layers: merged in order, each path against its own layer's folder") {
    ScratchDir a, b;
    write_layer_a_files(a);
    write_text(b.file("other.obj"), "");
    const std::string fa = a.path().string(), fb = b.path().string();
    const pipeline::JobLayer la{k_layer_a, fa, "A/job.json"};
    const pipeline::JobLayer lb{R"({"target": {"mesh": "other.obj"}, "output": {"folder": "out"}})",
                                fb, "B (take)"};
    const auto job = pipeline::read_job_layers({la, lb}, "layered");
    CHECK(job.file == "layered");
    CHECK(job.target == normal(b.path() / "other.obj"));
    CHECK(job.target_placement.landmarks == normal(a.path() / "lm.json"));  // kept from A
    CHECK(job.neutral == normal(a.path() / "neutral.obj"));
    CHECK(job.neutral_placement.landmarks == normal(a.path() / "lm.json"));
    REQUIRE(job.expressions.size() == 1);
    CHECK(job.expressions[0].name == "smile");
    CHECK(job.expressions[0].mesh == normal(a.path() / "smile.obj"));
    CHECK(job.sequence.keyframes == normal(a.path() / "keys.json"));
    CHECK(job.output_folder == normal(b.path() / "out"));

    // Layer A alone: its own output folder.
    CHECK(pipeline::read_job_layers({la}, "a").output_folder == normal(a.path() / "outA"));

    // null removes a key: fixed weights instead of keyframes.
    const pipeline::JobLayer weights{
        R"({"sequence": {"keyframes": null, "weights": {"smile": 1}}})", fb, "B (weights)"};
    const auto fixed = pipeline::read_job_layers({la, lb, weights}, "weights");
    CHECK(fixed.sequence.keyframes.empty());
    CHECK(fixed.sequence.given() == 0);
    REQUIRE(fixed.fixed_weights.count("smile") == 1);
    CHECK(fixed.fixed_weights.at("smile") == 1.0f);
    CHECK(fixed.target == normal(b.path() / "other.obj"));
    // Without the null both are given: refused.
    const pipeline::JobLayer both{R"({"sequence": {"weights": {"smile": 1}}})", fb, "B (both)"};
    CHECK(contains(message_of<InputError>([&] {
                     pipeline::read_job_layers({la, both}, "both");
                   }),
                   "exactly one of"));

    // A path that exists only in another layer's folder is missing in this one's.
    const pipeline::JobLayer elsewhere{R"({"target": {"mesh": "neutral.obj"}})", fb, "B (missing)"};
    const std::string missing = message_of<InputError>([&] {
      pipeline::read_job_layers({la, elsewhere}, "missing");
    });
    CHECK(contains(missing, "target.mesh"));
    CHECK(contains(missing, normal(b.path() / "neutral.obj")));
    CHECK(contains(missing, "'missing'"));

    // Unknown keys, at the top and inside.
    const pipeline::JobLayer unknown{R"({"outputs": {"folder": "x"}})", fb, "B (unknown)"};
    CHECK(contains(message_of<InputError>([&] {
                     pipeline::read_job_layers({la, unknown}, "u");
                   }),
                   "\"outputs\" is not a known key"));
    const pipeline::JobLayer inner{R"({"target": {"meshes": "other.obj"}})", fb, "B (inner)"};
    CHECK(contains(message_of<InputError>([&] {
                     pipeline::read_job_layers({la, inner}, "i");
                   }),
                   "target.meshes is not a known key"));
    // A layer that is not JSON, or not an object, is named by its source.
    const pipeline::JobLayer not_json{"{\"target\": ", fb, "B (broken)"};
    CHECK(contains(message_of<InputError>([&] {
                     pipeline::read_job_layers({la, not_json}, "n");
                   }),
                   "'B (broken)' is not JSON"));
    const pipeline::JobLayer array{"[1]", fb, "B (array)"};
    CHECK(contains(message_of<InputError>([&] {
                     pipeline::read_job_layers({la, array}, "n");
                   }),
                   "'B (array)' is not a JSON object"));
  }

  namespace {

  // A manifest's folder: jobs/job.json (a full job, its files beside it) and the manifest.
  struct ManifestFolder {
    ScratchDir dir;
    ManifestFolder() {
      for (const char* f : {"neutral.obj", "smile.obj", "target.obj", "lm.json", "keys.json"})
        write_text(dir.path() / "jobs" / f, "");
      write_text(dir.path() / "jobs" / "job.json", k_layer_a);
    }
    std::string manifest(const std::string& text) const {
      const std::string path = dir.file("takes.json");
      write_text(path, text);
      return path;
    }
  };

  const char* k_manifest = R"({
  "comment": "two takes",
  "cache": {"folder": "cache", "max_gb": 2.5},
  "chunks": 3,
  "defaults": {"maps": {"size": 256}},
  "takes": [
    {"name": "a", "job": "jobs/job.json", "frames": "1-4", "output": {"folder": "out/a"}},
    {"name": "b", "job": "jobs/job.json",
     "sequence": {"keyframes": null, "weights": {"smile": 0.5}}, "output": {"folder": "out/b"}}
  ]
})";

  std::string manifest_error(const ManifestFolder& f, const std::string& text) {
    const std::string path = f.manifest(text);
    return message_of<InputError>([&] { pipeline::read_manifest(path); });
  }

  }  // namespace

  TEST_CASE("read_manifest: takes as layered jobs, paths where they are written") {
    const ManifestFolder f;
    const fs::path d = f.dir.path();
    const auto m = pipeline::read_manifest(f.manifest(k_manifest));
    CHECK(m.file == f.dir.file("takes.json"));
    CHECK(m.cache_folder == normal(d / "cache"));
    CHECK(m.cache_max_gb == 2.5);
    CHECK(m.chunks == 3);
    REQUIRE(m.takes.size() == 2);
    CHECK(m.takes[0].name == "a");
    CHECK(m.takes[1].name == "b");
    for (const auto& t : m.takes) {
      CAPTURE(t.name);
      CHECK(t.job.command == "batch");
      CHECK(t.job.map_size == 256);                                // the defaults
      CHECK(t.job.neutral == normal(d / "jobs" / "neutral.obj"));  // the job file's folder
      CHECK(t.job.output_folder == normal(d / "out" / t.name));    // the manifest's folder
    }
    CHECK(m.takes[0].job.sequence.frames == "1-4");
    CHECK(m.takes[0].job.sequence.keyframes == normal(d / "jobs" / "keys.json"));
    CHECK(m.takes[1].job.sequence.keyframes.empty());
    REQUIRE(m.takes[1].job.fixed_weights.count("smile") == 1);
    CHECK(m.takes[1].job.fixed_weights.at("smile") == 0.5f);
    // Fixed weights are one frame.
    CHECK(pipeline::take_frames(m.takes[1].job) == std::vector<int>{1});

    // Without cache and chunks: the command line's.
    const auto plain = pipeline::read_manifest(f.manifest(
        R"({"takes": [{"name": "only", "job": "jobs/job.json", "output": {"folder": "o"}}]})"));
    CHECK(plain.cache_folder.empty());
    CHECK(plain.cache_max_gb == 0);
    CHECK(plain.chunks == 0);
    REQUIRE(plain.takes.size() == 1);
    CHECK(plain.takes[0].job.map_size == 1024);
  }

  TEST_CASE("read_manifest: bad manifests name the take and the key") {
    const ManifestFolder f;
    const std::string m = k_manifest;
    CHECK(contains(manifest_error(f, replaced(m, "\"name\": \"a\"", "\"name\": \"../x\"")),
                   "takes[0].name is '../x'"));
    CHECK(contains(manifest_error(f, replaced(m, "\"name\": \"b\"", "\"name\": \"a\"")),
                   "takes[1].name 'a' is given twice"));
    CHECK(contains(manifest_error(f, replaced(m, "\"out/b\"", "\"out/a\"")),
                   "takes 'a' and 'b' both write"));
    // The same folder spelt otherwise.
    CHECK(contains(manifest_error(f, replaced(m, "\"out/b\"", "\"out/./x/../a\"")), "both write"));
    // The same folder through a symbolic link, to the folder or above it.
    std::filesystem::create_directories(f.dir.path() / "out" / "a" / "frames");
    std::filesystem::create_directory_symlink(f.dir.path() / "out" / "a", f.dir.path() / "link");
    CHECK(contains(manifest_error(f, replaced(m, "\"out/b\"", "\"link\"")),
                   "(as '" + (f.dir.path() / "out/a/frames").string() + "', the same folder)"));
    std::filesystem::create_directory_symlink(f.dir.path() / "out", f.dir.path() / "up");
    CHECK(contains(manifest_error(f, replaced(m, "\"out/b\"", "\"up/a\"")), "both write"));
    CHECK(contains(manifest_error(f, replaced(m, "\"chunks\"", "\"chunk\"")),
                   "\"chunk\" is not a known key"));
    CHECK(
        contains(manifest_error(f, replaced(m, "\"chunks\": 3", "\"chunks\": 0")), "chunks is 0"));
    CHECK(contains(manifest_error(f, replaced(m, "\"chunks\": 3", "\"chunks\": 1.5")),
                   "chunks is 1.5"));
    CHECK(contains(manifest_error(f, R"({"takes": []})"), "takes is missing or empty"));
    CHECK(contains(manifest_error(f, R"({"chunks": 2})"), "takes is missing or empty"));
    CHECK(contains(manifest_error(f, replaced(m, "\"max_gb\": 2.5", "\"max_gb\": -1")),
                   "cache.max_gb is -1"));
    CHECK(contains(manifest_error(f, replaced(m, "\"max_gb\": 2.5", "\"max_gb\": 0")),
                   "cache.max_gb is 0"));
    CHECK(contains(manifest_error(f, replaced(m, "\"max_gb\"", "\"size_gb\"")),
                   "cache.size_gb is not a known key"));
    CHECK(contains(manifest_error(f, replaced(m, "\"folder\": \"cache\"", "\"folder\": \"\"")),
                   "cache.folder is \"\""));
    CHECK(contains(manifest_error(f, replaced(m, "\"name\": \"a\", ", "")),
                   "takes[0].name is missing"));
    CHECK(contains(manifest_error(f, replaced(m, "\"job\": \"jobs/job.json\", \"frames\"",
                                              "\"job\": \"jobs/none.json\", \"frames\"")),
                   "takes[0].job names '" + normal(f.dir.path() / "jobs" / "none.json")));
    // A take's own unknown key is the job's: named with the take.
    const std::string own =
        manifest_error(f, replaced(m, "\"frames\": \"1-4\"", "\"frame\": \"1\""));
    CHECK(contains(own, "take a"));
    CHECK(contains(own, "\"frame\" is not a known key"));
    // Not JSON, not an object.
    CHECK(contains(manifest_error(f, "{\"takes\": ["), "is not JSON"));
    CHECK(contains(manifest_error(f, "[]"), "is not a JSON object"));
    CHECK(
        contains(message_of<InputError>([&] { pipeline::read_manifest(f.dir.file("none.json")); }),
                 "cannot open the manifest"));
  }

  TEST_CASE("setup cache: listed newest first, pruned oldest first down to the size") {
    ScratchDir cache;
    const fs::path c = cache.path();
    const auto now = fs::file_time_type::clock::now();
    struct Fake {
      const char* name;
      std::size_t bytes;
      int hours_ago;
    };
    const std::string record = R"({"format": "furrow-cache-artifact", "files": []})";
    for (const Fake& a : {Fake{"examples-aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa", 1000, 2},
                          Fake{"target-bbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbb", 2000, 3},
                          Fake{"examples-cccccccccccccccccccccccccccccccc", 3000, 1}}) {
      write_text(c / a.name / "data.bin", std::string(a.bytes, 'x'));
      write_text(c / a.name / "artifact.json", record);
      fs::last_write_time(c / a.name / "artifact.json", now - std::chrono::hours(a.hours_ago));
    }
    // Neither artifacts: no record, a file, a folder not named as the cache names them, one
    // whose record is not the cache's; nor a lock of another program (a mistyped --cache).
    fs::create_directories(c / "examples-norecord");
    write_text(c / "loose-file", "x");
    write_text(c / "my-notes" / "artifact.json", record);
    write_text(c / ("examples-" + std::string(32, '9')) / "artifact.json", R"({"files": []})");
    write_text(c / "Cargo.lock", "version = 3\n");
    fs::last_write_time(c / "Cargo.lock", now - std::chrono::hours(2));

    const auto list = pipeline::list_cache(c.string());
    REQUIRE(list.size() == 3);
    CHECK(list[0].folder == (c / "examples-cccccccccccccccccccccccccccccccc").string());
    CHECK(list[1].folder == (c / "examples-aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa").string());
    CHECK(list[2].folder == (c / "target-bbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbb").string());
    CHECK(list[0].kind == "examples");
    CHECK(list[0].key == std::string(32, 'c'));
    CHECK(list[2].kind == "target");
    CHECK(list[2].key == std::string(32, 'b'));
    CHECK(list[0].bytes == 3000 + record.size());
    CHECK(list[1].bytes == 1000 + record.size());
    CHECK(list[2].bytes == 2000 + record.size());
    CHECK(list[0].days_since_use == doctest::Approx(1.0 / 24).epsilon(0.01));
    CHECK(list[2].days_since_use == doctest::Approx(3.0 / 24).epsilon(0.01));

    // ccc and aaa fit 4500 bytes, bbb (used longest ago) does not.
    const auto r = pipeline::prune_cache(c.string(), 4500);
    CHECK(r.removed == 1);
    CHECK(r.kept == 2);
    CHECK(r.freed_bytes == 2000 + record.size());
    CHECK(r.kept_bytes == 4000 + 2 * record.size());
    CHECK(r.temporaries == 0);
    CHECK(r.stale_locks == 0);
    CHECK_FALSE(fs::exists(c / "target-bbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbb"));
    CHECK(fs::exists(c / "examples-aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa" / "data.bin"));
    CHECK(fs::exists(c / "examples-cccccccccccccccccccccccccccccccc" / "data.bin"));
    CHECK(fs::exists(c / "examples-norecord"));
    CHECK(fs::exists(c / "loose-file"));
    CHECK(fs::exists(c / "my-notes" / "artifact.json"));
    CHECK(fs::exists(c / ("examples-" + std::string(32, '9'))));
    CHECK(fs::exists(c / "Cargo.lock"));

    // Down to nothing but the newest: then to nothing at all.
    CHECK(pipeline::prune_cache(c.string(), 3500).removed == 1);
    CHECK_FALSE(fs::exists(c / "examples-aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"));
    CHECK(pipeline::prune_cache(c.string(), 0).removed == 1);
    CHECK(pipeline::list_cache(c.string()).empty());
  }

  TEST_CASE("setup cache: an artifact whose lock is held is kept over the size") {
    ScratchDir cache;
    const fs::path c = cache.path();
    write_text(c / "target-dddddddddddddddddddddddddddddddd" / "data.bin", std::string(1000, 'x'));
    write_text(c / "target-dddddddddddddddddddddddddddddddd" / "artifact.json",
               R"({"format": "furrow-cache-artifact", "files": []})");
    write_text(c / "target-dddddddddddddddddddddddddddddddd.lock",
               temporary_host() + " " + std::to_string(getpid()) + " 0\n");  // this process
    const auto r = pipeline::prune_cache(c.string(), 10);
    CHECK(r.removed == 0);
    CHECK(r.kept == 1);
    CHECK(r.stale_locks == 0);
    CHECK(fs::exists(c / "target-dddddddddddddddddddddddddddddddd" / "data.bin"));
    CHECK(fs::exists(c / "target-dddddddddddddddddddddddddddddddd.lock"));
  }

  TEST_CASE(
      "setup cache: stale locks and dead processes' temporaries are removed, live ones kept") {
    REQUIRE(pid_is_gone(k_dead_pid));
    ScratchDir cache;
    const fs::path c = cache.path();
    const std::string host = temporary_host(), dead = std::to_string(k_dead_pid);
    write_text(c / "examples-aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa.lock", host + " " + dead + " 0\n");
    write_text(c / "target-eeeeeeeeeeeeeeeeeeeeeeeeeeeeeeee.lock",
               host + " " + std::to_string(getpid()) + " 0\n");
    write_text(c / "target-ffffffffffffffffffffffffffffffff.lock",
               "other-node " + dead + " 0\n");  // cannot be told: kept
    const fs::path temporary =
        c / (".examples-11111111111111111111111111111111.furrow-tmp." + host + "." + dead + ".0");
    write_text(temporary / "detail_smile.exr", "partial");
    const fs::path live_temporary = c / (".examples-22222222222222222222222222222222.furrow-tmp." +
                                         host + "." + std::to_string(getpid()) + ".0");
    write_text(live_temporary / "detail_smile.exr", "partial");

    const auto r = pipeline::prune_cache(c.string(), pipeline::k_default_cache_bytes);
    CHECK(r.stale_locks == 1);
    CHECK(r.temporaries == 1);
    CHECK(r.removed == 0);
    CHECK_FALSE(fs::exists(c / "examples-aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa.lock"));
    CHECK(fs::exists(c / "target-eeeeeeeeeeeeeeeeeeeeeeeeeeeeeeee.lock"));
    CHECK(fs::exists(c / "target-ffffffffffffffffffffffffffffffff.lock"));
    CHECK_FALSE(fs::exists(temporary));
    CHECK(fs::exists(live_temporary));
    // Temporaries are not artifacts.
    CHECK(pipeline::list_cache(c.string()).empty());
  }

  TEST_CASE("default_cache_folder: FURROW_CACHE, then XDG_CACHE_HOME, then HOME") {
    {
      const ScopedEnv cache("FURROW_CACHE", "/somewhere/furrow-cache");
      CHECK(pipeline::default_cache_folder() == "/somewhere/furrow-cache");
    }
    {
      const ScopedEnv cache("FURROW_CACHE", nullptr);
      const ScopedEnv xdg("XDG_CACHE_HOME", "/xdg");
      CHECK(pipeline::default_cache_folder() == (fs::path("/xdg") / "furrow").string());
      {
        const ScopedEnv empty("FURROW_CACHE", "");  // empty: not given
        CHECK(pipeline::default_cache_folder() == (fs::path("/xdg") / "furrow").string());
      }
      const ScopedEnv no_xdg("XDG_CACHE_HOME", nullptr);
      const ScopedEnv home("HOME", "/home/someone");
      CHECK(pipeline::default_cache_folder() ==
            (fs::path("/home/someone") / ".cache" / "furrow").string());
    }
  }

}  // TEST_SUITE("batch")
