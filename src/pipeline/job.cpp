#include "furrow/pipeline/job.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "../json_known_keys.hpp"
#include "furrow/error.hpp"
#include "furrow/map/input_file.hpp"
#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/mesh/udim.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/pipeline/names.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "furrow/pipeline/sequence_input.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

std::vector<std::string> Job::names() const {
  std::vector<std::string> out;
  for (const auto& e : expressions) out.push_back(e.name);
  return out;
}

bool Job::has_details() const {
  return !expressions.empty() &&
         std::all_of(expressions.begin(), expressions.end(),
                     [](const ExampleExpressionSource& e) { return !e.details.empty(); });
}

namespace {

// The job file's values, with messages that name the file and the key.
class JobFile {
 public:
  explicit JobFile(const std::string& path) : m_path(path), m_dir(fs::path(path).parent_path()) {
    const std::string why = map::open_input_file_why(path);
    std::ifstream in(path);
    if (!why.empty() || !in)
      throw InputError("cannot open the job file '" + path + "'" + (why.empty() ? "" : ": " + why));
    try {
      m_root = furrow::detail::parse_json_keys_once<json>(in);
    } catch (const json::exception& e) {
      throw InputError("'" + path + "' is not JSON (" + e.what() + ")");
    }
    if (!m_root.is_object()) throw InputError("'" + path + "' is not a JSON object");
  }
  // Layers merged in order (RFC 7386), each value's paths resolved against its own layer's
  // folder.
  JobFile(const std::vector<JobLayer>& layers, const std::string& name)
      : m_path(name), m_dir(layers.empty() ? fs::path() : fs::path(layers.back().folder)) {
    m_root = json::object();
    for (const auto& layer : layers) {
      json patch;
      try {
        patch = furrow::detail::parse_json_keys_once<json>(layer.json);
      } catch (const json::exception& e) {
        throw InputError("'" + layer.source + "' is not JSON (" + e.what() + ")");
      }
      if (!patch.is_object()) throw InputError("'" + layer.source + "' is not a JSON object");
      record_origins(patch, "", layer.folder);
      m_root.merge_patch(patch);
    }
  }
  const json& root() const { return m_root; }
  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw InputError("'" + m_path + "': " + key + " " + why);
  }
  // Unknown keys are refused (json_known_keys.hpp).
  void keys(const json& o, const std::string& where, const std::set<std::string>& allowed) const {
    if (!o.is_object()) fail(where, "is not an object");
    if (const auto u = furrow::detail::unknown_key(o, allowed))
      fail(where.empty() ? "\"" + u->key + "\"" : where + "." + u->key,
           "is not a known key (" + u->known + ")");
  }
  std::string string(const json& o, const std::string& key, const std::string& where) const {
    if (!o.contains(key)) fail(where + "." + key, "is missing");
    if (!o[key].is_string()) fail(where + "." + key, "is " + o[key].dump() + ", expected a string");
    return o[key].get<std::string>();
  }
  // A path resolved against the folder of the file it is written in; `must_exist` checks it is
  // there.
  std::string path(const json& o, const std::string& key, const std::string& where,
                   bool must_exist = true) const {
    const std::string resolved = resolve(string(o, key, where), dotted(where, key));
    std::error_code ec;
    if (must_exist && !fs::exists(resolved, ec))
      fail(dotted(where, key), "names '" + resolved + "', which " +
                                   (ec ? "cannot be used: " + ec.message() : "does not exist"));
    return resolved;
  }
  std::string resolve(const std::string& p, const std::string& key) const {
    const auto origin = m_origins.find(key);
    const fs::path& dir = origin == m_origins.end() ? m_dir : origin->second;
    return (fs::path(p).is_absolute() ? fs::path(p) : dir / p).lexically_normal().string();
  }
  static std::string dotted(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }
  double number(const json& o, const std::string& key, const std::string& where,
                double fallback) const {
    if (!o.contains(key)) return fallback;
    if (!o[key].is_number()) fail(where + "." + key, "is " + o[key].dump() + ", expected a number");
    return o[key].get<double>();
  }
  bool flag(const json& o, const std::string& key, const std::string& where, bool fallback) const {
    if (!o.contains(key)) return fallback;
    if (!o[key].is_boolean())
      fail(where + "." + key, "is " + o[key].dump() + ", expected true or false");
    return o[key].get<bool>();
  }
  const json& object(const json& o, const std::string& key, const std::string& where) const {
    if (!o.contains(key)) fail(where + "." + key, "is missing");
    if (!o[key].is_object()) fail(where + "." + key, "is not an object");
    return o[key];
  }
  std::vector<float> numbers(const json& o, const std::string& key,
                             const std::string& where) const {
    std::vector<float> out;
    if (!o[key].is_array()) fail(where + "." + key, "is not a list of numbers");
    for (const auto& v : o[key]) {
      if (!v.is_number()) fail(where + "." + key, "has " + v.dump() + ", expected numbers");
      out.push_back(v.get<float>());
    }
    return out;
  }

