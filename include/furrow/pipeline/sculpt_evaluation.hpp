// The real-face half of the ground-truth evaluation (docs/method.md "Ground-truth
// evaluation"), on a set of sculpted expressions of one topology (Jerry the Ogre's, or any
// folder laid out like it): the sculpts are the truth; the coarse capture of each is the
// detailed rest shape moved by the smoothed motion, rest + smooth(expression) - smooth(rest),
// smoothed enough to remove the wrinkles. furrow's details (extracted from the sculpts against
// the rest) are applied to that capture and compared with the sculpt, as are the baselines
// (the large scale only, the raw details). `furrow evaluate-jerry` is this.
#pragma once

#include <string>
#include <vector>

#include "furrow/ops/op_options.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/callbacks.hpp"
#include "furrow/pipeline/evaluation.hpp"
#include "furrow/pipeline/large_scale.hpp"

namespace furrow::pipeline {

struct SculptSet {
  std::string rest;                                              // the rest (neutral) mesh
  std::vector<std::pair<std::string, std::string>> expressions;  // name, mesh
};

// The sculpts in `folder`: `rest_file` (e.g. "bs_rest.obj") and every other mesh file (OBJ,
// PLY, OFF, GLB) whose name starts like it up to its first '_' ("bs_"), named by the rest of
// their stem ("bs_smile.obj" -> "smile"), sorted by name. Throws InputError naming the folder
// when the rest or every expression is missing.
SculptSet find_sculpts(const std::string& folder, const std::string& rest_file);

struct SculptEvaluationOptions {
  std::string landmarks;  // the rest's landmark file
  // report.md, results.jsonl, NAME.furrow.png, NAME.truth.png and error heat maps (0 to 20
  // degrees) NAME.capture_error.png, NAME.furrow_error.png, NAME.unsplit_error.png
  std::string out_dir;
  int size = 1024;
  double smooth_time = 2e-5;  // mean curvature flow making the coarse captures
  int smooth_iterations = 10;
  std::vector<float> sigmas{4, 12, 36};
  double feather = 5.0 / 190.0;  // mesh units (5 mm; Jerry's units are about 19 cm)
  // The wrinkle region: where the sculpt's normals differ from the capture's by more than this.
  double wrinkle_degrees = 2.0;
  // The examples' split into large scale and details (docs/method.md 4.1), as `furrow run`
  // does it; the captures' own smoothing above stays fixed, so that it cannot move the truth.
  LargeScaleOptions large_scale;
  ops::Numerics numerics;
  ops::Schedule schedule;
};

struct SculptEvaluation {
  // Per expression: large scale only, raw details, furrow and, where the examples were split,
  // furrow without the split.
  std::vector<EvaluationRow> rows;
  std::string report;  // report.md
};

SculptEvaluation evaluate_sculpts(const ops::Target& target, const SculptSet& sculpts,
                                  const SculptEvaluationOptions& options, const Log& log = {});

}  // namespace furrow::pipeline
