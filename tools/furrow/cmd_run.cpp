// furrow run JOB.json: the whole chain from meshes (or detail maps) to frames, described by one
// job file (docs/jobs.md), paths relative to the job file.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "atlas_source.hpp"
#include "command.hpp"
#include "frame_loop.hpp"
#include "furrow/error.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/smooth.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "results.hpp"
#include "schedule_options.hpp"
#include "sequence_source.hpp"
#include "template_option.hpp"

namespace furrow::tools {
namespace po = boost::program_options;
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

// Reads the job's values with messages that name the job file and the key.
class Job {
 public:
  explicit Job(const std::string& path) : m_path(path), m_dir(fs::path(path).parent_path()) {
    std::ifstream in(path);
    if (!in) throw InputError("cannot open the job file '" + path + "'");
    try {
      m_root = json::parse(in);
    } catch (const json::parse_error& e) {
      throw InputError("'" + path + "' is not JSON (" + e.what() + ")");
    }
    if (!m_root.is_object()) throw InputError("'" + path + "' is not a JSON object");
  }
  const json& root() const { return m_root; }
  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw InputError("'" + m_path + "': " + key + " " + why);
  }
  // Unknown keys are refused, so that a typo does not silently fall back to a default.
  void keys(const json& o, const std::string& where, std::set<std::string> allowed) const {
    if (!o.is_object()) fail(where, "is not an object");
    for (const auto& [k, v] : o.items())
      if (!allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(where.empty() ? "\"" + k + "\"" : where + "." + k,
             "is not a known key (" + list + ")");
      }
  }
  std::string string(const json& o, const std::string& key, const std::string& where) const {
    if (!o.contains(key)) fail(where + "." + key, "is missing");
    if (!o[key].is_string()) fail(where + "." + key, "is " + o[key].dump() + ", expected a string");
    return o[key].get<std::string>();
  }
  // A path resolved against the job file's folder; `must_exist` checks it is there.
  std::string path(const json& o, const std::string& key, const std::string& where,
                   bool must_exist = true) const {
    const fs::path p(string(o, key, where));
    const std::string resolved = (p.is_absolute() ? p : m_dir / p).lexically_normal().string();
    if (must_exist && !fs::exists(resolved))
      fail(where + "." + key, "names '" + resolved + "', which does not exist");
    return resolved;
  }
  std::string resolve(const std::string& p) const {
    return (fs::path(p).is_absolute() ? fs::path(p) : m_dir / p).lexically_normal().string();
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
  const std::string& file() const { return m_path; }

 private:
  std::string m_path;
  fs::path m_dir;
  json m_root;
};

// A face's place in the atlas from the job: landmarks, a correspondence, or landmarks placed
// here from a reference face by ICP (written to `out_dir` for the user to check).
mesh::Correspondence atlas_of(const Job& job, const json& face, const std::string& where,
                              const mesh::Mesh& mesh, const std::string& mesh_path,
                              const mesh::FaceTemplate& t, const std::string& out_dir,
                              const std::string& stem) {
  const int given = int(face.contains("landmarks")) + int(face.contains("correspondence")) +
                    int(face.contains("place_landmarks"));
  if (given != 1)
    job.fail(where,
             "needs exactly one of \"landmarks\", \"correspondence\" and \"place_landmarks\"");
  AtlasSource src;
  if (face.contains("landmarks")) src.landmarks = job.path(face, "landmarks", where);
  if (face.contains("correspondence")) src.like = job.path(face, "correspondence", where);
  if (face.contains("place_landmarks")) {
    const json& p = job.object(face, "place_landmarks", where);
    const std::string w = where + ".place_landmarks";
    job.keys(p, w, {"reference", "reference_landmarks", "scale"});
    const std::string ref_path = job.path(p, "reference", w);
    const std::string ref_landmarks = job.path(p, "reference_landmarks", w);
    const mesh::Mesh reference = mesh::read_mesh(ref_path);
    const mesh::SurfaceLocator ref_locator(reference), face_locator(mesh);
    const auto ref_points =
        mesh::place_on_surface(reference, ref_locator, t, mesh::read_landmarks(ref_landmarks, t),
                               "'" + ref_landmarks + "'");
    const auto start =
        mesh::frontmost_start(ref_points, ref_locator, mesh, job.number(p, "scale", w, 1.0));
    mesh::LandmarkTransferReport report;
    mesh::LandmarkSet placed = mesh::transfer_landmarks(
        reference, ref_points, t, mesh, face_locator, start, mesh::IcpOptions{}, report);
    placed.mesh = mesh_path;
    src.landmarks = (fs::path(out_dir) / (stem + ".landmarks.json")).string();
    mesh::write_landmarks(src.landmarks, placed, t);
    std::fprintf(stderr, "furrow run: placed %s's landmarks from %s (written to %s)\n",
                 stem.c_str(), ref_path.c_str(), src.landmarks.c_str());
  }
  auto c = src.load(mesh, t, mesh_path, "run");
  if (face.contains("landmarks") || face.contains("place_landmarks")) {
    const std::string out = (fs::path(out_dir) / (stem + ".atlas.json")).string();
    mesh::write_correspondence(out, c, t, mesh_path);
  }
  return c;
}

}  // namespace