  // A face's place in the atlas: landmarks, a correspondence, or landmarks placed from a
  // reference face by ICP.
  FacePlacement placement(const json& face, const std::string& where) const {
    FacePlacement p;
    if (face.contains("landmarks")) p.landmarks = path(face, "landmarks", where);
    if (face.contains("correspondence")) p.correspondence = path(face, "correspondence", where);
    p.atlas_uvs = flag(face, "atlas_uvs", where, false);
    if (face.contains("place_landmarks")) {
      const json& pl = object(face, "place_landmarks", where);
      const std::string w = where + ".place_landmarks";
      keys(pl, w, {"reference", "reference_landmarks", "scale"});
      p.place =
          FacePlacement::FromReference{path(pl, "reference", w), path(pl, "reference_landmarks", w),
                                       number(pl, "scale", w, 1.0)};
      if (!(p.place->scale > 0)) fail(w + ".scale", "must be > 0");
    }
    if (p.given() != 1)
      fail(where,
           "needs exactly one of \"landmarks\", \"correspondence\", \"atlas_uvs\": true and "
           "\"place_landmarks\"");
    return p;
  }

 private:
  // Each leaf's folder, by its dotted key (a later layer's replacing an earlier one's).
  void record_origins(const json& o, const std::string& where, const std::string& folder) {
    for (const auto& [k, v] : o.items()) {
      const std::string key = dotted(where, k);
      if (v.is_object())
        record_origins(v, key, folder);
      else
        m_origins[key] = folder;
    }
  }
  std::string m_path;
  fs::path m_dir;
  json m_root;
  std::map<std::string, fs::path> m_origins;
};

}  // namespace

namespace {
Job job_from(const JobFile& f, const std::string& path);
}  // namespace

Job read_job(const std::string& path) {
  return job_from(JobFile(path), path);
}

Job read_job_layers(const std::vector<JobLayer>& layers, const std::string& name) {
  return job_from(JobFile(layers, name), name);
}

