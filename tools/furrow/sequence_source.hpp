// Where `furrow animate` and `furrow run` get a sequence: keyframes, weight curves (with a name
// map), or a coarse capture of the target (a mesh per frame, weights fitted); then smoothed,
// resampled and cut to a frame range.
#pragma once

#include <boost/program_options.hpp>
#include <map>
#include <string>
#include <vector>

#include "furrow/mesh/face_template.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::tools {

struct SequenceSource {
  std::string keyframes, curves, name_map, capture, frames;
  double curve_fps = 60, smooth = 0, fps = 0;  // fps 0: the source's

  void add_options(boost::program_options::options_description& options);

  struct Loaded {
    pipeline::Sequence sequence;
    std::map<int, pipeline::CaptureFrame> capture;  // per frame, for a capture
    std::vector<double> capture_rms;                // fit residual per frame (mesh units)
  };
  // `setup`: the transferred expressions (a capture is fitted to them). Throws UsageError for a
  // bad combination of options, InputError naming the file and value for bad files.
  Loaded load(const pipeline::TransferSetup& setup, const std::string& command) const;
};

// "frames/f.####.obj" or "frames/f.%04d.obj" with frame 7 -> "frames/f.0007.obj".
std::string frame_path(const std::string& pattern, int frame);
// The frames for which frame_path(pattern, f) exists, increasing.
std::vector<int> frames_on_disk(const std::string& pattern);

// Per input vertex of the target, the template region it is in (-1: outside the atlas).
std::vector<int> vertex_regions(const mesh::Correspondence& c, const mesh::FaceTemplate& t);

}  // namespace furrow::tools
