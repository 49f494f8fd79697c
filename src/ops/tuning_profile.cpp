#include "furrow/ops/tuning_profile.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../json_known_keys.hpp"
#include "../json_whole_number.hpp"
#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/name_table.hpp"

namespace furrow::ops {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr int kFormat = 1;  // the file's format version, "furrow_profiles"

json to_json(const TuningProfile& p) {
  json j{{"platform", p.key.platform},
         {"device", p.key.device},
         {"driver", p.key.driver},
         {"vendor", p.key.vendor},
         {"type", p.key.type},
         {"schedule",
          {{"tile_size", p.schedule.tile_size},
           {"work_group_size", p.schedule.work_group_size},
           {"texels_per_item", p.schedule.texels_per_item}}},
         {"tuned",
          {{"date", p.record.date},
           {"furrow_version", p.record.furrow_version},
           {"map_size", p.record.map_size},
           {"built_in_ms", p.record.built_in_ms},
           {"tuned_ms", p.record.tuned_ms}}}};
  if (p.numerics)
    j["numerics"] = {{"storage", map::to_string(p.numerics->storage)},
                     {"blur", to_string(p.numerics->blur)}};
  return j;
}

TuningProfile from_json(const json& j, const std::string& path, std::size_t index) {
  const std::string where =
      "ops::read_profiles(): '" + path + "', profile " + std::to_string(index);
  try {
    TuningProfile p;
    p.key.platform = j.at("platform").get<std::string>();
    p.key.device = j.at("device").get<std::string>();
    p.key.driver = j.at("driver").get<std::string>();
    p.key.vendor = j.value("vendor", std::string());
    p.key.type = j.value("type", std::string());
    const json& s = j.at("schedule");
    p.schedule.tile_size = furrow::detail::whole_number<int>(s.at("tile_size"));
    p.schedule.work_group_size = furrow::detail::whole_number<int>(s.at("work_group_size"));
    p.schedule.texels_per_item = furrow::detail::whole_number<int>(s.at("texels_per_item"));
    validate(p.schedule);
    if (j.contains("numerics")) {
      const json& n = j.at("numerics");
      p.numerics = Numerics{map::parse_precision(n.at("storage").get<std::string>()),
                            parse_blur_algorithm(n.at("blur").get<std::string>())};
    }
    if (j.contains("tuned")) {
      const json& t = j.at("tuned");
      p.record.date = t.value("date", std::string());
      p.record.furrow_version = t.value("furrow_version", std::string());
      p.record.map_size = furrow::detail::whole_number_or<int>(t, "map_size", 0);
      p.record.built_in_ms = t.value("built_in_ms", 0.0);
      p.record.tuned_ms = t.value("tuned_ms", 0.0);
    }
    return p;
  } catch (const json::exception& e) {
    throw InputError(where + ": " + e.what() +
                     "; expected platform, device, driver and a schedule of tile_size, "
                     "work_group_size and texels_per_item");
  } catch (const Error& e) {  // a schedule or numerics value out of range
    throw InputError(where + ": " + e.what());
  }
}
}  // namespace

DeviceKey DeviceKey::of(const opencl::DeviceInfo& d) {
  return DeviceKey{d.platform_name, d.name, d.driver_version, d.vendor, d.type};
}

const char* to_string(ProfileMatch m) {
  static constexpr auto k_names =
      name_table<ProfileMatch>("profile match", {{ProfileMatch::exact, "exact"},
                                                 {ProfileMatch::vendor_and_type, "vendor and type"},
                                                 {ProfileMatch::built_in, "built-in"}});
  return k_names.name(m);
}

std::string profile_path() {
  if (const char* p = std::getenv("FURROW_PROFILES"); p && *p)
    return std::string(p) == "off" ? std::string() : std::string(p);
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x)
    return (fs::path(x) / "furrow" / "profiles.json").string();
  if (const char* h = std::getenv("HOME"); h && *h)
    return (fs::path(h) / ".config" / "furrow" / "profiles.json").string();
  return {};
}

