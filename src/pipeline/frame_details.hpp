// A frame's details on the device as one graph (docs/architecture.md "One graph for a whole
// job"): per band of the atlas map's rows, one chain (ops/tile_chain.hpp) blurs the deformed
// target's normals to each scale, carries each active expression's logs into that frame, blends
// them with the region weights and the gain, composes the scales and applies the result under
// the transfer weight (or gives the rotation it applies, ops::weighted_rotation, for the own
// UVs), the maps staying on the device between ops. The same bytes as the ops one
// call at a time (transfer_frame's reference path). Private to the pipeline layer.
#pragma once

#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/extract.hpp"

namespace furrow::pipeline::detail {

struct FrameDetails {
  // The deformed target in the atlas with its support, (n, support) as apply takes it; the
  // blurs' N_0 is made from it on the device (ops::supported_normals).
  const map::Map* n4 = nullptr;
  int size = 0;  // n4's (square, the details' size): n4 may be made after the graph is built
  const map::Map* transfer = nullptr;              // 1 channel, the transfer weight
  const std::vector<map::Map>* regions = nullptr;  // region weights, or none
  std::vector<const DetailMaps*> details;          // the active expressions', as logs
  std::vector<std::vector<float>> weights;         // per active expression: one, or per region
  // Per active expression: its coarsest scale is carried into the target's large scale (N_0)
  // rather than its blur (taken_against_large_scale()).
  std::vector<char> to_large_scale;
  bool frame_form = true;
  ops::BlendMode mode = ops::BlendMode::log;
  std::vector<float> gains;  // per scale (missing: 1)
  // What is made: the enhanced normals (the atlas map), the rotation that turns them
  // (resampled into the own UVs, docs/method.md 4.2), or both.
  bool normals = true;
  bool rotation = false;
};

// The enhanced normals (4 channels, n and the support, float), as
// apply(n4, compose(blend_logs(carry(...)) per scale), transfer), and the rotation,
// weighted_rotation(n4, the same Q, transfer); each empty where not asked for.
struct FrameDetailsMaps {
  map::Map normal, rotation;
};
FrameDetailsMaps frame_details(const ops::Target& target, const FrameDetails& in,
                               const ops::Numerics& numerics, const ops::Schedule& schedule);

// The maps the graph of add_frame_details reads and writes while it runs: the caller keeps them
// until then.
struct FrameDetailsWork {
  std::vector<map::Map> keep;  // the transfer and region weights in the storage precision
  map::Map n4_storage;         // n4 in the storage precision, where that is not float
  map::Map result;             // the enhanced normals, in the storage precision
  map::Map rotation;           // the rotation, in the storage precision
};
// frame_details' bands added to `graph` (a frame's one graph, pipeline/frame_graph.hpp): their
// uploads of n4 follow `n4_made` (the tasks that make *in.n4; none: made already). Returns the
// tasks after which work.result and work.rotation (those asked for) are whole. graph::BudgetError
// where even the smallest band does not fit the devices' memory budget.
std::vector<graph::Task> add_frame_details(const ops::Target& target, graph::TaskGraph& graph,
                                           const FrameDetails& in, const ops::Numerics& numerics,
                                           const ops::Schedule& schedule, FrameDetailsWork& work,
                                           const std::vector<graph::Task>& n4_made);

}  // namespace furrow::pipeline::detail
