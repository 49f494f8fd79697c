// Animation sequences (docs/method.md 5): the expression weights of every frame, from keyframes,
// from weight curves (Live Link Face style CSV), or fitted to a coarse capture; smoothed,
// resampled between frame rates and cut to a frame range in the usual farm forms.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace furrow::pipeline {

// The largest weight magnitude furrow takes from any source (keyframes, weight curves and their
// name map's scales, a job, the command line, a frame's weights): a weight scales a detail's
// rotation, and far beyond this the blend overflows float (a CSV weight of 1e30 put NaN into a
// quarter of a frame's map). Expressions are weighed 0 to 1, exaggerated a few times at most.
constexpr double kMaxWeight = 100;
// Finite, and within [-kMaxWeight, kMaxWeight].
inline bool is_valid_weight(double w) {
  return w >= -kMaxWeight && w <= kMaxWeight;
}
// What a refused weight message says was expected.
constexpr const char* kWeightExpected = "expected a number from -100 to 100";

// "1-100", "1-100x2" (every 2nd), "1,5,9-12", "7": increasing, without repeats. Throws
// InputError naming `what` and the text when it is none of these, selects no frame, or more
// frames than the input limit (map/input_limits.hpp, "frames").
std::vector<int> parse_frame_range(const std::string& text, const std::string& what);

struct Sequence {
  std::vector<std::string> names;  // the expressions, as the example set names them
  double fps = 30;
  std::vector<int> frames;                  // frame numbers, increasing
  std::vector<std::vector<float>> weights;  // [frame][expression]
  // Per-region weights, when the source has them (keyframes with "regions", a fitted capture):
  // region_weights[frame][region][expression], overriding `weights` in that template region.
  std::vector<std::string> regions;
  // Per region: where the source first names it ("keyframe 3 (frame 40)"), for its errors.
  std::vector<std::string> region_named_at;
  std::vector<std::vector<std::vector<float>>> region_weights;
  std::vector<std::string> warnings;  // e.g. curve columns that map to no expression
  std::string source;                 // a description for provenance

  std::size_t size() const { return frames.size(); }
  // The per-region overrides of frame `i` as TransferOptions::region_weights wants them.
  std::map<std::string, std::map<std::string, float>> region_map(std::size_t i) const;
};

// A keyframe file (docs/sequences.md):
//   {"fps": 30, "interpolation": "linear" | "smooth",
//    "keyframes": [{"frame": 1, "weights": {"smile": 0}},
//                  {"frame": 40, "weights": {"smile": 1}, "regions": {"brow": {"brows": 1}}}]}
// Every frame from the first keyframe to the last; an expression a keyframe does not name is 0
// there, a region it does not name follows that keyframe's weights.
Sequence read_keyframes(const std::string& path, const std::vector<std::string>& names);

// Column name -> (expression, scale); one column may drive several expressions (ARKit's
// BrowInnerUp drives ICT's browInnerUp_L and browInnerUp_R).
using NameMap = std::map<std::string, std::vector<std::pair<std::string, float>>>;
// {"JawOpen": "jawOpen", "BrowInnerUp": ["browInnerUp_L", "browInnerUp_R"],
//  "MouthSmileLeft": {"expression": "smile", "scale": 0.5}}
NameMap read_name_map(const std::string& path);

struct CurveOptions {
  const NameMap* name_map = nullptr;  // none: a column drives the expression of its name
  double fps = 60;                    // Live Link Face records at 60
  int first_frame = 1;                // the first data row's frame number
};

// A CSV of weight curves: a header of column names, then one row per frame. Columns named
// Timecode or BlendShapeCount are bookkeeping; other columns that map to no expression of the
// example set (not in the name map, or mapped to expressions the set lacks) are listed in one
// warning; none mapping at all, a cell that is not a number, a row of another
// length or no rows is an InputError naming the file, the line and the value. Columns mapped
// to one expression add up.
Sequence read_weight_curves(const std::string& path, const std::vector<std::string>& names,
                            const CurveOptions& options = {});

// Gaussian temporal smoothing of every weight, `sigma` in frames (0: none, at most
// k_max_smooth_frames: a wider kernel only averages the whole take, and its 6 sigma taps a frame
// would take hours); the ends are held. A sigma outside that range: InputError.
inline constexpr double k_max_smooth_frames = 10000;
Sequence smooth(const Sequence& s, double sigma);
// How many frames on each side smooth() reads for one frame at `sigma` (3 sigma, rounded up).
int smoothing_radius(double sigma);
// Linear resampling to `fps` over the same time span; frame numbers start at the first one.
Sequence resample(const Sequence& s, double fps);
// The frames listed (each must be in the sequence; InputError naming the frame otherwise).
Sequence select_frames(const Sequence& s, const std::vector<int>& frames);

// frame,name1,name2,... then one row per frame (and region:name columns when there are regions),
// written atomically: the weights a run used, for provenance and for re-running.
void write_weights_csv(const std::string& path, const Sequence& s);

}  // namespace furrow::pipeline