int cmd_run(const Args& args) {
  po::options_description options("furrow run");
  std::string job_path;
  DeviceOptions dev;
  options.add_options()("job", po::value(&job_path)->required(),
                        "the job file (JSON; docs/jobs.md)");
  dev.add_to(options);
  po::positional_options_description pos;
  pos.add("job", 1);
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow run JOB.json [device options]",
                  "furrow run examples/ict-to-identity000.json"))
    return 0;
  const auto start = std::chrono::steady_clock::now();
  const Job job(job_path);
  const json& root = job.root();
  job.keys(root, "",
           {"template", "unit_mm", "examples", "target", "sequence", "frames", "smooth", "fps",
            "maps", "transfer", "output", "comment"});
  // 1. Everything the job names, checked before any slow work.
  const json& out = job.object(root, "output", "");
  job.keys(out, "output", {"folder", "tangent_space", "green", "previews", "sheet"});
  const std::string out_dir = job.path(out, "folder", "output", false);
  const json& ex = job.object(root, "examples", "");
  job.keys(ex, "examples",
           {"neutral", "landmarks", "correspondence", "place_landmarks", "expressions", "details"});
  const std::string neutral_path = job.path(ex, "neutral", "examples");
  const json& exprs = job.object(ex, "expressions", "examples");
  if (exprs.empty()) job.fail("examples.expressions", "is empty; expected NAME: MESH pairs");
  std::vector<std::string> names, expression_paths, detail_paths;
  for (const auto& [n, v] : exprs.items()) {
    names.push_back(n);
    expression_paths.push_back(job.path(exprs, n, "examples.expressions"));
  }
  if (ex.contains("details")) {
    const json& d = job.object(ex, "details", "examples");
    for (const auto& n : names) detail_paths.push_back(job.path(d, n, "examples.details"));
    for (const auto& [n, v] : d.items())
      if (!exprs.contains(n))
        job.fail("examples.details." + n, "has no mesh in examples.expressions");
  }
  const json& tj = job.object(root, "target", "");
  job.keys(tj, "target", {"mesh", "smooth", "landmarks", "correspondence", "place_landmarks"});
  const std::string target_path = job.path(tj, "mesh", "target");
  const json& sj = job.object(root, "sequence", "");
  job.keys(sj, "sequence", {"keyframes", "curves", "name_map", "fps", "capture", "weights"});
  SequenceSource seq;
  if (sj.contains("keyframes")) seq.keyframes = job.path(sj, "keyframes", "sequence");
  if (sj.contains("curves")) seq.curves = job.path(sj, "curves", "sequence");
  if (sj.contains("name_map")) seq.name_map = job.path(sj, "name_map", "sequence");
  if (sj.contains("capture")) seq.capture = job.resolve(job.string(sj, "capture", "sequence"));
  seq.curve_fps = job.number(sj, "fps", "sequence", seq.curve_fps);
  if (root.contains("frames")) {
    seq.frames = job.string(root, "frames", "");
    try {
      pipeline::parse_frame_range(seq.frames, "frames");
    } catch (const InputError& e) {
      job.fail("frames", std::string("is bad: ") + e.what());
    }
  }
  seq.smooth = job.number(root, "smooth", "", 0);
  seq.fps = job.number(root, "fps", "", 0);
  const double unit_mm = job.number(root, "unit_mm", "", 10);
  if (!(unit_mm > 0)) job.fail("unit_mm", "must be > 0");

  json maps = root.value("maps", json::object());
  job.keys(maps, "maps", {"size", "sigmas", "cancel"});
  const int size = int(job.number(maps, "size", "maps", default_map_size));
  if (size < 64 || size > 16384)
    job.fail("maps.size", "is " + std::to_string(size) + ", expected 64..16384");
  pipeline::ExtractOptions eo;
  if (maps.contains("sigmas")) {
    if (!maps["sigmas"].is_array()) job.fail("maps.sigmas", "is not a list of numbers");
    for (const auto& v : maps["sigmas"]) {
      if (!v.is_number()) job.fail("maps.sigmas", "has " + v.dump() + ", expected numbers");
      eo.sigmas.push_back(v.get<float>());
    }
  }
  if (maps.contains("cancel")) {
    try {
      eo.form = ops::parse_cancel_form(job.string(maps, "cancel", "maps"));
    } catch (const Error& e) {
      job.fail("maps.cancel", e.what());
    }
  }
  json tr = root.value("transfer", json::object());
  job.keys(tr, "transfer",
           {"blend", "gain", "feather_mm", "own_size", "region_weights", "large_scale"});
  bool through_atlas = false;
  if (tr.contains("large_scale")) {
    const std::string v = job.string(tr, "large_scale", "transfer");
    if (v != "auto" && v != "atlas")
      job.fail("transfer.large_scale", "is \"" + v + "\", expected \"auto\" or \"atlas\"");
    through_atlas = v == "atlas";
  }
  FrameLoop loop;
  auto& to = loop.options;
  if (tr.contains("blend")) to.mode = ops::parse_blend_mode(job.string(tr, "blend", "transfer"));
  if (tr.contains("gain")) {
    if (!tr["gain"].is_array()) job.fail("transfer.gain", "is not a list of numbers");
    for (const auto& v : tr["gain"]) {
      if (!v.is_number()) job.fail("transfer.gain", "has " + v.dump() + ", expected numbers");
      to.gains.push_back(v.get<float>());
    }
  }
  to.feather = job.number(tr, "feather_mm", "transfer", 5.0) / unit_mm;
  to.own_size = int(job.number(tr, "own_size", "transfer", 0));
  if (tr.contains("region_weights")) {
    const json& rw = job.object(tr, "region_weights", "transfer");
    for (const auto& [region, per] : rw.items()) {
      if (!per.is_object()) job.fail("transfer.region_weights." + region, "is not an object");
      for (const auto& [n, w] : per.items()) {
        if (std::find(names.begin(), names.end(), n) == names.end())
          job.fail("transfer.region_weights." + region + "." + n,
                   "is not an expression of the examples");
        if (!w.is_number())
          job.fail("transfer.region_weights." + region + "." + n, "is not a number");
        to.region_weights[region][n] = w.get<float>();
      }
    }
  }
  loop.output.tangent_space = job.flag(out, "tangent_space", "output", true);
  if (out.contains("green")) {
    try {
      loop.output.green = mesh::parse_green_axis(job.string(out, "green", "output"));
    } catch (const Error& e) {
      job.fail("output.green", e.what());
    }
  }
  loop.output.previews = job.flag(out, "previews", "output", false);
  std::vector<std::string> sheet = names;
  if (out.contains("sheet")) {
    sheet.clear();
    if (!out["sheet"].is_array()) job.fail("output.sheet", "is not a list of expression names");
    for (const auto& v : out["sheet"]) {
      if (!v.is_string() ||
          std::find(names.begin(), names.end(), v.get<std::string>()) == names.end())
        job.fail("output.sheet",
                 "has " + v.dump() + ", which is not an expression of the examples");
      sheet.push_back(v.get<std::string>());
    }
  }
  std::map<std::string, float> fixed_weights;
  if (sj.contains("weights")) {
    for (const auto& [n, w] : job.object(sj, "weights", "sequence").items()) {
      if (std::find(names.begin(), names.end(), n) == names.end())
        job.fail("sequence.weights." + n, "is not an expression of the examples");
      if (!w.is_number())
        job.fail("sequence.weights." + n, "is " + w.dump() + ", expected a number");
      fixed_weights[n] = w.get<float>();
    }
  }
  const int sources = int(!seq.keyframes.empty()) + int(!seq.curves.empty()) +
                      int(!seq.capture.empty()) + int(sj.contains("weights"));
  if (sources != 1)
    job.fail("sequence",
             "needs exactly one of \"keyframes\", \"curves\", \"capture\" and \"weights\"");

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir))
    throw OutputError("cannot create the output folder '" + out_dir + "'");
  dev.open();
  const ops::Target target(dev.executor());
  eo.numerics = to.numerics = dev.numerics();
  eo.schedule = to.schedule = dev.schedule();
  const mesh::FaceTemplate t =
      load_template(root.contains("template") ? job.path(root, "template", "") : "");
  for (const auto& [region, per] : to.region_weights)
    if (t.region_id(region) < 0)
      job.fail("transfer.region_weights." + region, "is not a region of template '" + t.name + "'");

  // 2. The examples in the atlas, and their details (baked and extracted here unless given).
  std::fprintf(stderr, "furrow run: %s: %zu expression(s) onto %s, on %s\n", job.file().c_str(),
               names.size(), target_path.c_str(), dev.runtime().info().name.c_str());
  const mesh::Mesh e0 = mesh::read_mesh(neutral_path);
  const auto e0_c = atlas_of(job, ex, "examples", e0, neutral_path, t, out_dir, "neutral");
  std::vector<mesh::Mesh> meshes;
  for (const auto& p : expression_paths) meshes.push_back(mesh::read_mesh(p));
  std::vector<pipeline::DetailMaps> details;
  if (!detail_paths.empty()) {
    for (const auto& p : detail_paths) details.push_back(pipeline::read_detail_maps(p));
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    mesh::BakeOptions bo;
    bo.size = size;
    bo.feather = to.feather;
    const auto n = mesh::bake(e0_c, t, bo, "'" + neutral_path + "'");
    const auto s0 = pipeline::build_scales(target, n.normal, &n.support, eo);
    const std::string dir = (fs::path(out_dir) / "details").string();
    fs::create_directories(dir, ec);
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string what = "'" + expression_paths[i] + "'";
      const auto b = mesh::bake(mesh::correspond_like(meshes[i], e0_c, what), t, bo, what);
      const auto si = pipeline::build_scales(target, b.normal, &b.support, eo);
      auto d = pipeline::extract_expression(target, s0, si, eo);
      const std::string path = (fs::path(dir) / ("detail_" + names[i] + ".exr")).string();
      pipeline::write_detail_maps(path, d, eo,
                                  {{"furrow.template", t.name},
                                   {"furrow.neutral", neutral_path},
                                   {"furrow.expression", expression_paths[i]}});
      detail_paths.push_back(path);
      d.attributes["furrow.template"] = t.name;
      d.attributes["furrow.cancel"] = eo.form == ops::CancelForm::frame ? "frame" : "object";
      details.push_back(std::move(d));
      std::fprintf(stderr, "furrow run: details of '%s' (%d texels): %s\n", names[i].c_str(), size,
                   path.c_str());
    }
    std::fprintf(stderr, "furrow run: baked and extracted %zu expression(s) in %.1f s\n",
                 names.size(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  // 3. The target in the atlas; the expressions' shapes transferred onto it.
  mesh::Mesh f = mesh::read_mesh(target_path);
  if (tj.contains("smooth")) {
    // A coarse target made here from a detailed face (e.g. a sculpt's rest shape), so that the
    // transferred details are not the target's own.
    const json& sm = job.object(tj, "smooth", "target");
    job.keys(sm, "target.smooth", {"time", "iterations"});
    const double time = job.number(sm, "time", "target.smooth", 1e-4);
    const int iterations = int(job.number(sm, "iterations", "target.smooth", 10));
    f.positions = mesh::smooth_shape(f, time, iterations, "'" + target_path + "'");
    f.normals.clear();
    f.triangle_normals.clear();
    mesh::write_obj((fs::path(out_dir) / "target.smoothed.obj").string(), f,
                    "furrow run: " + target_path + " smoothed");
    std::fprintf(stderr,
                 "furrow run: target smoothed (time %g, %d iterations): %s/target.smoothed.obj\n",
                 time, iterations, out_dir.c_str());
  }
  const auto f_c = atlas_of(job, tj, "target", f, target_path, t, out_dir, "target");
  const auto t1 = std::chrono::steady_clock::now();
  const auto setup = pipeline::prepare_transfer(names, std::move(details), detail_paths, t, e0,
                                                e0_c, std::move(meshes), f, f_c, through_atlas);
  std::fprintf(stderr, "furrow run: %zu shape(s) transferred %s in %.1f s\n", names.size(),
               setup.shared_topology ? "by the shared topology" : "through the atlas",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  // 4. The sequence, the frames, the sheet.
  SequenceSource::Loaded source;
  if (sj.contains("weights")) {
    auto& s = source.sequence;
    s.names = names;
    s.source = "job weights";
    s.frames = {1};
    std::vector<float> w(names.size(), 0.0f);
    for (const auto& [n, v] : fixed_weights)
      w[std::size_t(std::find(names.begin(), names.end(), n) - names.begin())] = v;
    s.weights = {w};
  } else {
    source = seq.load(setup, "furrow run");
  }
  for (const auto& w : source.sequence.warnings)
    std::fprintf(stderr, "furrow run: warning: %s\n", w.c_str());
  loop.setup = &setup;
  loop.command = "furrow run";
  loop.target_path = target_path;
  loop.out_dir = (fs::path(out_dir) / "frames").string();
  const double frames_seconds = render_frames(target, loop, source);
  if (loop.output.previews && !sheet.empty()) {
    const std::string path = (fs::path(out_dir) / "sheet.png").string();
    write_preview_sheet(target, loop, sheet, path);
    std::fprintf(stderr, "furrow run: preview sheet %s\n", path.c_str());
  }
  std::fprintf(stderr, "furrow run: %zu frame(s) in %s (%.2f s a frame); done in %.1f s\n",
               source.sequence.size(), loop.out_dir.c_str(),
               frames_seconds / double(std::max<std::size_t>(1, source.sequence.size())),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  results().path(out_dir);
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