namespace {

Job job_from(const JobFile& f, const std::string& path) {
  Job job;
  job.file = path;
  const json& root = f.root();
  f.keys(root, "",
         {"template", "unit_mm", "examples", "target", "sequence", "frames", "smooth", "fps",
          "maps", "transfer", "output", "comment"});
  if (root.contains("template")) job.template_path = f.path(root, "template", "");
  job.unit_mm = f.number(root, "unit_mm", "", 10);
  if (!(job.unit_mm > 0)) f.fail("unit_mm", "must be > 0");

  // The examples: meshes, and their details where given.
  const json& ex = f.object(root, "examples", "");
  f.keys(ex, "examples",
         {"neutral", "landmarks", "correspondence", "atlas_uvs", "place_landmarks", "expressions",
          "details", "split", "coarse"});
  job.neutral = f.path(ex, "neutral", "examples");
  job.neutral_placement = f.placement(ex, "examples");
  const json& exprs = f.object(ex, "expressions", "examples");
  if (exprs.empty()) f.fail("examples.expressions", "is empty; expected NAME: MESH pairs");
  for (const auto& [n, v] : exprs.items()) {
    // The name goes into output file names (details/detail_NAME.exr): one safe set.
    const std::string why = unsafe_name_reason(n);
    if (!why.empty()) f.fail("examples.expressions", "has the name \"" + n + "\": " + why);
    job.expressions.push_back({n, f.path(exprs, n, "examples.expressions"), "", ""});
  }
  if (ex.contains("details")) {
    const json& d = f.object(ex, "details", "examples");
    for (auto& e : job.expressions) e.details = f.path(d, e.name, "examples.details");
    for (const auto& [n, v] : d.items())
      if (!exprs.contains(n))
        f.fail("examples.details." + n, "has no mesh in examples.expressions");
  }
  if (ex.contains("split")) {
    const std::string v = f.string(ex, "split", "examples");
    if (v != "auto" && v != "smooth" && v != "off")
      f.fail("examples.split", "is '" + v + "', expected auto, smooth or off");
    job.large_scale.mode = parse_large_scale_mode(v, "examples.split");
  }
  if (ex.contains("coarse")) {
    // Coarse meshes (a capture's tracked meshes) beside the detailed ones: all of them.
    const json& c = f.object(ex, "coarse", "examples");
    job.coarse_neutral = f.path(c, "neutral", "examples.coarse");
    for (auto& e : job.expressions) e.coarse = f.path(c, e.name, "examples.coarse");
    for (const auto& [n, v] : c.items())
      if (n != "neutral" && !exprs.contains(n))
        f.fail("examples.coarse." + n, "has no mesh in examples.expressions");
  }
  const auto names = job.names();
  const auto known = [&](const std::string& n) {
    return std::find(names.begin(), names.end(), n) != names.end();
  };

  // The target.
  const json& tj = f.object(root, "target", "");
  f.keys(tj, "target",
         {"mesh", "smooth", "landmarks", "correspondence", "atlas_uvs", "place_landmarks"});
  job.target = f.path(tj, "mesh", "target");
  job.target_placement = f.placement(tj, "target");
  if (tj.contains("smooth")) {
    const json& sm = f.object(tj, "smooth", "target");
    f.keys(sm, "target.smooth", {"time", "iterations"});
    const double time = f.number(sm, "time", "target.smooth", 1e-4);
    const double iterations = f.number(sm, "iterations", "target.smooth", 10);
    if (!(time > 0)) f.fail("target.smooth.time", "must be > 0");
    if (!(iterations >= 1 && iterations <= 10000 && iterations == double(int(iterations))))
      f.fail("target.smooth.iterations",
             "is " + sm["iterations"].dump() + ", expected a whole number 1..10000");
    job.smooth_target = std::make_pair(time, int(iterations));
  }

  // The sequence.
  const json& sj = f.object(root, "sequence", "");
  f.keys(sj, "sequence", {"keyframes", "curves", "name_map", "fps", "capture", "weights"});
  auto& seq = job.sequence;
  if (sj.contains("keyframes")) seq.keyframes = f.path(sj, "keyframes", "sequence");
  if (sj.contains("curves")) seq.curves = f.path(sj, "curves", "sequence");
  if (sj.contains("name_map")) seq.name_map = f.path(sj, "name_map", "sequence");
  if (sj.contains("capture"))
    seq.capture = f.resolve(f.string(sj, "capture", "sequence"), "sequence.capture");
  seq.curve_fps = f.number(sj, "fps", "sequence", seq.curve_fps);
  if (!(seq.curve_fps > 0)) f.fail("sequence.fps", "must be > 0");
  if (sj.contains("weights")) {
    for (const auto& [n, w] : f.object(sj, "weights", "sequence").items()) {
      if (!known(n)) f.fail("sequence.weights." + n, "is not an expression of the examples");
      if (!w.is_number() || !is_valid_weight(w.get<double>()))
        f.fail("sequence.weights." + n, "is " + w.dump() + ", " + kWeightExpected);
      job.fixed_weights[n] = w.get<float>();
    }
  }
  if (seq.given() + int(sj.contains("weights")) != 1)
    f.fail("sequence",
           "needs exactly one of \"keyframes\", \"curves\", \"capture\" and \"weights\"");
  if (!seq.name_map.empty() && seq.curves.empty())
    f.fail("sequence.name_map", "goes with \"curves\"");
  // The curves' frame rate: keyframes carry their own ("fps" in the keyframe file), a capture
  // is at its frames' rate, and the weights are one frame; there it would be taken for a
  // resampling (the top-level "fps") and change nothing.
  if (sj.contains("fps") && seq.curves.empty())
    f.fail("sequence.fps",
           "goes with \"curves\" (their frame rate); to resample the weights, \"fps\" is at the "
           "top level of the job");
  if (root.contains("frames")) {
    seq.frames = f.string(root, "frames", "");
    try {
      parse_frame_range(seq.frames, "frames");
    } catch (const InputError& e) {
      f.fail("frames", std::string("is bad: ") + e.what());
    }
  }
  seq.smooth = f.number(root, "smooth", "", 0);
  seq.fps = f.number(root, "fps", "", 0);
  if (!(seq.smooth >= 0 && seq.smooth <= k_max_smooth_frames))
    f.fail("smooth", "is " + root["smooth"].dump() + ", expected 0 (none) to " +
                         number_text(k_max_smooth_frames) + " frames");
  if (!(seq.fps >= 0)) f.fail("fps", "must be >= 0");
  if (seq.fps > 0 && !seq.capture.empty())
    f.fail("fps", "resamples weights, and a capture's meshes cannot be resampled");

  // The maps and the transfer.
  const json maps = root.value("maps", json::object());
  f.keys(maps, "maps", {"size", "sigmas", "cancel"});
  const double size = f.number(maps, "size", "maps", job.map_size);
  if (!(size >= 64 && size <= 16384 && size == double(int(size))))
    f.fail("maps.size", "is " + maps["size"].dump() + ", expected a whole number 64..16384");
  job.map_size = int(size);
  if (maps.contains("sigmas")) {
    job.extract.sigmas = f.numbers(maps, "sigmas", "maps");
    // Blur sigmas in texels: positive, increasing, within the map.
    const auto& s = job.extract.sigmas;
    if (s.empty()) f.fail("maps.sigmas", "is [], expected at least one sigma");
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!(s[i] > 0 && s[i] <= float(job.map_size) && (i == 0 || s[i] > s[i - 1])))
        f.fail("maps.sigmas", "is " + maps["sigmas"].dump() +
                                  ", expected increasing sigmas in texels, above 0 and at most "
                                  "maps.size (" +
                                  std::to_string(job.map_size) + ")");
  }
  if (maps.contains("cancel")) {
    try {
      job.extract.form = ops::parse_cancel_form(f.string(maps, "cancel", "maps"));
    } catch (const Error& e) {
      f.fail("maps.cancel", e.what());
    }
  }
  const json tr = root.value("transfer", json::object());
  f.keys(tr, "transfer",
         {"blend", "gain", "feather_mm", "own_size", "region_weights", "large_scale",
          "sparse_bound_degrees"});
  if (tr.contains("large_scale")) {
    const std::string v = f.string(tr, "large_scale", "transfer");
    if (v != "auto" && v != "atlas")
      f.fail("transfer.large_scale", "is \"" + v + "\", expected \"auto\" or \"atlas\"");
    job.through_atlas = v == "atlas";
  }
  auto& to = job.transfer;
  if (tr.contains("blend")) {
    try {
      to.mode = ops::parse_blend_mode(f.string(tr, "blend", "transfer"));
    } catch (const Error& e) {
      f.fail("transfer.blend", e.what());
    }
  }
  if (tr.contains("gain")) {
    to.gains = f.numbers(tr, "gain", "transfer");
    // One gain a scale: a shorter list would leave the last scales at 1 unsaid. Detail files
    // given say their scales; they are checked when read (pipeline::prepare_job).
    const std::size_t scales = job.extract.sigmas.empty() ? default_sigmas(job.map_size).size()
                                                          : job.extract.sigmas.size();
    if (!job.has_details() && to.gains.size() != scales)
      f.fail("transfer.gain", "has " + std::to_string(to.gains.size()) +
                                  " values, expected one per scale, finest first (" +
                                  std::to_string(scales) + ": maps.sigmas)");
  }
  job.transfer_sparse_bound =
      f.number(tr, "sparse_bound_degrees", "transfer", job.transfer_sparse_bound);
  if (!(job.transfer_sparse_bound >= 0 && job.transfer_sparse_bound <= 1))
    f.fail("transfer.sparse_bound_degrees", "must be between 0 and 1 degree");
  const double feather_mm = f.number(tr, "feather_mm", "transfer", 5.0);
  if (!(feather_mm >= 0)) f.fail("transfer.feather_mm", "must be >= 0");
  to.feather = feather_mm / job.unit_mm;
  const double own_size = f.number(tr, "own_size", "transfer", 0);
  if (!(own_size == 0 || (own_size >= 16 && own_size <= 16384)) ||
      own_size != double(int(own_size)))
    f.fail("transfer.own_size",
           "is " + tr["own_size"].dump() + ", expected 0 or a whole number 16..16384");
  to.own_size = int(own_size);
  if (tr.contains("region_weights")) {
    const json& rw = f.object(tr, "region_weights", "transfer");
    for (const auto& [region, per] : rw.items()) {
      if (!per.is_object()) f.fail("transfer.region_weights." + region, "is not an object");
      for (const auto& [n, w] : per.items()) {
        const std::string key = "transfer.region_weights." + region + "." + n;
        if (!known(n)) f.fail(key, "is not an expression of the examples");
        if (!w.is_number()) f.fail(key, "is not a number");
        to.region_weights[region][n] = w.get<float>();
      }
    }
  }

