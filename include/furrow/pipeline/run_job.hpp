// Running a job (pipeline/job.hpp): the examples into details (read, or baked and extracted
// here), both faces into the atlas, the expressions' shapes transferred onto the target, the
// sequence loaded, every frame rendered and the preview sheet drawn. `furrow run`, `animate`
// and `transfer` are this with their options mapped onto a Job.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "furrow/ops/target.hpp"
#include "furrow/pipeline/callbacks.hpp"
#include "furrow/pipeline/job.hpp"
#include "furrow/pipeline/render.hpp"
#include "furrow/pipeline/setup_cache.hpp"

namespace furrow::pipeline {

struct JobCallbacks {
  Log log;
  Progress progress;  // frames rendered (and capture frames fitted)
  Cancelled cancelled;
  Log frame_log;  // a line per frame made (RenderCallbacks::log)
};

// How a job's outputs relate to earlier runs: the setup cache, and the frames' records.
struct RunJobOptions {
  SetupCacheOptions cache;  // no folder: none
  // Where the ops run, as the fingerprints name it (job_fingerprint.hpp): results may differ by
  // a rounding between kinds of device.
  std::string device;
  // Frames' records written and complete frames kept (RenderOptions::settings); `overwrite`
  // makes every frame again.
  bool records = false;
  bool overwrite = false;
  std::vector<std::size_t> only;  // RenderOptions::only
  std::vector<int> take_frames;   // RenderOptions::take_frames
};

// What a job's frames are made from; the template is owned here because the setup points to
// it.
struct PreparedJob {
  std::unique_ptr<mesh::FaceTemplate> face_template;
  TransferSetup setup;
  std::vector<std::string> detail_files;  // per expression: given, or written here
  LargeScaleRecord large_scale;           // the examples' large scale the transfer took
};

// Everything up to the frames. With job.output_folder set, details baked here are written to
// its details/ folder and placed landmarks and correspondences beside them. Cancelled
// (callbacks.cancelled) between its steps: exit code 6.
// `shapes`: the expressions' transferred shapes, made before for this job (the setup cache's).
PreparedJob prepare_job(const ops::Target& target, const Job& job,
                        const JobCallbacks& callbacks = {},
                        const std::vector<std::vector<mesh::Vec3>>* shapes = nullptr);

// prepare_job through the setup cache (CachedSetup): what the cache holds is read from it, what
// it lacks is made and published.
PreparedJob prepare_job_cached(const ops::Target& target, const Job& job,
                               const JobCallbacks& callbacks, const RunJobOptions& options);

// The job's frames: its fixed weights as one frame, or its sequence loaded.
LoadedSequence job_sequence(const Job& job, const TransferSetup& setup,
                            const JobCallbacks& callbacks = {});

struct JobResult {
  std::size_t frames = 0;  // in the take
  double frames_seconds = 0;
  RenderSummary summary;
  std::string frames_folder;
  std::string sheet;  // the preview sheet written, or empty
};

// That the job's output.udim_tiles are tiles of its target's UVs: an InputError naming the job,
// the tile and the target's tiles, before any slow work (run_job calls it first).
void check_udim_tiles(const Job& job);

// prepare_job, job_sequence, render_sequence and the sheet (with previews on).
JobResult run_job(const ops::Target& target, const Job& job, const JobCallbacks& callbacks = {},
                  const RunJobOptions& options = {});

// The RenderOptions of a job's frames (its transfer and output options, provenance, folder).
RenderOptions job_render_options(const Job& job, const RunJobOptions& options);

// One frame at `weights` written into `out_dir` like a frame of a sequence but without a frame
// number (normal.exr, normal_ts.exr, mesh.obj, ...), and the atlas maps normal_atlas.exr and
// large_scale_atlas.exr: `furrow transfer`. Returns the files written.
std::vector<std::string> render_still(const ops::Target& target, const TransferSetup& setup,
                                      const std::vector<float>& weights,
                                      const RenderOptions& options);

}  // namespace furrow::pipeline
