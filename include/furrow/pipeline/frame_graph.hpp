// A frame's compute as one task graph (docs/architecture.md "One graph for a whole job"): from
// the frame's mesh to its maps ready for their files. Its device tasks (the gather of the
// deformed target in the atlas, the details' band chains, per own-UV tile the resampling from
// the atlas, the completion by the own normals and the tangent-space encoding) and its host
// tasks (to the storage precision, a capture's head motion, to the files' precision) stand side
// by side, joined only by the maps each hands to the next: one tile's tangent-space map is
// encoded while another is resampled, and a map goes as soon as its last reader is done.
// render_sequence runs it as the subflow of a frame's compute task (Taskflow's model), between
// the frame's mesh and its writing.
//
// The same bytes as transfer_frame then prepare_frame (the reference the tests hold it to).
#pragma once

#include <optional>
#include <vector>

#include "furrow/mesh/mesh.hpp"
#include "furrow/mesh/mikktspace.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline {

// Frame `weights` (or `capture`) of `setup` as prepare_frame(target, transfer_frame(...),
// output, &setup.skin, mesh, tangents) gives it, with options.own_uv_map_only. `mesh`: the
// frame's deformed mesh (deformed_mesh(setup.target, frame_positions(...)); made here when
// empty); `tangents` its MikkTSpace tangents where the frame's are asked for (made here when
// empty). Both are taken (moved into the result) when the frame is made here, and left as
// they are otherwise.
//
// For frames made through the setup's binding on the device into the target's own UVs. Returns
// nothing, having run nothing, where a frame is made otherwise: TransferOptions::reference or
// host_gathers, a target without UVs, no output.device, an own-UV binding other than the one the
// tangent-space map needs, or a task past every device's memory budget (the ops' host
// fallbacks); the caller then makes it by transfer_frame and prepare_frame. Errors as
// transfer_frame's.
std::optional<PreparedFrame> frame_in_one_graph(
    const ops::Target& target, const TransferSetup& setup, const std::vector<float>& weights,
    const TransferOptions& options, const FrameOutputOptions& output, const CaptureFrame* capture,
    mesh::Mesh& mesh, std::vector<mesh::Tangent>& tangents);

}  // namespace furrow::pipeline
