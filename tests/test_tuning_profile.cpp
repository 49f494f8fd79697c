// ops/tuning_profile.hpp: profiles written and read back, the lookup's fallback from the exact
// device to its vendor and type to the built-in defaults, and bad files named in the error.
#include <doctest/doctest.h>

#include <cstdlib>
#include <fstream>

#include "furrow/error.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "test_support.hpp"

namespace ops = furrow::ops;
namespace fmap = furrow::map;
using furrow::InputError;

namespace {

ops::TuningProfile profile(const std::string& device, const std::string& driver,
                           const std::string& date, int tile) {
  ops::TuningProfile p;
  p.key = {"Portable Computing Language", device, driver, "AuthenticAMD", "CPU"};
  p.schedule = {tile, 32, 8};
  p.record = {date, "0.9.0", 2048, 100.0, 80.0};
  return p;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

}  // namespace

TEST_CASE("a profile file keeps schedules and numerics and replaces a device's own entry") {
  furrow::test::ScratchDir dir;
  const std::string path = dir.file("sub/profiles.json");  // the folder is created
  auto a = profile("cpu-a", "3.1", "2026-01-01T00:00:00Z", 1024);
  auto b = profile("cpu-b", "3.1", "2026-01-02T00:00:00Z", 512);
  b.numerics = ops::Numerics{fmap::Precision::f16, ops::BlurAlgorithm::box5};
  ops::write_profile(path, a);
  ops::write_profile(path, b);
  auto read = ops::read_profiles(path);
  REQUIRE(read.size() == 2);
  CHECK(read[0].key.same_device(a.key));
  CHECK(read[0].schedule.tile_size == 1024);
  CHECK(read[0].schedule.work_group_size == 32);
  CHECK(read[0].schedule.texels_per_item == 8);
  CHECK_FALSE(read[0].numerics.has_value());
  CHECK(read[0].record.built_in_ms == 100.0);
  REQUIRE(read[1].numerics.has_value());
  CHECK(read[1].numerics->storage == fmap::Precision::f16);
  CHECK(read[1].numerics->blur == ops::BlurAlgorithm::box5);

  a.schedule.tile_size = 2048;  // tuned again: replaces its own entry, keeps the other
  ops::write_profile(path, a);
  read = ops::read_profiles(path);
  REQUIRE(read.size() == 2);
  CHECK(read[0].schedule.tile_size == 2048);
  CHECK(read[1].key.device == "cpu-b");
}

TEST_CASE("lookup falls back from the exact device to its vendor and type to the built-in") {
  const std::vector<ops::TuningProfile> profiles{
      profile("cpu-a", "3.0", "2026-01-01T00:00:00Z", 256),
      profile("cpu-b", "3.1", "2026-03-01T00:00:00Z", 512),
      profile("cpu-c", "3.1", "2026-02-01T00:00:00Z", 1024),
  };
  auto key = profiles[1].key;
  auto c = ops::find_profile(profiles, key);
  CHECK(c.match == ops::ProfileMatch::exact);
  CHECK(c.profile.schedule.tile_size == 512);

  key.driver = "3.2";  // a new driver of cpu-a's kind: the same device name wins over newer ones
  key.device = "cpu-a";
  c = ops::find_profile(profiles, key);
  CHECK(c.match == ops::ProfileMatch::vendor_and_type);
  CHECK(c.profile.schedule.tile_size == 256);

  key.device = "cpu-new";  // another device of the vendor and type: the latest tuned
  c = ops::find_profile(profiles, key);
  CHECK(c.match == ops::ProfileMatch::vendor_and_type);
  CHECK(c.profile.schedule.tile_size == 512);

  key.type = "GPU";  // nothing of this vendor and type: the built-in defaults
  c = ops::find_profile(profiles, key);
  CHECK(c.match == ops::ProfileMatch::built_in);
  CHECK(c.profile.schedule.tile_size == ops::Schedule{}.tile_size);
  CHECK(c.profile.schedule.texels_per_item == ops::Schedule{}.texels_per_item);
  CHECK_FALSE(c.profile.numerics.has_value());
  CHECK(c.path.empty());
}

TEST_CASE("an absent profile file holds none and a bad one is an InputError naming it") {
  furrow::test::ScratchDir dir;
  CHECK(ops::read_profiles(dir.file("absent.json")).empty());

  const std::string bad = dir.file("bad.json");
  write_text(bad, "{ not json");
  CHECK_THROWS_WITH_AS(ops::read_profiles(bad), doctest::Contains("bad.json"), InputError);
  write_text(bad, R"({"furrow_profiles": 7, "profiles": []})");
  CHECK_THROWS_WITH_AS(ops::read_profiles(bad), doctest::Contains("format 1"), InputError);
  // A format of another type (nlohmann's value() threw its type_error past the reader; found
  // by tests/fuzz, fuzz_tuning_profile).
  write_text(bad, R"({"furrow_profiles": [1], "profiles": []})");
  CHECK_THROWS_WITH_AS(ops::read_profiles(bad), doctest::Contains("format 1"), InputError);
  // A tile size no int holds (nlohmann's get<int>() of it was undefined behaviour).
  write_text(bad, R"({"furrow_profiles": 1, "profiles": [{"platform": "p", "device": "d",
    "driver": "1", "schedule": {"tile_size": 1.4e26, "work_group_size": 64, "texels_per_item": 4}}]})");
  CHECK_THROWS_WITH_AS(ops::read_profiles(bad), doctest::Contains("expected a whole number"),
                       InputError);
  write_text(bad, R"({"furrow_profiles": 1, "profiles": [{"platform": "p", "device": "d",
    "driver": "1", "schedule": {"tile_size": 2048, "work_group_size": 64, "texels_per_item": 3}}]})");
  CHECK_THROWS_WITH_AS(ops::read_profiles(bad), doctest::Contains("texels per work-item 3"),
                       InputError);
  write_text(bad, R"({"furrow_profiles": 1, "profiles": [{"platform": "p", "device": "d"}]})");
  CHECK_THROWS_WITH_AS(ops::read_profiles(bad), doctest::Contains("profile 0"), InputError);
}

TEST_CASE("the profile path follows FURROW_PROFILES, then XDG_CONFIG_HOME") {
  const char* saved = std::getenv("FURROW_PROFILES");
  const std::string restore = saved ? saved : "";
  setenv("FURROW_PROFILES", "off", 1);
  CHECK(ops::profile_path().empty());
  setenv("FURROW_PROFILES", "/tmp/p.json", 1);
  CHECK(ops::profile_path() == "/tmp/p.json");
  unsetenv("FURROW_PROFILES");
  setenv("XDG_CONFIG_HOME", "/tmp/xdg", 1);
  CHECK(ops::profile_path() == "/tmp/xdg/furrow/profiles.json");
  unsetenv("XDG_CONFIG_HOME");
  if (saved) setenv("FURROW_PROFILES", restore.c_str(), 1);
}