std::vector<TuningProfile> read_profiles(const std::string& path) {
  std::error_code ec;
  if (path.empty() || !fs::exists(path, ec)) return {};
  // A folder (FURROW_PROFILES, --profile) would fail inside the JSON parser: said here. Not an
  // input the run may not replace: `furrow tune` writes its profile back.
  if (!fs::is_regular_file(path, ec))
    throw InputError("ops::read_profiles(): '" + path +
                     "' is not a regular file; expected a tuning profile file (JSON)");
  std::ifstream in(path);
  if (!in) throw InputError("ops::read_profiles(): cannot open '" + path + "'");
  json j;
  try {
    j = furrow::detail::parse_json_keys_once(in);
  } catch (const json::exception& e) {
    throw InputError("ops::read_profiles(): '" + path + "' is not JSON (" + e.what() +
                     "); expected a profile file written by furrow tune");
  }
  // Looked at by type first: json::value() throws on a key of another type.
  const auto format = j.is_object() ? j.find("furrow_profiles") : j.end();
  if (!j.is_object() || format == j.end() || !format->is_number_integer() ||
      format->get<long long>() != kFormat || !j.contains("profiles") ||
      !j.at("profiles").is_array())
    throw InputError("ops::read_profiles(): '" + path +
                     "' is not a furrow profile file of format " + std::to_string(kFormat) +
                     "; expected {\"furrow_profiles\": 1, \"profiles\": [...]}");
  std::vector<TuningProfile> out;
  for (std::size_t i = 0; i < j.at("profiles").size(); ++i)
    out.push_back(from_json(j.at("profiles")[i], path, i));
  return out;
}

void write_profile(const std::string& path, const TuningProfile& profile) {
  if (path.empty())
    throw UsageError("ops::write_profile(): no profile file ($FURROW_PROFILES is off)");
  auto profiles = read_profiles(path);
  bool replaced = false;
  for (auto& p : profiles)
    if (p.key.same_device(profile.key)) p = profile, replaced = true;
  if (!replaced) profiles.push_back(profile);
  json j{{"furrow_profiles", kFormat}, {"profiles", json::array()}};
  for (const auto& p : profiles) j["profiles"].push_back(to_json(p));
  std::error_code ec;
  if (const auto dir = fs::path(path).parent_path(); !dir.empty()) fs::create_directories(dir, ec);
  if (ec)
    throw OutputError("ops::write_profile(): cannot create the folder of '" + path +
                      "': " + ec.message());
  map::AtomicFile file(path);
  {
    std::ofstream out(file.temp_path());
    out << j.dump(2) << "\n";
    if (!out) throw OutputError("ops::write_profile(): cannot write '" + file.temp_path() + "'");
  }
  file.commit();
}

ProfileChoice find_profile(const std::vector<TuningProfile>& profiles, const DeviceKey& key) {
  ProfileChoice c;
  c.profile.key = key;
  for (const auto& p : profiles)
    if (p.key.same_device(key)) {
      c.match = ProfileMatch::exact;
      c.profile = p;
      return c;
    }
  const TuningProfile* best = nullptr;
  auto rank = [&](const TuningProfile& p) { return p.key.device == key.device ? 1 : 0; };
  for (const auto& p : profiles) {
    if (p.key.vendor.empty() || p.key.vendor != key.vendor || p.key.type != key.type) continue;
    if (!best || rank(p) > rank(*best) ||
        (rank(p) == rank(*best) && p.record.date > best->record.date))
      best = &p;
  }
  if (best) {
    c.match = ProfileMatch::vendor_and_type;
    c.profile = *best;
  }
  return c;
}

ProfileChoice load_profile(const opencl::DeviceInfo& device) {
  const std::string path = profile_path();
  ProfileChoice c = find_profile(read_profiles(path), DeviceKey::of(device));
  if (c.match != ProfileMatch::built_in) c.path = path;
  return c;
}

}  // namespace furrow::ops
