// Where a sequence comes from (docs/sequences.md): keyframes, weight curves (with a name map),
// or a coarse capture of the target (a mesh per frame, weights fitted per frame and region);
// then smoothed, resampled and cut to a frame range.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "furrow/mesh/face_template.hpp"
#include "furrow/pipeline/callbacks.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline {

struct SequenceInput {
  std::string keyframes, curves, name_map;
  std::string capture;                         // PATTERN with #### or %04d for the frame number
  std::string frames;                          // a frame range (parse_frame_range); empty: all
  double curve_fps = 60, smooth = 0, fps = 0;  // fps 0: the source's

  // How many of keyframes, curves and capture are given; exactly one is expected.
  int given() const;
};

struct LoadedSequence {
  Sequence sequence;
  std::map<int, CaptureFrame> capture;  // per frame, for a capture
  std::vector<double> capture_rms;      // fit residual per frame (mesh units)
};

// `setup`: the transferred expressions (a capture is fitted to them). The caller checks the
// combination of sources; bad files and values are InputErrors naming them. `progress`
// reports capture frames fitted; `cancelled` is asked before each (true: exit code 6).
LoadedSequence load_sequence(const SequenceInput& input, const TransferSetup& setup,
                             const Log& log = {}, const Progress& progress = {},
                             const Cancelled& cancelled = {});

// The regions a sequence's keyframes name are regions of template t: an InputError naming the
// sequence's file, the region and t's regions otherwise (before any frame is made).
void check_sequence_regions(const Sequence& s, const mesh::FaceTemplate& t);

// "frames/f.####.obj" or "frames/f.%04d.obj" with frame 7 -> "frames/f.0007.obj".
std::string frame_path(const std::string& pattern, int frame);
// The frames for which frame_path(pattern, f) exists, increasing.
std::vector<int> frames_on_disk(const std::string& pattern);

// Per input vertex of the target, the template region it is in (-1: outside the atlas).
std::vector<int> vertex_regions(const mesh::Correspondence& c, const mesh::FaceTemplate& t);

}  // namespace furrow::pipeline