  // The outputs.
  const json& out = f.object(root, "output", "");
  f.keys(out, "output",
         {"folder", "tangent_space", "green", "tangents", "previews", "sheet", "udim_tiles",
          "compression", "zip_level"});
  job.output_folder = f.path(out, "folder", "output", false);
  job.output.tangent_space = f.flag(out, "tangent_space", "output", true);
  if (out.contains("green")) {
    try {
      job.output.green = mesh::parse_green_axis(f.string(out, "green", "output"));
    } catch (const Error& e) {
      f.fail("output.green", e.what());
    }
  }
  if (out.contains("tangents")) {
    try {
      job.output.tangents = parse_tangent_basis(f.string(out, "tangents", "output"));
    } catch (const Error& e) {
      f.fail("output.tangents", e.what());
    }
  }
  // The UDIM tiles written (a list of tile numbers; "all", the default: every tile of the
  // target). Whether the target has them is checked once it is read (pipeline::run_job).
  if (out.contains("udim_tiles")) {
    const json& u = out["udim_tiles"];
    if (u.is_string() && u.get<std::string>() == "all") {
      to.udim_tiles.clear();
    } else {
      if (!u.is_array() || u.empty())
        f.fail("output.udim_tiles",
               "is " + u.dump() + ", expected \"all\" or a list of UDIM tile numbers (1001, ...)");
      for (const auto& v : u) {
        if (!v.is_number_integer() || !mesh::is_udim_tile(v.get<int>()))
          f.fail("output.udim_tiles",
                 "has " + v.dump() + ", expected UDIM tile numbers (1001 to 1999)");
        to.udim_tiles.push_back(v.get<int>());
      }
      std::sort(to.udim_tiles.begin(), to.udim_tiles.end());
      to.udim_tiles.erase(std::unique(to.udim_tiles.begin(), to.udim_tiles.end()),
                          to.udim_tiles.end());
    }
  }
  if (out.contains("compression")) {
    try {
      job.output.compression = frame_compression(f.string(out, "compression", "output"));
    } catch (const Error& e) {
      f.fail("output.compression", e.what());
    }
  }
  if (out.contains("zip_level")) {
    const double level = f.number(out, "zip_level", "output", 0);
    if (!(level >= 1 && level <= 9 && level == double(int(level))))
      f.fail("output.zip_level", "is " + out["zip_level"].dump() + ", expected 1 (fastest) to 9");
    job.output.zip_level = int(level);
    try {
      check_frame_zip_level(job.output.zip_level, job.output.compression);
    } catch (const Error& e) {
      f.fail("output.zip_level", e.what());
    }
  }
  // Previews are off unless asked for, as on the command line (docs/cli.md).
  job.output.previews = f.flag(out, "previews", "output", false);
  job.sheet = names;
  if (out.contains("sheet")) {
    job.sheet.clear();
    if (!out["sheet"].is_array()) f.fail("output.sheet", "is not a list of expression names");
    for (const auto& v : out["sheet"]) {
      if (!v.is_string() || !known(v.get<std::string>()))
        f.fail("output.sheet", "has " + v.dump() + ", which is not an expression of the examples");
      job.sheet.push_back(v.get<std::string>());
    }
  }
  return job;
}

}  // namespace

