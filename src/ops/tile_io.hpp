// Moving rectangles of host maps to and from device tile buffers, and launching the elementwise
// kernels tile by tile over the map layer's TileGrid. Private to the ops layer.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "furrow/graph/task_graph.hpp"
#include "furrow/map/map.hpp"
#include "furrow/map/tile_grid.hpp"
#include "furrow/opencl/runtime.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/ops/tile_chain.hpp"

namespace furrow::ops::detail {

// `m` in the storage precision: itself when it already is, else a converted copy kept in `tmp`.
const map::Map& in_storage(const map::Map& m, map::Precision p, map::Map& tmp);

// Build options shared by every kernel: -DTPI and -DSTORAGE_HALF.
std::string base_options(const Numerics& nu, const Schedule& sc);

// Global size along x for `items` work-items rounded up to the work-group size, and the local
// size (NullRange when the schedule leaves it to the driver).
cl::NDRange global_1d(std::size_t items, const Schedule& sc);
cl::NDRange local_1d(const Schedule& sc);

// The device buffers of one tile, created by whichever of the tile's tasks needs them first
// (all of a tile's tasks run on one device, enqueued by the executor's one scheduler thread).
struct TileBuffers {
  std::vector<cl::Buffer> slots;
  std::vector<char> aliased;  // per slot: the buffer is the host map's own memory
  // Per slot, as a TileChain laid it out when the graph was built: its bytes and, for a slot in
  // place over a host map, the map and rect (read only when the tasks run).
  struct SlotInfo {
    std::size_t bytes = 0;
    const map::Map* host = nullptr;
    map::Rect rect;
  };
  std::vector<SlotInfo> info;
  cl::Buffer& at(graph::DeviceCall& call, std::size_t slot);  // by `info`
  cl::Buffer& get(graph::DeviceCall& call, std::size_t slot, std::size_t bytes);
  // Zero copy: on a host-unified device, rect r of m, when it is contiguous (full rows), becomes
  // a buffer over m's own memory (CL_MEM_USE_HOST_PTR); else a pooled buffer as get().
  cl::Buffer& in_place(graph::DeviceCall& call, std::size_t slot, std::size_t bytes,
                       const map::Map& m, const map::Rect& r);
  bool is_aliased(std::size_t slot) const { return slot < aliased.size() && aliased[slot]; }
};

// True when the target's every device shares the host's memory and zero copy is on
// (FURROW_ZERO_COPY=0 turns it off): ops then tile in full-width bands and use maps in place.
bool zero_copy(const Target& target);
// Whether in_place() will alias rect r of m (a full-width rect on a zero-copy target), so that
// the tile declares no device memory for it.
bool aliases(const Target& target, const map::Map& m, const map::Rect& r);
// The op's tile grid: bands on zero-copy targets, square tiles elsewhere.
map::TileGrid op_grid(const Target& target, int width, int height, const Schedule& sc, int halo);

// Extra kernel arguments after (inputs..., out, n), set on the device the tile runs on.
using ExtraArgs = std::function<void(graph::DeviceCall&, cl::Kernel&, int)>;

// The blends' weight rows: K rows of max(R, 1) entries (InputError from `op` otherwise), and
// expression k's weight at texel i (the CPU references').
void check_blend_weights(const char* op, const std::vector<std::vector<float>>& weights,
                         std::size_t K, std::size_t R);
float blend_weight_at(const std::vector<map::Map>& regions,
                      const std::vector<std::vector<float>>& weights, std::size_t k, std::size_t i);

// The blend kernels' arguments after (inputs..., out, n): K, R, the weights (K rows of max(R, 1),
// in a buffer per device), the nlerp flag, then the gain where `gain` is given.
ExtraArgs blend_args(const std::vector<std::vector<float>>& weights, std::size_t K, std::size_t R,
                     bool nlerp, const float* gain = nullptr);

// One input of an elementwise op: one map, or several uploaded as planes of one buffer.
struct PlaneGroup {
  std::vector<const map::Map*> maps;  // all of the output's size, the same channel count
};

// `kernel_name` of kernels/quaternion_ops.cl on a chain (texels_per_item: the kernel's own fixed
// count, 0 for the schedule's): arguments are the inputs' buffers (nullptr: an input the kernel
// does not read, such as no regions), the output's, n (out's texels), then
// `set_extra(kernel, index)`, which is kept until the graph runs.
void elementwise(TileChain& chain, const std::string& kernel_name,
                 const std::vector<const DeviceTile*>& inputs, const DeviceTile& out,
                 const ExtraArgs& set_extra = {}, int texels_per_item = 0);

// Runs `kernel_name` of kernels/quaternion_ops.cl tile by tile (texels_per_item: the kernel's
// own fixed count, 0 for the schedule's): arguments are the groups'
// buffers (a 1-texel dummy for an empty group), the output, n, then `set_extra(kernel, index)`.
map::Map run_elementwise(const Target& target, const std::string& kernel_name,
                         const std::vector<PlaneGroup>& inputs, int width, int height,
                         int out_channels, const Numerics& nu, const Schedule& sc,
                         const ExtraArgs& set_extra = {}, int texels_per_item = 0);

// Runs op(schedule); when the device runs out of memory (an allocation failure, or a tile larger
// than the memory budget), retries once with tiles half the size, since the schedule never
// changes the result; then reports clearly. `op_name` is "ops::blur()" and the like.
map::Map with_smaller_tiles_on_oom(const char* op_name, const Schedule& schedule,
                                   const std::function<map::Map(const Schedule&)>& op);

// Checks that every map is width x height with `channels` channels; throws InputError naming
// the op and the map otherwise.
void require_shape(const char* op, const char* what, const map::Map& m, int width, int height,
                   int channels);

}  // namespace furrow::ops::detail
