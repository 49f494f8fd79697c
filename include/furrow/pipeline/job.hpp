// A job: the whole chain from example meshes (or their detail files) and a target face to
// frames, as one value. Read from a job file (docs/jobs.md) or built from a command's options,
// validated in one place; `furrow run`, `transfer` and `animate` all run one.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/face_placement.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/large_scale.hpp"
#include "furrow/pipeline/sequence_input.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline {

struct ExampleExpressionSource {
  std::string name;
  std::string mesh;     // Ei, of E0's topology
  std::string details;  // its detail file (furrow extract); empty: baked and extracted here
  std::string coarse;   // its coarse mesh beside the detailed one (empty: none given)
};

struct Job {
  std::string file;  // the job file (empty for a job built from options), named in errors
  std::string command = "run";  // furrow.command in the outputs' provenance
  std::string template_path;    // empty: the built-in face68
  double unit_mm = 10;          // millimetres per mesh unit

  std::string neutral;  // E0
  FacePlacement neutral_placement;
  std::vector<ExampleExpressionSource> expressions;
  // The examples' large scale (docs/method.md 4.1): smoothed here (by `large_scale`), or given
  // as coarse meshes, `coarse_neutral` and each expression's `coarse` (keys examples.split and
  // examples.coarse).
  LargeScaleOptions large_scale;
  std::string coarse_neutral;

  std::string target;  // F
  FacePlacement target_placement;
  // A coarse target made from a detailed one (mean curvature flow), so that the details the
  // transfer adds are not the target's own: {time, iterations}.
  std::optional<std::pair<double, int>> smooth_target;

  SequenceInput sequence;
  std::map<std::string, float> fixed_weights;  // one frame at these weights, instead of a sequence

  int map_size = 1024;  // the atlas maps the examples are baked into (docs/cli.md "Map size")
  ExtractOptions extract;
  TransferOptions transfer;  // feather in mesh units
  bool through_atlas = false;

  std::string output_folder;
  std::string frames_subfolder = "frames";  // where the frames go in it ("": the folder itself)
  // Write what the job derives beside the frames: placed landmarks, correspondences, baked
  // details (a job file's run); off where the command line gave those inputs.
  bool keep_intermediates = true;
  FrameOutputOptions output;
  std::vector<std::string> sheet;  // the expressions on the preview sheet
  // Frames computed ahead of the one being written (RenderOptions::frames_in_flight): the
  // command line's --frames-in-flight, not a job-file key (it never changes the files).
  int frames_in_flight = 2;
  // RenderOptions::write_steps_at_once (a benchmark's choice, never a job-file key).
  bool write_steps_at_once = false;
  // RenderOptions::frame_ops_one_at_a_time (a benchmark's choice, never a job-file key).
  bool frame_ops_one_at_a_time = false;
  // transfer.sparse_bound_degrees: the setup holds the details by tiles, a tile whose detail
  // stays within this angle not stored (TransferSources::sparse_bound_degrees; 0: the frames
  // are the bytes of dense details).
  double transfer_sparse_bound = 1e-3;

  std::vector<std::string> names() const;
  // Whether every expression comes with its detail file (nothing to bake).
  bool has_details() const;
};

// Reads and validates a job file: unknown keys are refused, paths are resolved against the
// job file's folder and must exist (the output folder need not), every value is checked.
// Throws InputError naming the file and the key.
Job read_job(const std::string& path);

// One layer of a job put together from several (a batch's take, docs/jobs.md "Batches"): its
// JSON text, the folder its relative paths are resolved against, and where it came from (for
// errors).
struct JobLayer {
  std::string json, folder, source;
};
// The layers merged in order, each over the ones before (RFC 7386 merge patch: objects merge key
// by key, null removes a key, anything else replaces), every path resolved against the folder of
// the layer it was written in; then read and validated as read_job does, errors naming `name`.
Job read_job_layers(const std::vector<JobLayer>& layers, const std::string& name);

// The checks that need the template (region names, those a keyframe file names); InputError
// naming the job file. check_capture_outside_frames(job) too.
void validate(const Job& job, const mesh::FaceTemplate& t);

// A capture in the folder the frames are written to would be overwritten by them (its
// mesh.####.obj by the frames' meshes), and so would any other input there named as a frame's
// file (a target mesh.0003.obj, a weights.csv): InputError naming the job file and key (for a
// job built from options, the input). Inputs are never modified. Checked per take (a batch's
// takes share a setup, not their folders). A job whose command is "transfer" writes a still,
// whose files have no frame number (mesh.obj, normal.exr): those names are checked instead.
void check_capture_outside_frames(const Job& job);

// A setting of `job` as a message names it: "'job.json': key", or, for a job built from a
// command's options (no file), the option that set it ("--gain").
std::string setting_named(const Job& job, const std::string& key, const std::string& option);

}  // namespace furrow::pipeline
