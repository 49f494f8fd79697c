#include "furrow/pipeline/run_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "furrow/error.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/graph/task_graph.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/free_memory.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/smooth.hpp"
#include "furrow/mesh/udim.hpp"
#include "furrow/pipeline/batch.hpp"
#include "furrow/pipeline/detail_file.hpp"
#include "furrow/pipeline/examples.hpp"
#include "furrow/pipeline/job_fingerprint.hpp"
#include "furrow/pipeline/names.hpp"
#include "furrow/pipeline/sparse_details.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;

namespace {
// "1001, 1004".
std::string tile_list(const std::vector<int>& tiles) {
  std::string s;
  for (int t : tiles) s += (s.empty() ? "" : ", ") + std::to_string(t);
  return s;
}

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void say(const JobCallbacks& c, const std::string& text) {
  if (c.log) c.log(text);
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

// SIGTERM (a farm's time limit) or Ctrl-C between the setup's steps: stop before the next.
void stop_if_cancelled(const JobCallbacks& c, const char* before) {
  if (c.cancelled && c.cancelled())
    throw Error(ExitCode::cancelled, std::string("cancelled before ") + before);
}

using graph::HostSpan;
using graph::in_span;
constexpr auto work = HostSpan::Kind::work;

}  // namespace

void check_udim_tiles(const Job& job) {
  if (job.transfer.udim_tiles.empty()) return;
  const std::string named = setting_named(job, "output.udim_tiles", "--udim-tiles");
  const mesh::Mesh target = mesh::read_mesh(job.target);
  // A target without UVs has its maps in furrow's atlas layout, which has no tiles (mesh::
  // udim_tiles would give it {1001}).
  if (!target.has_uvs())
    throw InputError(named + " asks for tiles " + tile_list(job.transfer.udim_tiles) +
                     ", but the target '" + job.target +
                     "' has no UVs: its normal maps are written in furrow's atlas layout, which "
                     "has no UDIM tiles; expected no tile list");
  const std::vector<int> tiles = mesh::udim_tiles(target);
  for (int asked : job.transfer.udim_tiles)
    if (std::find(tiles.begin(), tiles.end(), asked) == tiles.end())
      throw InputError(named + " has " + std::to_string(asked) +
                       ", which is not a UDIM tile of the target '" + job.target +
                       "'; its tiles: " + tile_list(tiles));
}

PreparedJob prepare_job(const ops::Target& target, const Job& job, const JobCallbacks& callbacks,
                        const std::vector<std::vector<mesh::Vec3>>* shapes) {
  PreparedJob p;
  p.face_template = std::make_unique<mesh::FaceTemplate>(
      job.template_path.empty() ? mesh::default_face_template()
                                : mesh::read_face_template(job.template_path));
  const mesh::FaceTemplate& t = *p.face_template;
  validate(job, t);
  const std::string out = job.keep_intermediates ? job.output_folder : std::string();
  if (!job.output_folder.empty()) {
    map::make_output_folder(job.output_folder, "pipeline::prepare_job()");
  }
  const auto names = job.names();

  // 1. The examples in the atlas, and their details (baked and extracted here unless given).
  graph::Executor& ex = target.executor();
  const mesh::Mesh e0 =
      in_span(ex, "read the neutral", work, [&] { return mesh::read_mesh(job.neutral); });
  const auto e0_c = in_span(ex, "correspond the neutral", work, [&] {
    return place_in_atlas(e0, job.neutral, t, job.neutral_placement, {out, "neutral"},
                          callbacks.log);
  });
  stop_if_cancelled(callbacks, "reading the expressions");
  std::vector<mesh::Mesh> meshes;
  for (const auto& e : job.expressions) {
    meshes.push_back(in_span(ex, "read " + e.name, work, [&] { return mesh::read_mesh(e.mesh); }));
    // An expression is the neutral moved: its topology, said here naming both files.
    if (meshes.back().vertex_count() != e0.vertex_count() ||
        meshes.back().triangle_count() != e0.triangle_count())
      throw InputError(setting_named(job, "examples.expressions." + e.name, "-e " + e.name) + " '" +
                       e.mesh + "' has " + std::to_string(meshes.back().vertex_count()) +
                       " vertices and " + std::to_string(meshes.back().triangle_count()) +
                       " triangles; expected the neutral's topology ('" + job.neutral +
                       "': " + std::to_string(e0.vertex_count()) + " and " +
                       std::to_string(e0.triangle_count()) + ")");
  }
  // Coarse meshes given beside the detailed ones: the large scale (docs/method.md 4.1).
  const bool coarse_given = !job.coarse_neutral.empty();
  std::vector<mesh::Mesh> coarse;
  if (coarse_given)
    for (const auto& e : job.expressions) coarse.push_back(mesh::read_mesh(e.coarse));
  const auto given = [&] {
    return given_large_scale(e0, mesh::read_mesh(job.coarse_neutral), names, coarse);
  };
  stop_if_cancelled(callbacks, "the details");
  std::vector<DetailMaps> details;
  ExampleLargeScale large;
  if (job.has_details()) {
    // One host task a file, as many at once as the executor has host threads (decoding an EXR
    // is one thread's work).
    details.resize(job.expressions.size());
    {
      graph::TaskGraph g;
      for (std::size_t i = 0; i < job.expressions.size(); ++i)
        g.host("read the details of " + job.expressions[i].name, [&, i] {
          details[i] = read_detail_maps(job.expressions[i].details, DetailForm::logs);
        });
      const auto stats = ex.run(g);
      stats.wait();
      if (stats.tasks_done != g.size())
        throw Error(ExitCode::cancelled, "cancelled while reading the detail files");
    }
    for (const auto& e : job.expressions) p.detail_files.push_back(e.details);
    check_detail_maps(details, p.detail_files, t);
    if (!job.transfer.gains.empty() && job.transfer.gains.size() != details[0].scale_count())
      throw InputError(setting_named(job, "transfer.gain", "--gain") + " has " +
                       std::to_string(job.transfer.gains.size()) +
                       " values, expected one per scale of the detail files, finest first (" +
                       std::to_string(details[0].scale_count()) + ": '" + p.detail_files[0] + "')");
    // The large scale the detail files were extracted against, all the same one.
    const auto recorded = [&](std::size_t i) {
      const auto it = details[i].attributes.find("furrow.large_scale");
      return it == details[i].attributes.end() ? std::string("none") : it->second;
    };
    for (std::size_t i = 1; i < details.size(); ++i)
      if (recorded(i) != recorded(0))
        throw InputError("'" + p.detail_files[i] + "' was extracted against another large scale (" +
                         recorded(i) + ") than '" + p.detail_files[0] + "' (" + recorded(0) +
                         "); expected detail files extracted together");
    const auto record = LargeScaleRecord::parse(recorded(0), "'" + p.detail_files[0] + "'");
    if (record.kind == LargeScaleRecord::Kind::given && coarse_given)
      large = given();
    else if (coarse_given)
      throw InputError("coarse example meshes are given, but '" + p.detail_files[0] +
                       "' was not extracted against them (furrow.large_scale: " + recorded(0) +
                       "); expected the detail files of those coarse meshes");
    else
      large = in_span(ex, "replay the large scale", work, [&] {
        return replay_large_scale(record, e0, names, meshes, p.detail_files[0]);
      });
    if (record.split())
      say(callbacks,
          "large scale of the examples as the detail files record it: " + record.attribute());
  } else {
    const auto t0 = std::chrono::steady_clock::now();
    mesh::BakeOptions bo;
    bo.size = job.map_size;
    bo.feather = job.transfer.feather;
    // One expression's bake held at a time beside the neutral's (pipeline::bake_and_extract).
    const std::string dir = (fs::path(out) / "details").string();
    if (!out.empty()) fs::create_directories(dir);
    // Each expression's detail file is written as soon as it is made, the whole maps; then the
    // setup holds them by tiles (TransferSources::sparse_bound_degrees), one expression's dense
    // details at a time.
    auto made = [&](std::size_t i, DetailMaps& d, const LargeScaleRecord& record) {
      stop_if_cancelled(callbacks, "the next expression's details");
      const std::string path = path_inside(dir, "detail_" + names[i] + ".exr");
      if (!out.empty()) {
        const HostSpan span(ex, "write the details of " + names[i], work);
        write_detail_maps(path, d, job.extract,
                          {{"furrow.template", t.name},
                           {"furrow.neutral", job.neutral},
                           {"furrow.expression", job.expressions[i].mesh},
                           {"furrow.large_scale", record.attribute()}});
        say(callbacks,
            "details of '" + names[i] + "' (" + std::to_string(job.map_size) + " texels): " + path);
      }
      p.detail_files.push_back(out.empty() ? "the details of '" + names[i] + "'" : path);
      if (job.transfer_sparse_bound >= 0)
        d = in_span(ex, "hold the details of " + names[i] + " by tiles", work,
                    [&] { return sparse_details(std::move(d), job.transfer_sparse_bound); });
    };
    auto extracted = in_span(ex, "extract the details", HostSpan::Kind::stage, [&] {
      return bake_and_extract(
          target, t, e0_c, names, meshes, bo, job.extract,
          [&](double sigma) {
            return coarse_given ? given()
                                : split_examples(e0, e0_c, names, meshes, sigma, job.large_scale,
                                                 callbacks.log);
          },
          made);
    });
    details = std::move(extracted.details);
    large = std::move(extracted.large);
    say(callbacks, "baked and extracted " + std::to_string(names.size()) + " expression(s) in " +
                       seconds(since(t0)));
  }
  p.large_scale = large.record;

  // 2. The target in the atlas; the expressions' shapes transferred onto it.
  stop_if_cancelled(callbacks, "the target");
  mesh::Mesh f = in_span(ex, "read the target", work, [&] { return mesh::read_mesh(job.target); });
  // A target laid out over several UDIM tiles (ICT-FaceKit's head: 1001 to 1007, its eyes,
  // teeth and lashes) gets its own-UV maps per tile (pipeline::write_frame), said once.
  {
    const std::vector<int> tiles = mesh::udim_tiles(f);
    if (tiles.size() > 1)
      say(callbacks,
          "'" + job.target + "' has UVs in " + std::to_string(tiles.size()) + " UDIM tiles (" +
              mesh::udim_span(tiles) +
              "): the own-UV maps are written per tile (normal.TILE.NNNN.exr)" +
              (job.transfer.udim_tiles.empty()
                   ? std::string()
                   : ", of tiles " + tile_list(job.transfer.udim_tiles) + " (output.udim_tiles)"));
  }
  if (job.smooth_target) {
    // A coarse target made here from a detailed face (e.g. a sculpt's rest shape), so that the
    // transferred details are not the target's own.
    const auto [time, iterations] = *job.smooth_target;
    const HostSpan span(ex, "smooth the target", work);
    f.positions = mesh::smooth_shape(f, time, iterations, "'" + job.target + "'");
    f.normals.clear();
    f.triangle_normals.clear();
    if (!out.empty()) {
      const std::string path = (fs::path(out) / "target.smoothed.obj").string();
      mesh::write_obj(path, f, "furrow: " + job.target + " smoothed");
      char buf[64];
      std::snprintf(buf, sizeof buf, "target smoothed (time %g, %d iterations): ", time,
                    iterations);
      say(callbacks, buf + path);
    }
  }
  const auto f_c = in_span(ex, "correspond the target", work, [&] {
    return place_in_atlas(f, job.target, t, job.target_placement, {out, "target"}, callbacks.log);
  });
  stop_if_cancelled(callbacks, "the transfer of the shapes");
  const auto t1 = std::chrono::steady_clock::now();
  // The examples' large scale is what the deformation transfer takes (docs/method.md 4.1).
  TransferSources sources{&t, &large.neutral, &e0_c, {}, &f, &f_c, job.through_atlas};
  // Held as the detail files hold them: half unless the files (read, or written here) are float.
  sources.detail_precision = job.extract.file_precision;
  sources.sparse_bound_degrees = job.transfer_sparse_bound;
  sources.shapes = shapes;
  if (job.has_details())
    sources.detail_precision = std::all_of(details.begin(), details.end(),
                                           [](const DetailMaps& d) { return d.stored_half; })
                                   ? map::Precision::f16
                                   : map::Precision::f32;
  for (std::size_t i = 0; i < names.size(); ++i)
    sources.expressions.push_back(
        {names[i], std::move(details[i]), p.detail_files[i], std::move(large.expressions[i])});
  const map::Precision held = sources.detail_precision;
  const double sources_bound = sources.sparse_bound_degrees;
  p.setup = in_span(ex, "transfer the shapes", work,
                    [&] { return prepare_transfer(std::move(sources)); });
  {
    std::size_t bytes = 0;
    TileCount tiles;
    for (const auto& d : p.setup.details) {
      bytes += d.bytes();
      const TileCount c = tile_count(d);
      tiles.kept += c.kept;
      tiles.total += c.total;
      tiles.dense_bytes += c.dense_bytes;
    }
    char buf[320];
    int n = std::snprintf(
        buf, sizeof buf, "details held: %zu expression(s) x %zu scale(s), %s, %.0f MB",
        p.setup.details.size(),
        p.setup.details.empty() ? std::size_t(0) : p.setup.details[0].scale_count(),
        held == map::Precision::f16 ? "half" : "float", double(bytes) / 1e6);
    if (tiles.total > 0 && n > 0 && std::size_t(n) < sizeof buf)
      std::snprintf(buf + n, sizeof buf - std::size_t(n),
                    " by tiles: %zu of %zu stored (%.0f%%), the rest within %g degrees; dense "
                    "%.0f MB",
                    tiles.kept, tiles.total, 100.0 * double(tiles.kept) / double(tiles.total),
                    sources_bound, double(tiles.dense_bytes) / 1e6);
    say(callbacks, buf);
  }
  if (shapes)
    say(callbacks, std::to_string(names.size()) + " transferred shape(s) from the setup cache");
  else
    say(callbacks, std::to_string(names.size()) + " shape(s) transferred " +
                       (p.setup.shared_topology ? "by the shared topology" : "through the atlas") +
                       " in " + seconds(since(t1)));
  map::return_free_memory();  // the setup's bakes and meshes, before the frames' maps
  return p;
}

LoadedSequence job_sequence(const Job& job, const TransferSetup& setup,
                            const JobCallbacks& callbacks) {
  LoadedSequence source;
  if (!job.fixed_weights.empty() || job.sequence.given() == 0) {
    auto& s = source.sequence;
    s.names = setup.names;
    s.source = "job weights";
    s.frames = {1};
    std::vector<float> w(setup.names.size(), 0.0f);
    for (const auto& [n, v] : job.fixed_weights) {
      const auto it = std::find(setup.names.begin(), setup.names.end(), n);
      if (it == setup.names.end())
        throw InputError(setting_named(job, "sequence.weights." + n, "--weights " + n) +
                         " is not an expression of the examples");
      w[std::size_t(it - setup.names.begin())] = v;
    }
    s.weights = {w};
    // One frame, frame 1: a range that selects another is refused, as a sequence's is.
    if (!job.sequence.frames.empty())
      s = select_frames(
          s, parse_frame_range(job.sequence.frames, setting_named(job, "frames", "--frames")));
  } else {
    source =
        load_sequence(job.sequence, setup, callbacks.log, callbacks.progress, callbacks.cancelled);
  }
  for (const auto& w : source.sequence.warnings) say(callbacks, "warning: " + w);
  return source;
}

PreparedJob prepare_job_cached(const ops::Target& target, const Job& job,
                               const JobCallbacks& callbacks, const RunJobOptions& options) {
  if (options.cache.folder.empty()) return prepare_job(target, job, callbacks);
  Job rewritten = job;
  CachedSetup cached(options.cache, rewritten, options.device, callbacks.log, callbacks.cancelled);
  const auto shapes = cached.shapes();
  PreparedJob p = prepare_job(target, rewritten, callbacks, shapes ? &*shapes : nullptr);
  cached.publish(p.setup.shapes);
  p.setup.binding_folder = cached.binding_folder();
  return p;
}

RenderOptions job_render_options(const Job& job, const RunJobOptions& options) {
  RenderOptions ro;
  ro.transfer = job.transfer;
  ro.output = job.output;
  ro.out_dir = (fs::path(job.output_folder) / job.frames_subfolder).string();
  ro.frames_in_flight = job.frames_in_flight;
  ro.write_steps_at_once = job.write_steps_at_once;
  ro.frame_ops_one_at_a_time = job.frame_ops_one_at_a_time;
  ro.attributes = {{"furrow.command", job.command}, {"furrow.target", job.target}};
  if (!job.file.empty()) ro.attributes["furrow.job"] = job.file;
  if (options.records) ro.settings = take_fingerprint(job);
  ro.overwrite = options.overwrite;
  ro.only = options.only;
  ro.take_frames = options.take_frames;
  return ro;
}

JobResult run_job(const ops::Target& target, const Job& job, const JobCallbacks& callbacks,
                  const RunJobOptions& options) {
  check_udim_tiles(job);
  // A frame range the sequence does not have is said before the setup's minutes.
  if (!job.sequence.frames.empty()) take_frames(job);
  const PreparedJob prepared = in_span(target.executor(), "setup", HostSpan::Kind::stage, [&] {
    return prepare_job_cached(target, job, callbacks, options);
  });
  const LoadedSequence source = in_span(target.executor(), "load the sequence", work, [&] {
    return job_sequence(job, prepared.setup, callbacks);
  });
  const RenderOptions ro = job_render_options(job, options);
  JobResult r;
  r.frames = source.sequence.size();
  r.frames_folder = ro.out_dir;
  r.summary = render_sequence(target, prepared.setup, source, ro,
                              {callbacks.frame_log ? Progress() : callbacks.progress,
                               callbacks.cancelled, callbacks.frame_log});
  r.frames_seconds = r.summary.seconds;
  if (job.output.previews && !job.sheet.empty()) {
    const HostSpan span(target.executor(), "preview sheet");
    r.sheet = (fs::path(job.output_folder) / "sheet.png").string();
    write_transfer_sheet(target, prepared.setup, job.transfer, job.sheet,
                         fs::path(job.target).filename().string(), r.sheet);
    say(callbacks, "preview sheet " + r.sheet);
  }
  return r;
}

std::vector<std::string> render_still(const ops::Target& target, const TransferSetup& setup,
                                      const std::vector<float>& weights,
                                      const RenderOptions& options) {
  graph::Executor& ex = target.executor();
  const auto r = graph::in_span(ex, "the frame", graph::HostSpan::Kind::stage, [&] {
    return transfer_frame(target, setup, weights, options.transfer);
  });
  const graph::HostSpan writing(ex, "write the frame", graph::HostSpan::Kind::work);
  auto output = options.output;
  output.padding = options.transfer.padding;
  output.attributes = options.attributes;
  output.attributes["furrow.version"] = FURROW_VERSION;
  output.attributes["furrow.template"] = setup.face_template->name;
  if (!options.transfer.host_gathers && !options.transfer.reference) output.device = &target;
  auto written = write_frame(options.out_dir, k_still, setup.target, r, output, &setup.skin);
  const auto file = [&](const char* name) { return (fs::path(options.out_dir) / name).string(); };
  map::ExrWriteOptions w;
  w.precision = map::Precision::f16;
  w.compression = output.compression;
  w.zip_level = output.zip_level;
  w.attributes = output.attributes;
  w.attributes["furrow.space"] = "object space, atlas";
  map::write_exr(file("normal_atlas.exr"), r.normal_atlas, w);
  map::write_exr(file("large_scale_atlas.exr"), r.large_scale_atlas, w);
  written.push_back(file("normal_atlas.exr"));
  written.push_back(file("large_scale_atlas.exr"));
  if (!r.normal_own.empty()) {
    // Per UDIM tile as write_frame names them (normal.TILE.png where the target has several).
    const bool tiled = r.udim;
    const auto png = [&](int tile, const map::Map& m) {
      const std::string name =
          tiled ? "normal." + std::to_string(tile) + ".png" : std::string("normal.png");
      map::write_png(file(name.c_str()), m, 8, map::Encoding::normal);
      written.push_back(file(name.c_str()));
    };
    if (r.first_tile || !tiled) png(mesh::k_first_udim, r.normal_own);
    for (const auto& t : r.other_tiles) png(t.tile, t.normal);
  }
  return written;
}

}  // namespace furrow::pipeline
