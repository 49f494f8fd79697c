// Rendering a sequence: every frame transferred onto the target and written (normal maps,
// tangent-space maps, meshes, previews), with progress and cancellation; and the preview sheet
// that shows per expression the large-scale deformation only next to the transfer, with each
// scale's detail angle as a heat map.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "furrow/ops/target.hpp"
#include "furrow/pipeline/callbacks.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/sequence_input.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline {

struct RenderOptions {
  TransferOptions transfer;
  FrameOutputOptions output;
  std::string out_dir;  // created if missing
  // Provenance written into every frame's files beside furrow.version, furrow.sequence,
  // furrow.frame and furrow.template (e.g. furrow.command, furrow.target).
  std::map<std::string, std::string> attributes;
  // Frames computed ahead of the one being written (each holds its maps until written): 1
  // computes and writes each frame in turn; 2 lets the next frame's compute overlap this
  // frame's writing. The files are the same bytes for any value.
  int frames_in_flight = 2;
  // A frame's files written at once, as host tasks of one graph (FrameOutputOptions::executor),
  // or one after another (each EXR still compressed by OpenEXR's threads); the same bytes
  // either way. One after another by default: on 2 cores the files written at once contend
  // with the next frame's compute and its kernels (a 4096 frame 3.59 s against 3.31 s, a 1024
  // frame 794 against 733 ms; furrow_bench_pipeline / furrow_bench_take --writes-at-once).
  bool write_steps_at_once = false;
  // A frame's compute as its ops one call at a time (transfer_frame, then prepare_frame: a
  // graph of their own each, host maps between) rather than one graph
  // (pipeline/frame_graph.hpp): the same bytes, the A/B of benchmarks (furrow_bench_take
  // --ops-one-at-a-time).
  bool frame_ops_one_at_a_time = false;
  // Resumable takes (pipeline/frame_record.hpp, docs/jobs.md "Resuming"): with `settings` (the
  // take's fingerprint) set, each frame's record is written once its files are, a frame whose
  // record is complete for these settings and weights is kept rather than made again (unless
  // `overwrite`), and weights.csv is gathered from the records once every frame of the take has
  // one. Empty: no records, weights.csv written at once (a demo, a test).
  std::string settings;
  bool overwrite = false;
  // The indices into the sequence of the frames to make (a chunk of a batch); empty: all.
  std::vector<std::size_t> only;
  // The frames of the whole take, where the sequence given is only some of them (`furrow run
  // --frames`, a capture's chunk): weights.csv is gathered from their records once every one
  // is complete, never from a part. Empty: the sequence's frames.
  std::vector<int> take_frames;
};

struct RenderSummary {
  double seconds = 0;             // spent on the frames made
  std::size_t made = 0;           // frames computed and written
  std::size_t kept = 0;           // frames complete from an earlier run, not made again
  std::size_t redone = 0;         // of `made`: had a record that was damaged or of other settings
  bool weights_gathered = false;  // weights.csv written (every frame of the take complete)
};

struct RenderCallbacks {
  Progress progress;    // after each frame
  Cancelled cancelled;  // asked before each frame; true stops with exit code 6 (cancelled)
  Log log;              // a line per frame made or made again, and the frames kept
};

// Writes out_dir/weights.csv and every frame's files (those of options.only, and with records,
// those not complete already).
// With several devices in the target's executor, frames are spread over them, each frame
// wholly on one (frame i on device i mod D); the files are the same bytes as on one device.
RenderSummary render_sequence(const ops::Target& target, const TransferSetup& setup,
                              const LoadedSequence& sequence, const RenderOptions& options,
                              const RenderCallbacks& callbacks = {});

// Increasing frame numbers as runs: {1, 2, 3, 7, 9, 10} -> "1-3, 7, 9-10".
std::string frame_list_text(const std::vector<int>& frames);

// `names`: the expressions to show (at most 8 are drawn); `title`: the sheet's heading (the
// target's file name). Writes a PNG at `path`.
void write_transfer_sheet(const ops::Target& target, const TransferSetup& setup,
                          const TransferOptions& options, const std::vector<std::string>& names,
                          const std::string& title, const std::string& path, int cell = 256);

}  // namespace furrow::pipeline
