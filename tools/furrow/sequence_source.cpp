#include "sequence_source.hpp"

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/pipeline/sequence.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

void SequenceSource::add_options(po::options_description& o) {
  o.add_options()                                                                              //
      ("keyframes", po::value(&input.keyframes), "a keyframe file (JSON; docs/sequences.md)")  //
      ("curves", po::value(&input.curves),
       "weight curves (CSV with a header of names, e.g. a Live Link Face export)")  //
      ("name-map", po::value(&input.name_map),
       "with --curves: column name -> expression(s) (JSON; docs/sequences.md)")  //
      ("curve-fps",
       po::value(&input.curve_fps)->default_value(input.curve_fps, shown(input.curve_fps)),
       "with --curves: the curves' frame rate")  //
      ("capture", po::value(&input.capture),
       "a coarse capture of the target, one mesh per frame: PATTERN with #### or %04d for the "
       "frame number; weights are fitted per frame and region")  //
      ("frames", frame_range_value(&input.frames),
       "the frames to make: 1-100, 1-100x2, 1,5,9-12 (default: all)")  //
      ("smooth", po::value(&input.smooth)->default_value(input.smooth, shown(input.smooth)),
       "temporal smoothing of the weights: Gaussian sigma in frames (0: none)")  //
      ("fps", po::value(&input.fps)->default_value(input.fps, shown(input.fps)),
       "resample the weights to this frame rate (0: keep the source's)");
}

pipeline::SequenceInput SequenceSource::checked() const {
  if (input.given() != 1)
    throw UsageError("give exactly one of --keyframes, --curves and --capture");
  if (!input.name_map.empty() && input.curves.empty())
    throw UsageError("--name-map goes with --curves");
  if (!(input.smooth >= 0 && input.smooth <= pipeline::k_max_smooth_frames))
    throw UsageError("--smooth " + number_text(input.smooth) + ": expected 0 (none) to " +
                     number_text(pipeline::k_max_smooth_frames) + " frames");
  if (!(input.fps >= 0)) throw UsageError("--fps " + number_text(input.fps) + ": expected >= 0");
  if (!(input.curve_fps > 0)) throw UsageError("--curve-fps must be > 0");
  // The curves' frame rate: keyframes carry their own, a capture is at its frames' rate.
  if (input.curves.empty() && input.curve_fps != pipeline::SequenceInput{}.curve_fps)
    throw UsageError("--curve-fps goes with --curves (their frame rate); --fps resamples weights");
  if (input.fps > 0 && !input.capture.empty())
    throw UsageError(
        "--fps resamples weights, and a capture's meshes cannot be resampled; give the capture at "
        "the frame rate wanted");
  return input;
}

}  // namespace furrow::tools
