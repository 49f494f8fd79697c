// The demo: the whole method on faces furrow makes itself (pipeline/synth.hpp), measured
// against their true normals (pipeline/evaluation.hpp), with a report. An example person
// (meshes of one topology with detailed normal maps, its own aging lines) and a target person
// of another topology; every expression transferred by furrow and by the baselines (the large
// scale only, the raw details), the object form and two other sigma sets; the same for a dense
// example set (a scan's meshes) with and without the split (docs/method.md 4.1); a comparison
// sheet, a short animation, report.md and results.jsonl. `furrow demo` is this.
#pragma once

#include <string>
#include <vector>

#include "furrow/ops/op_options.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/callbacks.hpp"
#include "furrow/pipeline/evaluation.hpp"
#include "furrow/pipeline/render.hpp"

namespace furrow::pipeline {

struct DemoOptions {
  std::string out_dir = "furrow-demo";
  int size = 1024;          // the atlas and the target's own-UV maps
  std::vector<int> frames;  // of the short animation (empty: none)
  ops::Numerics numerics;
  ops::Schedule schedule;
  std::string device_name;  // for the report
};

struct DemoResult {
  std::vector<EvaluationRow> rows;
  std::string report;  // report.md
  double animation_seconds = 0;
};

DemoResult run_demo(const ops::Target& target, const DemoOptions& options, const Log& log = {},
                    const RenderCallbacks& animation = {});

}  // namespace furrow::pipeline
