// Ops composed on device-resident tiles (docs/architecture.md "One graph for a whole job"): a
// TileChain is one group of a TaskGraph that the caller owns, and the ops add their tasks to it,
// each reading the device tiles earlier ops wrote, so that a chain of ops moves no map through
// host memory on any device. Only upload() and download() cross to the host:
//
//   graph::TaskGraph g;
//   ops::TileChain chain(target, g, "band 3", numerics, schedule);
//   auto n0 = chain.upload(band, whole, 4, width);      // rows with their halo
//   auto n1 = chain.tile(core, 4);
//   ops::blur(chain, n0, n1, sigma, true);             // n1's rows from n0's, on the device
//   auto q = chain.tile(core, 4);
//   ops::build_detail(chain, n1, n0_core, q, threshold);
//   chain.download(q, out, out_rect).precede(write);
//   target.run(g);
//
// Edges between the tasks follow from the tiles they read and write (a reader after the tile's
// writer, a writer after the tile's readers), so the caller adds none of its own except to host
// tasks (writer() and download()). release() lets a later tile reuse a buffer once the tasks
// reading it are done; the group declares the bytes of its buffers, what the executor admits
// under the memory budget. The one-call ops (ops::blur(target, map, ...) and the like) are this
// with one chain per tile: upload, the op, download.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "furrow/graph/task_graph.hpp"
#include "furrow/map/map.hpp"
#include "furrow/map/sparse_map.hpp"
#include "furrow/map/tile_grid.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/target.hpp"

namespace furrow::ops {

namespace detail {
struct TileBuffers;
}

// A rectangle of a map held in one of a chain's buffers, densely (row pitch rect.width), in the
// chain's storage precision; `planes` maps of that rectangle back to back (the blends' inputs).
struct DeviceTile {
  std::size_t slot = 0;
  map::Rect rect;  // in the map's coordinates
  int channels = 4;
  int planes = 1;
  std::size_t texels() const { return rect.area() * std::size_t(planes); }
};

// What a chain task's function gets besides the call: its tiles' buffers on the device it runs
// on (made on first use; in place over the host map where the tile is).
class TileBufferAccess {
 public:
  TileBufferAccess(graph::DeviceCall& call, detail::TileBuffers& buffers)
      : m_call(call), m_buffers(buffers) {}
  // A handle of the buffer (not a reference into the chain's table, which may grow while a
  // command's arguments are evaluated).
  cl::Buffer operator[](const DeviceTile& t) const;
  bool in_place(const DeviceTile& t) const;  // the buffer is the host map's own memory

 private:
  graph::DeviceCall& m_call;
  detail::TileBuffers& m_buffers;
};

class TileChain {
 public:
  TileChain(const Target& target, graph::TaskGraph& graph, std::string name,
            const Numerics& numerics = {}, const Schedule& schedule = {});
  ~TileChain();
  TileChain(const TileChain&) = delete;
  TileChain& operator=(const TileChain&) = delete;

  const Target& target() const { return m_target; }
  graph::TaskGraph& graph() { return m_graph; }
  graph::GroupId group() const { return m_group; }
  const std::string& name() const { return m_name; }
  const Numerics& numerics() const { return m_numerics; }
  const Schedule& schedule() const { return m_schedule; }
  // Device bytes the chain's buffers need together (declared to the group as they are made).
  std::size_t device_bytes() const { return m_bytes; }
  std::size_t texel_bytes(int channels) const;

  // A new device tile: a released buffer that is large enough, or a new one.
  DeviceTile tile(map::Rect rect, int channels, int planes = 1);

