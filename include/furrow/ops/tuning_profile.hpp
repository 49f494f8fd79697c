// Tuning profiles: the schedule (and, when the user tuned them, the numerics) that `furrow tune`
// measured best for one OpenCL device, kept in a JSON file that every command reads.
//
// A profile is keyed by platform name, device name and driver version (a new driver may want
// another schedule, so it is another key). Lookup falls back from that exact device to a
// profile of the same vendor and device type (another driver, or a sibling card), then to the
// built-in defaults (ops::Schedule{}, ops::Numerics{}).
//
// The file: $FURROW_PROFILES when set ("off": none is read or written), else
// $XDG_CONFIG_HOME/furrow/profiles.json, else ~/.config/furrow/profiles.json.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "furrow/opencl/device.hpp"
#include "furrow/ops/op_options.hpp"

namespace furrow::ops {

struct DeviceKey {
  std::string platform, device, driver;  // the exact key
  std::string vendor, type;              // the fallback key ("CPU", "GPU", ...)
  static DeviceKey of(const opencl::DeviceInfo& info);
  bool same_device(const DeviceKey& o) const {
    return platform == o.platform && device == o.device && driver == o.driver;
  }
};

// What the tuner measured, kept with the profile so that `furrow devices` can say it.
struct TuningRecord {
  std::string date;            // ISO 8601, UTC
  std::string furrow_version;  // of the furrow that tuned
  int map_size = 0;            // the tuning workload's map, texels a side
  double built_in_ms = 0;      // the workload with the built-in schedule (and numerics)
  double tuned_ms = 0;         // with this profile's
};

struct TuningProfile {
  DeviceKey key;
  Schedule schedule;
  std::optional<Numerics> numerics;  // only when the user asked `furrow tune --numerics`
  TuningRecord record;
};

enum class ProfileMatch {
  exact,            // same platform, device and driver
  vendor_and_type,  // another device or driver of the same vendor and type
  built_in,         // no profile applies: the built-in defaults
};
const char* to_string(ProfileMatch m);

struct ProfileChoice {
  ProfileMatch match = ProfileMatch::built_in;
  TuningProfile profile;  // for built_in: the defaults, keyed by the device asked for
  std::string path;       // the file it came from (empty for built_in)
};

// The profile file's path as described above; empty when $FURROW_PROFILES is "off".
std::string profile_path();

// Every profile in `path`; an absent file holds none. Throws InputError naming the file and what
// is wrong (not JSON, an unknown format version, a bad schedule or numerics value).
std::vector<TuningProfile> read_profiles(const std::string& path);

// Adds `profile` to the file at `path`, replacing one with the same exact key; the folder is
// created, the file written to a temporary name and renamed into place (OutputError on failure).
void write_profile(const std::string& path, const TuningProfile& profile);

// The profile for `key` among `profiles` (exact first, then vendor and type; among several of
// the same vendor and type, one of the same device name first, else the latest tuned).
ProfileChoice find_profile(const std::vector<TuningProfile>& profiles, const DeviceKey& key);

// find_profile() over the profiles in profile_path() (none when it is off or absent).
ProfileChoice load_profile(const opencl::DeviceInfo& device);

}  // namespace furrow::ops
