#include "furrow/pipeline/frame_record.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "../json_whole_number.hpp"
#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/content_hash.hpp"
#include "furrow/pipeline/frame_output.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

std::string frame_record_path(const std::string& dir, int frame) {
  return (fs::path(dir) / (frame_file_stem("frame", frame) + ".json")).string();
}

void write_frame_record(const std::string& dir, FrameRecord r,
                        const std::vector<std::string>& files) {
  r.files.clear();
  for (const auto& f : files) {
    const auto h = map::hash_file(f);
    r.files.push_back({fs::path(f).filename().string(), h.bytes, h.sha256});
  }
  json j;
  j["format"] = "furrow-frame";
  j["version"] = 1;
  j["frame"] = r.frame;
  j["settings"] = r.settings;
  j["seconds"] = r.seconds;
  j["names"] = r.names;
  j["weights"] = r.weights;
  if (!r.regions.empty()) {
    j["regions"] = r.regions;
    j["region_weights"] = r.region_weights;
  }
  json list = json::array();
  for (const auto& f : r.files)
    list.push_back({{"name", f.name}, {"bytes", f.bytes}, {"sha256", f.sha256}});
  j["files"] = list;
  const std::string path = frame_record_path(dir, r.frame);
  map::AtomicFile file(path);
  {
    std::ofstream out(file.temp_path());
    out << j.dump(1) << "\n";
    out.flush();
    if (!out) throw OutputError("pipeline::write_frame_record(): cannot write '" + path + "'");
  }
  file.commit();
}

bool read_frame_record(const std::string& dir, int frame, FrameRecord& r) {
  std::ifstream in(frame_record_path(dir, frame));
  if (!in) return false;
  try {
    const auto j = nlohmann::json::parse(in);
    if (j.value("format", "") != "furrow-frame" || !j.contains("frame") ||
        furrow::detail::whole_number_or<int>(j, "version", 0) != 1 ||
        furrow::detail::whole_number<int>(j["frame"]) != frame)
      return false;
    r = FrameRecord();
    r.frame = frame;
    r.settings = j.at("settings").get<std::string>();
    r.seconds = j.value("seconds", 0.0);
    r.names = j.at("names").get<std::vector<std::string>>();
    // Weights as the sequences bound them (|w| <= kMaxWeight): never a float out of range.
    const auto weight = [](double w) {
      if (!is_valid_weight(w)) throw std::range_error("weight");
      return float(w);
    };
    for (double w : j.at("weights").get<std::vector<double>>()) r.weights.push_back(weight(w));
    if (j.contains("regions")) {
      r.regions = j.at("regions").get<std::vector<std::string>>();
      for (const auto& row : j.at("region_weights").get<std::vector<std::vector<double>>>()) {
        r.region_weights.emplace_back();
        for (double w : row) r.region_weights.back().push_back(weight(w));
      }
    }
    for (const auto& f : j.at("files"))
      r.files.push_back({f.at("name").get<std::string>(), f.at("bytes").get<std::uint64_t>(),
                         f.at("sha256").get<std::string>()});
    return true;
  } catch (const json::exception&) {
    return false;  // a record that is not one: the frame is made again
  } catch (const std::range_error&) {
    return false;  // a weight no sequence gives
  }
}

FrameCheck check_frame(const std::string& dir, int frame, const std::string& settings,
                       bool hash_files) {
  FrameRecord r;
  if (!read_frame_record(dir, frame, r)) {
    // Made again either way; the log says why where something of the frame is there.
    const std::string record = frame_record_path(dir, frame);
    std::error_code ec;
    if (fs::exists(record, ec))
      return {FrameState::damaged,
              "its record " + fs::path(record).filename().string() + " cannot be read"};
    const std::string mesh = frame_file_stem("mesh", frame) + ".obj";
    if (fs::exists(fs::path(dir) / mesh, ec))
      return {FrameState::damaged, mesh + " is there but the frame has no record"};
    return {FrameState::missing, ""};
  }
  if (r.settings != settings)
    return {FrameState::other_settings, "its record names other settings or weights"};
  for (const auto& f : r.files) {
    const std::string path = (fs::path(dir) / f.name).string();
    std::error_code ec;
    const auto bytes = fs::file_size(path, ec);
    if (ec) return {FrameState::damaged, f.name + " is missing"};
    if (bytes != f.bytes)
      return {FrameState::damaged, f.name + " has " + std::to_string(bytes) +
                                       " bytes, its record " + std::to_string(f.bytes)};
    if (hash_files) {
      try {
        if (map::hash_file(path).sha256 != f.sha256)
          return {FrameState::damaged, f.name + " does not have its recorded SHA-256"};
      } catch (const InputError&) {
        return {FrameState::damaged, f.name + " cannot be read"};
      }
    }
  }
  return {FrameState::complete, ""};
}

std::string frame_settings(const std::string& take_settings, const Sequence& s, std::size_t i,
                           const std::string& extra) {
  json j;
  j["take"] = take_settings;
  j["frame"] = s.frames[i];
  j["names"] = s.names;
  j["weights"] = s.weights[i];
  if (i < s.region_weights.size()) {
    j["regions"] = s.regions;
    j["region_weights"] = s.region_weights[i];
  }
  if (!extra.empty()) j["extra"] = extra;
  return map::sha256_hex(j.dump());
}

bool gather_weights(const std::string& dir, const std::vector<int>& frames) {
  Sequence s;
  for (int f : frames) {
    FrameRecord r;
    if (!read_frame_record(dir, f, r)) return false;
    if (s.frames.empty()) {
      s.names = r.names;
      s.regions = r.regions;
    } else if (r.names != s.names || r.regions != s.regions) {
      return false;  // records of other expressions: not one take's (made again on resume)
    }
    s.frames.push_back(f);
    s.weights.push_back(r.weights);
    if (!r.regions.empty()) s.region_weights.push_back(r.region_weights);
  }
  if (s.region_weights.size() != s.frames.size()) s.region_weights.clear();
  write_weights_csv((fs::path(dir) / "weights.csv").string(), s);
  return true;
}

}  // namespace furrow::pipeline