  // Rect r of host map m, which has `map_width` columns and `channels` channels by the time the
  // tile's task runs (a host task that fills m precedes writer() of the result). On a zero-copy
  // device a full-width rect is used in place: no device memory, nothing moved. A map that is
  // already made in the other precision than the chain's storage (the setup's half details
  // under float storage) is brought to it on the device (kernels widen_half, narrow_float): the
  // same values as map::Map::converted, and no host copy of the map.
  DeviceTile upload(const map::Map& m, map::Rect r, int channels, int map_width);
  // Full-width rows r of a map held by tiles (map::SparseMap): the stored tiles of those rows
  // uploaded as one rect of its compact() (in place on zero-copy devices, brought to the
  // storage precision as upload() does), then expanded on the device (kernel expand_tiles), a
  // tile not stored giving zeros. The same values as upload() of m.dense().
  DeviceTile upload_sparse(const map::SparseMap& m, map::Rect r, int channels);
  // The same rect of several such maps as the planes of one tile.
  DeviceTile upload_planes(const std::vector<const map::Map*>& maps, map::Rect r, int channels,
                           int map_width);
  // Tile t into rect r (t's size) of host map m, allocated by the time the task runs.
  graph::Task download(const DeviceTile& t, map::Map& m, map::Rect r);
  // An output tile over rect r of host map m (m's shape: `map_width`, `channels`, the storage
  // precision; allocated by then): in place on zero-copy devices, so that the op writing it
  // writes the host map and download(t, m, r) moves nothing. `at`: the tile's rect in the
  // chain's coordinates where they are not m's (a band's core rows in a map of those rows).
  DeviceTile host_tile(map::Map& m, map::Rect r, int channels, int map_width,
                       std::optional<map::Rect> at = {});
  // Rect `part` (inside from.rect) of `from` into plane `to_plane` of `to` (part's size, the
  // same channels): a band's core out of its rows with the halo, or an op's result into the
  // planes a blend takes.
  void copy(const DeviceTile& from, map::Rect part, const DeviceTile& to, int to_plane = 0);
  // The buffer may serve later tiles once the tasks that read it so far are done.
  void release(const DeviceTile& t);

  // For the ops: a device task reading `reads` and writing `writes`, ordered after the tasks
  // these tiles depend on. The function may outlive the chain (the graph runs later): it gets
  // the buffers through its TileBufferAccess and must not hold the chain.
  using DeviceFn = std::function<cl::Event(graph::DeviceCall&, const TileBufferAccess&)>;
  graph::Task task(std::string name, const std::vector<DeviceTile>& reads,
                   const std::vector<DeviceTile>& writes, DeviceFn fn);
  // The task that last wrote t (none before: InternalError): host tasks that fill a host map an
  // upload reads precede it.
  graph::Task writer(const DeviceTile& t) const;

 private:
  struct Slot {
    std::size_t bytes = 0;
    bool in_place = false;  // over a host map's memory: never reused
    bool free = false;
    bool written = false;
    graph::Task writer;
    std::vector<graph::Task> readers;  // since the last write
  };
  std::size_t new_slot(std::size_t bytes, const map::Map* host = nullptr, map::Rect host_rect = {});
  bool can_alias(map::Rect r, int map_width) const;
  DeviceTile upload_converted(const map::Map& m, map::Rect r, int channels, int map_width);

  Target m_target;  // a copy: a chain may be made from an executor (a temporary Target)
  graph::TaskGraph& m_graph;
  graph::GroupId m_group;
  std::string m_name;
  Numerics m_numerics;
  Schedule m_schedule;
  std::shared_ptr<detail::TileBuffers> m_buffers;
  std::vector<Slot> m_slots;
  std::size_t m_bytes = 0;
};

// Rows for bands of a map `height` rows high whose chains need `bytes(rows, band)` of device
// memory: `start` rounded up to a multiple of `step`, then fewer by `step` while the largest
// band's chain would not fit the memory budget of the target's every device; graph::BudgetError
// naming `what` when even `step` rows do not fit.
int band_rows_within_budget(const Target& target, int height, int start, int step,
                            const std::function<std::size_t(int rows, int band)>& bytes,
                            const std::string& what);

}  // namespace furrow::ops
