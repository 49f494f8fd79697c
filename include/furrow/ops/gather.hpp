// A moving mesh's bakes as gathers on the device (docs/method.md 4.2): through tables made once
// per layout (mesh/texel_binding.hpp makes them, and its functions are these ops' CPU
// references: mesh::gather_normals, mesh::resample, mesh::tangent_space_map with a binding),
// each frame's maps are gathers of what moves (vertex normals, tangents) or of the frame's atlas
// map. Every output is a float map, padded as the reference pads it; the arithmetic is float
// where the references use double (tests: within 1e-4 degrees).
//
// The tables are views: the caller keeps the arrays alive until the op returns. On a zero-copy
// device they are used in place; elsewhere each op copies them to the device.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "furrow/graph/task_graph.hpp"
#include "furrow/map/map.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/target.hpp"

namespace furrow::ops {

// mesh::PadPlan's arrays: padded texel k takes the mean of source[begin[k] .. begin[k + 1]);
// round r pads texels round[r] .. round[r + 1] at once.
struct PadView {
  const std::vector<std::uint32_t>* texel = nullptr;
  const std::vector<std::uint32_t>* begin = nullptr;
  const std::vector<std::uint32_t>* source = nullptr;
  const std::vector<std::uint32_t>* round = nullptr;
};

// mesh::TexelBinding's arrays: per bound texel of a size x size map, the triangle drawn there,
// its three vertices and their barycentric weights.
struct GatherView {
  int size = 0;
  const std::vector<std::uint32_t>* texel = nullptr;
  const std::vector<std::uint32_t>* triangle = nullptr;
  const std::vector<std::array<std::uint32_t, 3>>* corner = nullptr;
  const std::vector<std::array<float, 3>>* weight = nullptr;
  PadView pad;
};

// mesh::ResampleTable's arrays: per own texel of a size x size map, the four atlas texels of its
// bilinear sample and their fractions.
struct ResampleView {
  int size = 0, atlas_width = 0, atlas_height = 0;
  const std::vector<std::uint32_t>* texel = nullptr;
  const std::vector<std::array<std::uint32_t, 4>>* tap = nullptr;
  const std::vector<std::array<float, 2>>* fraction = nullptr;
  PadView pad;
};

// The bound mesh's normals (unit vertex normals, 3 floats each) gathered and padded: 3
// channels, as mesh::gather_normals; with `with_support`, 4 channels whose fourth is 1 on the
// bound texels and 0 elsewhere, padding included (mesh::normal_and_support with
// mesh::coverage).
map::Map gather_normals(const Target& target, const GatherView& table,
                        const std::vector<std::array<float, 3>>& vertex_normals,
                        bool with_support = false);

// An atlas map (4 channels, float; a frame's the details' rotation) resampled into the own UVs
// and padded (mesh::resample).
map::Map resample_into_own_uvs(const Target& target, const ResampleView& resample,
                               const map::Map& atlas_map);

// A frame's normals in the own UVs (mesh::rotate_own_normals): the own normals are gathered with
// their support (gather_normals(..., true)) and turned by the details' rotation resampled from
// the atlas (`normal`, 4 float channels: resample_into_own_uvs of ops::weighted_rotation; zero
// where the atlas does not reach, and empty for a frame without details), in place. Returns the
// own normals with their support. Apart from resample_into_own_uvs so that the atlas map may go
// before the own normals are made (a 4096 frame holds one 268 MB map less).
map::Map rotate_own_normals(const Target& target, map::Map& normal, const GatherView& own,
                            const std::vector<std::array<float, 3>>& vertex_normals);

// A frame in the target's own UVs from the details' rotation in the atlas: both of the above.
struct OwnFrame {
  map::Map normal;       // the own normals turned by the resampled rotation
  map::Map large_scale;  // the own normals with their support
};
OwnFrame own_uv_frame(const Target& target, const ResampleView& resample, const map::Map& rotation,
                      const GatherView& own,
                      const std::vector<std::array<float, 3>>& vertex_normals);

// What mesh::tangent_space_map(m, tangents, object_normals, green, binding) gives: per bound
// texel the object-space normal encoded against the frame interpolated from the corners'
// MikkTSpace tangents (4 floats per corner, 3 corners per triangle) and the unit normals
// (3 floats each, corner_normal: per triangle the three normals' indices), flipped in y for
// `y_down`; straight up (0, 0, 1, 0) elsewhere, then padded. 4 channels.
map::Map tangent_space_map(const Target& target, const GatherView& table,
                           const std::vector<std::array<float, 4>>& tangents,
                           const std::vector<std::array<std::uint32_t, 3>>& corner_normal,
                           const std::vector<std::array<float, 3>>& unit_normals,
                           const map::Map& object_normals, bool y_down);

// The ops above as one device task each of a caller's graph (a frame's one graph,
// pipeline/frame_graph.hpp), each in a group of its own that declares the bytes the one-call
// form declares. The tables and the vertex arrays are checked when the task is added and read
// when it runs; the input maps are read when it runs (the caller orders the tasks that make
// them before it, with a host task between where a device task makes them: a device task waits
// only for its predecessors' enqueueing), and the output is made then (empty until then; for
// the gathers, a map already of the output's shape, zeros, is written in place). The one-call
// forms above are these, run alone.
graph::Task gather_normals_task(const Target& target, graph::TaskGraph& graph,
                                const GatherView& table,
                                const std::vector<std::array<float, 3>>& vertex_normals,
                                bool with_support, map::Map& out);
graph::Task resample_into_own_uvs_task(const Target& target, graph::TaskGraph& graph,
                                       const ResampleView& resample, const map::Map& atlas_map,
                                       map::Map& out);
// `normal` (the resampled rotation, or empty) becomes the frame's normals in place; `large` gets
// the own normals with their support.
graph::Task rotate_own_normals_task(const Target& target, graph::TaskGraph& graph, map::Map& normal,
                                    const GatherView& own,
                                    const std::vector<std::array<float, 3>>& vertex_normals,
                                    map::Map& large);
graph::Task tangent_space_map_task(const Target& target, graph::TaskGraph& graph,
                                   const GatherView& table,
                                   const std::vector<std::array<float, 4>>& tangents,
                                   const std::vector<std::array<std::uint32_t, 3>>& corner_normal,
                                   const std::vector<std::array<float, 3>>& unit_normals,
                                   const map::Map& object_normals, bool y_down, map::Map& out);

}  // namespace furrow::ops