std::string setting_named(const Job& job, const std::string& key, const std::string& option) {
  return job.file.empty() ? option : "'" + job.file + "': " + key;
}

void validate(const Job& job, const mesh::FaceTemplate& t) {
  for (const auto& [region, per] : job.transfer.region_weights)
    if (t.regions_named(region).empty())
      throw InputError(
          setting_named(job, "transfer.region_weights." + region, "--region-weight " + region) +
          " is not a region of template '" + t.name + "'; its regions: " + mesh::region_list(t));
  // A keyframe file is read once here too (it is small), so that its mistakes are said before
  // the setup's minutes, not after them.
  if (!job.sequence.keyframes.empty())
    check_sequence_regions(read_keyframes(job.sequence.keyframes, job.names()), t);
  check_capture_outside_frames(job);
}

namespace {

// An input in errors: its job file and key, or, for a job built from a command's options, what
// it is.
std::string input_named(const Job& job, const std::string& key, const std::string& what,
                        const std::string& path) {
  return setting_named(job, key, what) + " '" + path + "'";
}

// Whether a file of this name in the frames folder is one a take writes there: a frame's map,
// mesh, preview or record (normal.0001.exr, normal.1001.0001.exr, mesh.-0003.obj,
// frame.0001.json), or weights.csv. A still (furrow transfer) writes its files without a frame
// number (normal.exr, normal_ts.1002.exr, mesh.obj, normal_atlas.exr, normal.png, sheet.png).
bool named_as_frame_output(const std::string& name, bool still) {
  static const std::regex frame_file(
      "(normal|normal_ts|normal_atlas|mesh|shaded|shaded_atlas|frame)(\\.[0-9]+)?\\.-?[0-9]+\\."
      "(exr|obj|png|json)");
  static const std::regex still_file(
      "(normal|normal_ts|normal_atlas|large_scale_atlas|mesh|shaded|shaded_atlas)(\\.[0-9]+)?\\."
      "(exr|obj|png)");
  if (still) return name == "sheet.png" || std::regex_match(name, still_file);
  return name == "weights.csv" || std::regex_match(name, frame_file);
}

}  // namespace

