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
  // or one after another; the same bytes either way.
  bool write_steps_at_once = true;
};

struct RenderCallbacks {
  Progress progress;    // after each frame
  Cancelled cancelled;  // asked before each frame; true stops with exit code 6 (cancelled)
};

// Writes out_dir/weights.csv and every frame's files; returns the seconds spent on the frames.
// With several devices in the target's executor, frames are spread over them, each frame
// wholly on one (frame i on device i mod D); the files are the same bytes as on one device.
double render_sequence(const ops::Target& target, const TransferSetup& setup,
                       const LoadedSequence& sequence, const RenderOptions& options,
                       const RenderCallbacks& callbacks = {});

// `names`: the expressions to show (at most 8 are drawn); `title`: the sheet's heading (the
// target's file name). Writes a PNG at `path`.
void write_transfer_sheet(const ops::Target& target, const TransferSetup& setup,
                          const TransferOptions& options, const std::vector<std::string>& names,
                          const std::string& title, const std::string& path, int cell = 256);

}  // namespace furrow::pipeline
