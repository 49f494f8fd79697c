#include "furrow/ops/tile_chain.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>

#include "furrow/error.hpp"
#include "furrow/opencl/fault_injection.hpp"
#include "tile_io.hpp"

namespace furrow::ops {

cl::Buffer TileBufferAccess::operator[](const DeviceTile& t) const {
  return m_buffers.at(m_call, t.slot);
}

bool TileBufferAccess::in_place(const DeviceTile& t) const {
  (*this)[t];
  return m_buffers.is_aliased(t.slot);
}

TileChain::TileChain(const Target& target, graph::TaskGraph& graph, std::string name,
                     const Numerics& numerics, const Schedule& schedule)
    : m_target(target),
      m_graph(graph),
      m_group(graph.group(name, 0)),
      m_name(std::move(name)),
      m_numerics(numerics),
      m_schedule(schedule),
      m_buffers(std::make_shared<detail::TileBuffers>()) {
  // The chain's buffers go back to the pool with its group; the slots' references with them,
  // so that the pool's budget bounds what is held (graph::TaskGraph::Group::on_done).
  std::weak_ptr<detail::TileBuffers> buffers = m_buffers;
  graph.on_done(m_group, [buffers] {
    if (const auto b = buffers.lock()) b->slots.clear();
  });
}

TileChain::~TileChain() = default;

std::size_t TileChain::texel_bytes(int channels) const {
  return std::size_t(channels) * map::bytes_per_channel(m_numerics.storage);
}

bool TileChain::can_alias(map::Rect r, int map_width) const {
  return detail::zero_copy(m_target) && r.x == 0 && r.width == map_width;
}

std::size_t TileChain::new_slot(std::size_t bytes, const map::Map* host, map::Rect host_rect) {
  Slot s;
  s.bytes = bytes;
  s.in_place = host != nullptr;
  m_slots.push_back(s);
  m_buffers->info.push_back(detail::TileBuffers::SlotInfo{bytes, host, host_rect});
  if (!host) {
    m_bytes += bytes;
    m_graph.add_bytes(m_group, bytes);
  }
  return m_slots.size() - 1;
}

DeviceTile TileChain::tile(map::Rect rect, int channels, int planes) {
  DeviceTile t{0, rect, channels, planes};
  const std::size_t bytes = t.texels() * texel_bytes(channels);
  // The smallest released buffer that holds it; its last readers and writer order the reuse.
  std::size_t best = m_slots.size();
  for (std::size_t i = 0; i < m_slots.size(); ++i)
    if (m_slots[i].free && m_slots[i].bytes >= bytes &&
        (best == m_slots.size() || m_slots[i].bytes < m_slots[best].bytes))
      best = i;
  if (best < m_slots.size()) {
    m_slots[best].free = false;
    t.slot = best;
    return t;
  }
  t.slot = new_slot(bytes);
  return t;
}

DeviceTile TileChain::host_tile(map::Map& m, map::Rect r, int channels, int map_width,
                                std::optional<map::Rect> at) {
  const map::Rect rect = at ? *at : r;
  if (rect.width != r.width || rect.height != r.height)
    throw InternalError("ops::TileChain::host_tile(): the tile's rect is not the host rect's size");
  if (!can_alias(r, map_width)) return tile(rect, channels);
  DeviceTile t{0, rect, channels, 1};
  t.slot = new_slot(t.texels() * texel_bytes(channels), &m, r);
  return t;
}

void TileChain::release(const DeviceTile& t) {
  Slot& s = m_slots.at(t.slot);
  if (!s.in_place) s.free = true;
}

graph::Task TileChain::writer(const DeviceTile& t) const {
  const Slot& s = m_slots.at(t.slot);
  if (!s.written)
    throw InternalError("ops::TileChain::writer(): no task of chain \"" + m_name +
                        "\" wrote tile " + std::to_string(t.slot) + " yet");
  return s.writer;
}

graph::Task TileChain::task(std::string name, const std::vector<DeviceTile>& reads,
                            const std::vector<DeviceTile>& writes, DeviceFn fn) {
  // Read after write, write after read, write after write: the hazards on each buffer.
  std::vector<graph::Task> before;
  for (const auto& r : reads) {
    const Slot& s = m_slots.at(r.slot);
    if (!s.written)
      throw InternalError("ops::TileChain::task(): \"" + name + "\" of chain \"" + m_name +
                          "\" reads a tile no task wrote");
    before.push_back(s.writer);
  }
  auto buffers = m_buffers;
  graph::Task t =
      m_graph.device(std::move(name), m_group, [buffers, fn = std::move(fn)](graph::DeviceCall& c) {
        const TileBufferAccess access(c, *buffers);
        return fn(c, access);
      });
  for (const auto& w : writes) {
    const Slot& s = m_slots.at(w.slot);
    if (s.written) before.push_back(s.writer);
    before.insert(before.end(), s.readers.begin(), s.readers.end());
  }
  std::sort(before.begin(), before.end(),
            [](const graph::Task& a, const graph::Task& b) { return a.id() < b.id(); });
  std::size_t last = t.id();
  for (auto& b : before)
    if (b.id() != t.id() && b.id() != last) {
      b.precede(t);
      last = b.id();
    }
  for (const auto& r : reads) m_slots[r.slot].readers.push_back(t);
  for (const auto& w : writes) {
    Slot& s = m_slots[w.slot];
    s.written = true;
    s.writer = t;
    s.readers.clear();
  }
  return t;
}

namespace {
std::size_t host_texel(const map::Map& m) {
  return std::size_t(m.channels()) * map::bytes_per_channel(m.precision());
}
void require_host_map(const char* fn, const map::Map& m, map::Rect r, int channels,
                      map::Precision p) {
  if (m.channels() != channels || m.precision() != p || r.x < 0 || r.y < 0 ||
      r.x + r.width > m.width() || r.y + r.height > m.height())
    throw InternalError(std::string("ops::TileChain::") + fn + "(): the host map is " +
                        std::to_string(m.width()) + "x" + std::to_string(m.height()) + "x" +
                        std::to_string(m.channels()) + ", which does not hold the " +
                        std::to_string(r.width) + "x" + std::to_string(r.height) + " rect at (" +
                        std::to_string(r.x) + ", " + std::to_string(r.y) + ") with " +
                        std::to_string(channels) + " channels in the storage precision");
}

// Tile t's rect of host map m into t's buffer, in m's own precision: nothing to move on a
// zero-copy device where the buffer is m's memory (only the order to keep), else a rect write.
cl::Event write_host_rect(graph::DeviceCall& c, const TileBufferAccess& b, const DeviceTile& t,
                          const map::Map& m) {
  cl::Event e;
  if (b.in_place(t)) {
    c.queue(opencl::QueueRole::upload).enqueueMarkerWithWaitList(c.wait_list(), &e);
    return e;
  }
  const std::size_t texel = host_texel(m);
  c.queue(opencl::QueueRole::upload)
      .enqueueWriteBufferRect(b[t], CL_FALSE, {0, 0, 0},
                              {std::size_t(t.rect.x) * texel, std::size_t(t.rect.y), 0},
                              {std::size_t(t.rect.width) * texel, std::size_t(t.rect.height), 1},
                              std::size_t(t.rect.width) * texel, 0, std::size_t(m.width()) * texel,
                              0, m.data(), c.wait_list(), &e);
  c.moved(t.rect.area() * texel);
  return e;
}
}  // namespace

DeviceTile TileChain::upload(const map::Map& m, map::Rect r, int channels, int map_width) {
  // A map filled by a host task later is empty now, and in the storage precision by then.
  if (!m.empty() && m.precision() != m_numerics.storage)
    return upload_converted(m, r, channels, map_width);
  DeviceTile t{0, r, channels, 1};
  if (can_alias(r, map_width))
    t.slot = new_slot(t.texels() * texel_bytes(channels), &m, r);
  else
    t = tile(r, channels);
  const map::Precision p = m_numerics.storage;
  task("upload " + m_name, {}, {t}, [t, &m, p](graph::DeviceCall& c, const TileBufferAccess& b) {
    require_host_map("upload", m, t.rect, t.channels, p);
    return write_host_rect(c, b, t, m);
  });
  return t;
}

// The host rect as it is (in place on zero-copy devices, else written into a buffer of its own
// precision's bytes), then one value per work-item into a tile in the storage precision.
DeviceTile TileChain::upload_converted(const map::Map& m, map::Rect r, int channels,
                                       int map_width) {
  if (m.channels() != channels || r.x < 0 || r.y < 0 || r.x + r.width > m.width() ||
      r.y + r.height > m.height())
    throw InternalError("ops::TileChain::upload(): the host map is " + std::to_string(m.width()) +
                        "x" + std::to_string(m.height()) + "x" + std::to_string(m.channels()) +
                        ", which does not hold the " + std::to_string(r.width) + "x" +
                        std::to_string(r.height) + " rect with " + std::to_string(channels) +
                        " channels");
  const std::size_t texel = host_texel(m);
  DeviceTile raw{0, r, channels, 1};
  raw.slot =
      can_alias(r, map_width) ? new_slot(r.area() * texel, &m, r) : new_slot(r.area() * texel);
  task("upload " + m_name, {}, {raw}, [raw, &m](graph::DeviceCall& c, const TileBufferAccess& b) {
    return write_host_rect(c, b, raw, m);
  });
  const DeviceTile t = tile(r, channels);
  const char* kernel_name = m.precision() == map::Precision::f16 ? "widen_half" : "narrow_float";
  const std::string options = detail::base_options(m_numerics, m_schedule);
  const Schedule sc = m_schedule;
  const std::size_t n = r.area() * std::size_t(channels);
  task(kernel_name, {raw}, {t}, [=](graph::DeviceCall& c, const TileBufferAccess& b) {
    cl::Kernel kernel = c.runtime().kernel("quaternion_ops.cl", kernel_name, options);
    kernel.setArg(0, b[raw]);
    kernel.setArg(1, b[t]);
    kernel.setArg(2, cl_int(n));
    cl::Event e;
    opencl::fault_point(opencl::FaultSite::launch, "ops::TileChain", "clEnqueueNDRangeKernel");
    c.queue().enqueueNDRangeKernel(kernel, cl::NullRange, detail::global_1d((n + 15) / 16, sc),
                                   detail::local_1d(sc), c.wait_list(), &e);
    return e;
  });
  release(raw);
  return t;
}

DeviceTile TileChain::upload_sparse(const map::SparseMap& m, map::Rect r, int channels) {
  if (m.empty() || m.channels() != channels || r.x != 0 || r.width != m.width() || r.y < 0 ||
      r.height < 1 || r.y + r.height > m.height())
    throw InternalError("ops::TileChain::upload_sparse(): the tiled map is " +
                        std::to_string(m.width()) + "x" + std::to_string(m.height()) + "x" +
                        std::to_string(m.channels()) + ", which does not hold full-width rows " +
                        std::to_string(r.y) + ".." + std::to_string(r.y + r.height) + " with " +
                        std::to_string(channels) + " channels");
  const int T = m.tile_size();
  const int ty0 = r.y / T, ty1 = (r.y + r.height - 1) / T + 1;
  const int k0 = m.first_kept(ty0), k1 = m.first_kept(ty1);
  // The band's tiles: their place among the band's stored tiles, or -1.
  auto index = std::make_shared<std::vector<cl_int>>();
  index->reserve(std::size_t(ty1 - ty0) * std::size_t(m.tiles_x()));
  for (int ty = ty0; ty < ty1; ++ty)
    for (int tx = 0; tx < m.tiles_x(); ++tx) {
      const int k = m.index(tx, ty);
      index->push_back(k < 0 ? -1 : k - k0);
    }
  const bool any = k1 > k0;
  DeviceTile stored;
  if (any) stored = upload(m.compact(), map::Rect{0, k0, T * T, k1 - k0}, channels, T * T);
  const DeviceTile out = tile(r, channels);
  const std::string options = detail::base_options(m_numerics, m_schedule);
  const Schedule sc = m_schedule;
  const std::size_t n = r.area();
  const int width = r.width, y0 = r.y, tiles_x = m.tiles_x();
  // Runs of 16 texels inside one tile's row: 16 values a load.
  const bool by16 = width % 16 == 0 && T % 16 == 0;
  std::vector<DeviceTile> reads;
  if (any) reads.push_back(stored);
  task(by16 ? "expand_tiles16" : "expand_tiles", reads, {out},
       [=](graph::DeviceCall& c, const TileBufferAccess& b) {
         // The index goes with the command (a few bytes a tile): OpenCL keeps the buffer until the
         // kernel has run.
         cl::Buffer table(c.runtime().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                          index->size() * sizeof(cl_int), index->data());
         cl::Kernel kernel = c.runtime().kernel("quaternion_ops.cl",
                                                by16 ? "expand_tiles16" : "expand_tiles", options);
         kernel.setArg(0, any ? b[stored] : table);  // nothing stored: never read
         kernel.setArg(1, table);
         kernel.setArg(2, b[out]);
         kernel.setArg(3, cl_int(n));
         kernel.setArg(4, cl_int(width));
         kernel.setArg(5, cl_int(y0));
         kernel.setArg(6, cl_int(T));
         kernel.setArg(7, cl_int(tiles_x));
         kernel.setArg(8, cl_int(ty0));
         kernel.setArg(9, cl_int(channels));
         const std::size_t per = by16 ? 16 : std::size_t(std::max(1, sc.texels_per_item));
         cl::Event e;
         opencl::fault_point(opencl::FaultSite::launch, "ops::TileChain", "clEnqueueNDRangeKernel");
         c.queue().enqueueNDRangeKernel(kernel, cl::NullRange,
                                        detail::global_1d((n + per - 1) / per, sc),
                                        detail::local_1d(sc), c.wait_list(), &e);
         return e;
       });
  if (any) release(stored);
  return out;
}

DeviceTile TileChain::upload_planes(const std::vector<const map::Map*>& maps, map::Rect r,
                                    int channels, int map_width) {
  if (maps.size() == 1) return upload(*maps[0], r, channels, map_width);
  const DeviceTile t = tile(r, channels, int(std::max<std::size_t>(1, maps.size())));
  const std::size_t plane_bytes = r.area() * texel_bytes(channels);
  const map::Precision p = m_numerics.storage;
  for (std::size_t k = 0; k < maps.size(); ++k) {
    const map::Map* m = maps[k];
    task("upload " + m_name, {}, {t},
         [t, m, k, plane_bytes, p](graph::DeviceCall& c, const TileBufferAccess& b) {
           require_host_map("upload_planes", *m, t.rect, t.channels, p);
           const std::size_t texel = host_texel(*m);
           cl::Event e;
           c.queue(opencl::QueueRole::upload)
               .enqueueWriteBufferRect(
                   b[t], CL_FALSE, {k * plane_bytes, 0, 0},
                   {std::size_t(t.rect.x) * texel, std::size_t(t.rect.y), 0},
                   {std::size_t(t.rect.width) * texel, std::size_t(t.rect.height), 1},
                   std::size_t(t.rect.width) * texel, 0, std::size_t(m->width()) * texel, 0,
                   m->data(), c.wait_list(), &e);
           c.moved(t.rect.area() * texel);
           return e;
         });
  }
  return t;
}

graph::Task TileChain::download(const DeviceTile& t, map::Map& m, map::Rect r) {
  if (r.width != t.rect.width || r.height != t.rect.height || t.planes != 1)
    throw InternalError("ops::TileChain::download(): a " + std::to_string(t.rect.width) + "x" +
                        std::to_string(t.rect.height) + " tile into a " + std::to_string(r.width) +
                        "x" + std::to_string(r.height) + " rect");
  const map::Precision p = m_numerics.storage;
  const detail::TileBuffers::SlotInfo info = m_buffers->info.at(t.slot);
  return task("download " + m_name, {t}, {},
              [t, &m, r, p, info](graph::DeviceCall& c, const TileBufferAccess& b) {
                require_host_map("download", m, r, t.channels, p);
                const std::size_t texel = host_texel(m);
                auto& q = c.queue(opencl::QueueRole::download);
                cl::Event e;
                if (b.in_place(t) && info.host == &m && info.rect == r) {
                  // Zero copy: mapping makes the device's writes visible in the host map.
                  cl::Event mapped;
                  void* ptr = q.enqueueMapBuffer(b[t], CL_FALSE, CL_MAP_READ, 0, r.area() * texel,
                                                 c.wait_list(), &mapped);
                  const std::vector<cl::Event> after{mapped};
                  q.enqueueUnmapMemObject(b[t], ptr, &after, &e);
                  return e;
                }
                q.enqueueReadBufferRect(
                    b[t], CL_FALSE, {0, 0, 0}, {std::size_t(r.x) * texel, std::size_t(r.y), 0},
                    {std::size_t(r.width) * texel, std::size_t(r.height), 1},
                    std::size_t(r.width) * texel, 0, std::size_t(m.width()) * texel, 0, m.data(),
                    c.wait_list(), &e);
                c.moved(r.area() * texel);
                return e;
              });
}

void TileChain::copy(const DeviceTile& from, map::Rect part, const DeviceTile& to, int to_plane) {
  const map::Rect& f = from.rect;
  if (part.x < f.x || part.y < f.y || part.x + part.width > f.x + f.width ||
      part.y + part.height > f.y + f.height || to.rect.width != part.width ||
      to.rect.height != part.height || to.channels != from.channels || from.planes != 1 ||
      to_plane < 0 || to_plane >= to.planes)
    throw InternalError(
        "ops::TileChain::copy(): the part is not inside the tile or not the "
        "destination's size");
  const std::size_t texel = texel_bytes(from.channels);
  const std::size_t offset = std::size_t(to_plane) * to.rect.area() * texel;
  task("copy " + m_name, {from}, {to},
       [from, to, part, texel, offset](graph::DeviceCall& c, const TileBufferAccess& b) {
         const map::Rect& f = from.rect;
         cl::Event e;
         c.queue().enqueueCopyBufferRect(
             b[from], b[to], {std::size_t(part.x - f.x) * texel, std::size_t(part.y - f.y), 0},
             {offset, 0, 0}, {std::size_t(part.width) * texel, std::size_t(part.height), 1},
             std::size_t(f.width) * texel, 0, std::size_t(part.width) * texel, 0, c.wait_list(),
             &e);
         return e;
       });
}

int band_rows_within_budget(const Target& target, int height, int start, int step,
                            const std::function<std::size_t(int rows, int band)>& bytes,
                            const std::string& what) {
  std::size_t budget = SIZE_MAX;
  const auto& ex = target.executor();
  for (std::size_t d = 0; d < ex.devices().size(); ++d) budget = std::min(budget, ex.budget(d));
  auto largest = [&](int rows) {  // bands differ (the map's edges clip their halos)
    std::size_t most = 0;
    for (int b = 0; b * rows < height; ++b) most = std::max(most, bytes(rows, b));
    return most;
  };
  int rows = std::max(step, (start + step - 1) / step * step);
  while (rows > step && largest(rows) > budget) rows -= step;
  const std::size_t need = largest(rows);
  if (need > budget) {
    // MiB to a tenth: whole MiB would say "needs 2 MiB but the budget is 2 MiB".
    const auto mib = [](std::size_t b) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.1f MiB", double(b) / double(1 << 20));
      return std::string(buf);
    };
    throw graph::BudgetError(what + ": a band of " + std::to_string(rows) +
                             " rows, the fewest the op takes, needs " + mib(need) +
                             " of device memory, but the budget is " + mib(budget) +
                             "; expected a larger --memory-budget (or 0: the device's default)");
  }
  return rows;
}

}  // namespace furrow::ops