void check_capture_outside_frames(const Job& job) {
  if (job.output_folder.empty()) return;
  const bool still = job.command == "transfer";
  const std::string folder_is =
      still ? "in the output folder" : "in the folder the frames are written to";
  std::error_code ec;
  const auto folder_of = [&](const std::string& path) {
    return std::filesystem::weakly_canonical(
        std::filesystem::absolute(std::filesystem::path(path)).parent_path(), ec);
  };
  const auto frames_folder = std::filesystem::weakly_canonical(
      std::filesystem::absolute(std::filesystem::path(job.output_folder) / job.frames_subfolder),
      ec);
  if (!job.sequence.capture.empty() && folder_of(job.sequence.capture) == frames_folder)
    throw InputError(input_named(job, "sequence.capture", "the capture", job.sequence.capture) +
                     " is in the folder the frames are written to ('" + frames_folder.string() +
                     "'), whose files would replace the capture's; expected a capture outside "
                     "it");
  // Any other input named as a file the frames write there (a target mesh.0003.obj in the
  // frames folder) would be replaced by a frame's: refused before any work, rather than when
  // that frame is written (map/atomic_file.hpp's guard, exit 5).
  std::vector<std::pair<std::string, std::pair<std::string, std::string>>> inputs{
      {job.neutral, {"examples.neutral", "the neutral"}},
      {job.coarse_neutral, {"examples.coarse", "the coarse neutral"}},
      {job.target, {"target.mesh", "the target mesh"}},
      {job.template_path, {"template", "the template"}},
      {job.sequence.curves, {"sequence.curves", "the curves"}},
      {job.sequence.keyframes, {"sequence.keyframes", "the keyframes"}},
      {job.sequence.name_map, {"sequence.name_map", "the name map"}}};
  for (const auto* p : {&job.neutral_placement, &job.target_placement}) {
    const std::string face = p == &job.neutral_placement ? "examples" : "target";
    inputs.push_back({p->landmarks, {face + ".landmarks", "the landmarks"}});
    inputs.push_back({p->correspondence, {face + ".correspondence", "the correspondence"}});
    if (p->place) {
      inputs.push_back({p->place->reference, {face + ".reference", "the reference face"}});
      inputs.push_back({p->place->reference_landmarks,
                        {face + ".reference_landmarks", "the reference landmarks"}});
    }
  }
  for (const auto& e : job.expressions) {
    inputs.push_back({e.mesh, {"examples.expressions." + e.name, "the mesh of '" + e.name + "'"}});
    inputs.push_back(
        {e.details, {"examples.details." + e.name, "the details of '" + e.name + "'"}});
    inputs.push_back(
        {e.coarse, {"examples.coarse." + e.name, "the coarse mesh of '" + e.name + "'"}});
  }
  for (const auto& [path, named] : inputs)
    if (!path.empty() && folder_of(path) == frames_folder &&
        named_as_frame_output(std::filesystem::path(path).filename().string(), still))
      throw InputError(input_named(job, named.first, named.second, path) + " is " + folder_is +
                       " ('" + frames_folder.string() + "') under a name " +
                       (still ? "an output" : "a frame's file") +
                       " takes, which would replace it; expected it elsewhere or under another "
                       "name");
}

}  // namespace furrow::pipeline
