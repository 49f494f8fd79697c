// `furrow tune`: measures the ops' schedule (tile size, work-group size, texels per work-item)
// on one device with the real kernels and keeps the fastest candidate whose every output agrees
// with the CPU reference; the numerics (storage precision, blur algorithm) join the search only
// when asked, each candidate held to the accuracy bounds of README.md ("Numerics and
// schedule"). The result becomes a profile (ops/tuning_profile.hpp) that every command loads.
//
// The workload is one extraction scale stack and one frame's last step on an N x N skin-like
// normal map (a seeded height field with pore-, wrinkle- and furrow-sized bumps on an elliptic
// chart, so that the blur meets the chart's border as on a face): the masked blur at the
// default sigmas for N, build_detail at each scale, a blend of two scales' details as two
// expressions (log), their composition over every scale, and apply.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "furrow/graph/executor.hpp"
#include "furrow/ops/op_options.hpp"

namespace furrow::pipeline {

struct TuneSpace {
  std::vector<int> tile_sizes;        // texels a side
  std::vector<int> work_group_sizes;  // 0: the driver's choice
  std::vector<int> texels_per_item;
  std::vector<ops::Numerics> numerics;  // the built-in numerics alone unless asked
  std::size_t schedule_count() const {
    return tile_sizes.size() * work_group_sizes.size() * texels_per_item.size();
  }
};

// The candidates for a device whose largest work-group is `max_work_group` work-items, on an
// N x N workload; with `numerics`, every storage x blur algorithm too.
TuneSpace tune_space(std::size_t max_work_group, int map_size, bool numerics);

struct TuneOptions {
  int map_size = 2048;
  int repeats = 3;          // timed runs per candidate (median), after one untimed run
  bool exhaustive = false;  // every schedule; else a coordinate search (each axis in turn, twice)
  unsigned seed = 1;
};

struct TuneCandidate {
  ops::Schedule schedule;
  ops::Numerics numerics;
  double median_ms = 0, min_ms = 0, max_ms = 0;
  // Against the CPU reference of the candidate's own numerics (the schedule's exactness):
  // the largest angle, and the 99.9th percentile, in degrees over the texels of the chart.
  double schedule_error_max = 0, schedule_error_p999 = 0;
  // Against the exact reference (float, direct): 99.9th percentile where the whole kernel lies
  // on the chart and near its border (numerics candidates only; 0 otherwise).
  double numerics_error_inner = 0, numerics_error_border = 0;
  bool accepted = false;
  std::string rejected_because;  // empty when accepted
};

struct TuneResult {
  std::vector<float> sigmas;
  TuneCandidate built_in;  // ops::Schedule{} with ops::Numerics{}
  TuneCandidate best;      // the fastest accepted candidate (the built-in one if none is faster)
  std::vector<TuneCandidate> tried;
};

// Runs the search; `on_candidate` is called after each candidate is measured (for progress).
TuneResult tune(graph::Executor& executor, const TuneSpace& space, const TuneOptions& options,
                const std::function<void(const TuneCandidate&)>& on_candidate = {});

// The bounds each candidate is held to (degrees), as README.md states them.
struct TuneBounds {
  double schedule_float_max = 1e-3;  // float storage: any schedule equals the reference
  // half storage: the two roundings of a stored unit vector (between the passes, and the
  // result), at most 2 sqrt(3) 2^-11 rad = 0.1 degrees; a schedule bug shows far above it
  double schedule_half_max = 0.1;
  double numerics_inner_p999 = 0.05;   // box5 where the whole kernel lies on the chart
  double numerics_border_p999 = 0.35;  // box5 near the chart's border (confidence 0.5 to 1)
};

// "float auto": a candidate's numerics as the table and the profile name them.
std::string numerics_name(const ops::Numerics& n);
// One line of `furrow tune`'s table: tile, group, texels per item, numerics, median/min/max ms,
// the schedule's error against the reference, the numerics' error against their bound, verdict.
std::string format_tune_row(const TuneCandidate& c);

}  // namespace furrow::pipeline
