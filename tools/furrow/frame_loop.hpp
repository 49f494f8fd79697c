// The per-frame loop `furrow animate` and `furrow run` share (transfer, write, progress), and
// the preview sheet: per expression, the large-scale deformation only next to the transfer,
// with the detail angle of each scale as a heat map.
#pragma once

#include <string>
#include <vector>

#include "furrow/ops/target.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/transfer.hpp"
#include "sequence_source.hpp"

namespace furrow::tools {

struct FrameLoop {
  const pipeline::TransferSetup* setup = nullptr;
  pipeline::TransferOptions options;
  pipeline::FrameOutputOptions output;
  std::string command, target_path, out_dir;
};

// Writes weights.csv and every frame's files; returns the seconds spent on the frames.
double render_frames(const ops::Target& target, const FrameLoop& loop,
                     const SequenceSource::Loaded& source);

// `names`: the expressions to show (at most 8 are drawn). Writes a PNG at `path`.
void write_preview_sheet(const ops::Target& target, const FrameLoop& loop,
                         const std::vector<std::string>& names, const std::string& path,
                         int cell = 256);

}  // namespace furrow::tools
