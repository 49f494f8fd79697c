// The steps of a bound frame that transfer_frame and a frame's one graph
// (pipeline/frame_graph.hpp) share: its weights as the details take them, the setup's binding
// of the target, a capture's head motion on the maps. Private to the pipeline layer.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "furrow/graph/executor.hpp"
#include "furrow/map/map.hpp"
#include "furrow/mesh/align.hpp"

#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline::detail {

struct ActiveWeights {
  // The expressions that weigh anything in this frame (anywhere), increasing: a zero weight adds
  // nothing in either blend mode, and most frames of a long take use few.
  std::vector<std::size_t> active;
  // Per active expression: its weight, or (with region weights) one per template region in
  // FaceTemplate::regions() order, the region's override where given, else the frame's.
  std::vector<std::vector<float>> rows;
};

// InternalError for a weight count other than the expressions', or details held as quaternions
// (the frames take logs: pipeline::as_logs); InputError naming the
// expression for a weight out of range, and naming the region or expression for an override
// of a region the template lacks, of an expression not in the set, or out of range.
ActiveWeights active_weights(const TransferSetup& setup, const std::vector<float>& weights,
                             const TransferOptions& options);

// Whether UDIM tile `tile` is among `asked` (TransferOptions::udim_tiles; empty: every tile).
bool tile_asked(const std::vector<int>& asked, int tile);

// The target's per-vertex fields (transfer and region weights) for this feather: made once per
// setup and feather, then shared; none where the setup keeps no fields.
const mesh::VertexFields* target_fields(const TransferSetup& setup, double feather);

// The setup's binding of the target for these sizes and options: made by the first frame that
// asks (the texels' triangles and weights, and the maps the target's motion does not change),
// or read from the setup cache where an earlier process made it, then shared.
std::shared_ptr<const TransferSetup::Binding> bound_target(graph::Executor& executor,
                                                           const TransferSetup& setup, int size,
                                                           int own, const TransferOptions& options,
                                                           bool has_own,
                                                           const mesh::VertexFields* fields);

// InputError where the capture frame's vertex count is not the target's.
void require_capture(const TransferSetup& setup, const CaptureFrame& capture);

// A capture frame's head motion on a map's normals (its first three channels).
void turn_by_head(map::Map& m, const mesh::Similarity& head);

}  // namespace furrow::pipeline::detail
