#include "furrow/pipeline/job_fingerprint.hpp"

#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <tuple>

#include "furrow/map/content_hash.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

// Raised whenever an artifact's content or the meaning of a fingerprint changes. 2: the own-UV
// maps per UDIM tile, correspondences made like another keep the face's own UVs; 3: the
// resampling into the own UVs keeps its taps on the surface and makes its normals unit; 4: the
// tangent-space maps' padded texels are unit normals; 5: the own-UV maps are the own normals
// turned by the details' rotation resampled from the atlas.
constexpr int k_fingerprint_version = 5;

json head(const char* part) {
  json j;
  j["part"] = part;
  j["format"] = k_fingerprint_version;
  j["furrow"] = FURROW_VERSION;
  return j;
}

json placement(const FacePlacement& p) {
  json j;
  j["landmarks"] = content_hash(p.landmarks);
  j["correspondence"] = content_hash(p.correspondence);
  j["atlas_uvs"] = p.atlas_uvs;
  if (p.place)
    j["place"] = {{"reference", content_hash(p.place->reference)},
                  {"reference_landmarks", content_hash(p.place->reference_landmarks)},
                  {"scale", p.place->scale}};
  j["keep_radius"] = p.keep_radius;
  j["force"] = p.force;
  j["keep_closed_openings"] = p.keep_closed_openings;
  return j;
}

json numerics(const ops::Numerics& n) {
  return {{"storage", int(n.storage)}, {"blur", int(n.blur)}};
}

json face_template(const Job& job) {
  // The built-in template is part of furrow's version, which every fingerprint carries.
  return job.template_path.empty() ? json("built-in face68")
                                   : json(content_hash(job.template_path));
}

json examples_json(const Job& job, const std::string& device) {
  json j = head("examples");
  j["device"] = device;
  j["template"] = face_template(job);
  j["unit_mm"] = job.unit_mm;
  j["neutral"] = content_hash(job.neutral);
  j["neutral_placement"] = placement(job.neutral_placement);
  json e = json::array();
  for (const auto& x : job.expressions)
    e.push_back({{"name", x.name},
                 {"mesh", content_hash(x.mesh)},
                 {"details", content_hash(x.details)},
                 {"coarse", content_hash(x.coarse)}});
  j["expressions"] = e;
  j["coarse_neutral"] = content_hash(job.coarse_neutral);
  j["large_scale"] = {{"mode", int(job.large_scale.mode)},
                      {"bound_degrees", job.large_scale.bound_degrees},
                      {"steps", job.large_scale.steps}};
  j["map_size"] = job.map_size;
  const auto& x = job.extract;
  j["extract"] = {{"sigmas", x.sigmas},
                  {"confidence_threshold", x.confidence_threshold},
                  {"form", int(x.form)},
                  {"follow_stretch", x.follow_stretch},
                  {"numerics", numerics(x.numerics)},
                  {"file_precision", int(x.file_precision)},
                  {"file_compression", int(x.file_compression)},
                  {"file_zip_level", x.file_zip_level}};
  j["feather"] = job.transfer.feather;
  return j;
}

json target_json(const Job& job) {
  json j = head("target");
  j["template"] = face_template(job);
  j["unit_mm"] = job.unit_mm;
  j["mesh"] = content_hash(job.target);
  j["placement"] = placement(job.target_placement);
  if (job.smooth_target)
    j["smooth"] = {{"time", job.smooth_target->first}, {"iterations", job.smooth_target->second}};
  return j;
}

json setup_json(const Job& job, const std::string& device) {
  json j = head("setup");
  j["examples"] = examples_json(job, device);
  j["target"] = target_json(job);
  j["through_atlas"] = job.through_atlas;
  j["sparse_bound_degrees"] = job.transfer_sparse_bound;
  return j;
}

}  // namespace

std::string content_hash(const std::string& path) {
  if (path.empty()) return "";
  static std::mutex mutex;
  static std::map<std::tuple<std::string, std::uintmax_t, long long>, std::string> known;
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  const auto when = ec ? 0 : fs::last_write_time(path, ec).time_since_epoch().count();
  const auto key = std::make_tuple(fs::absolute(path, ec).string(), ec ? 0 : bytes,
                                   static_cast<long long>(when));
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = known.find(key);
    if (it != known.end()) return it->second;
  }
  const std::string h = map::hash_file(path).sha256;
  std::lock_guard<std::mutex> lock(mutex);
  known[key] = h;
  return h;
}

std::string examples_fingerprint(const Job& job, const std::string& device) {
  return examples_json(job, device).dump();
}

std::string target_fingerprint(const Job& job) {
  return target_json(job).dump();
}

std::string setup_fingerprint(const Job& job, const std::string& device) {
  return setup_json(job, device).dump();
}

std::string take_fingerprint(const Job& job) {
  json j = head("take");
  // Neither the device nor the numerics (how the ops run, within their accuracy bound): the
  // examples' numerics as the job file gives them, which the device options do not change.
  Job as_given = job;
  as_given.extract.numerics = ops::Numerics();
  j["setup"] = setup_json(as_given, "");
  const auto& t = job.transfer;
  json regions = json::object();
  for (const auto& [region, weights] : t.region_weights) {
    json w = json::object();
    for (const auto& [name, v] : weights) w[name] = v;
    regions[region] = w;
  }
  j["transfer"] = {{"region_weights", regions}, {"gains", t.gains},     {"mode", int(t.mode)},
                   {"own_size", t.own_size},    {"padding", t.padding}, {"feather", t.feather},
                   {"reference", t.reference}};
  const auto& o = job.output;
  j["output"] = {{"tangent_space", o.tangent_space},  {"green", int(o.green)},
                 {"tangents", int(o.tangents)},       {"previews", o.previews},
                 {"compression", int(o.compression)}, {"zip_level", o.zip_level},
                 {"udim_tiles", t.udim_tiles}};
  return map::sha256_hex(j.dump());
}

}  // namespace furrow::pipeline
