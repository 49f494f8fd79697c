#include "tile_io.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <map>
#include <memory>

#include <cstdio>
#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/opencl/cl_error.hpp"

namespace furrow::ops::detail {

const map::Map& in_storage(const map::Map& m, map::Precision p, map::Map& tmp) {
  if (m.precision() == p) return m;
  tmp = m.converted(p);
  return tmp;
}

std::string base_options(const Numerics& nu, const Schedule& sc) {
  std::string o = "-cl-std=CL1.2 -DTPI=" + std::to_string(sc.texels_per_item);
  if (nu.storage == map::Precision::f16) o += " -DSTORAGE_HALF";
  return o;
}

cl::NDRange global_1d(std::size_t items, const Schedule& sc) {
  const std::size_t wg = sc.work_group_size > 0 ? std::size_t(sc.work_group_size) : 1;
  return cl::NDRange((items + wg - 1) / wg * wg);
}

cl::NDRange local_1d(const Schedule& sc) {
  return sc.work_group_size > 0 ? cl::NDRange(std::size_t(sc.work_group_size)) : cl::NullRange;
}

namespace {
bool out_of_device_memory(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const graph::BudgetError&) {
    return true;
  } catch (const opencl::ClError& c) {
    return c.code() == CL_MEM_OBJECT_ALLOCATION_FAILURE || c.code() == CL_OUT_OF_RESOURCES ||
           c.code() == CL_OUT_OF_HOST_MEMORY;
  } catch (...) {
    return false;
  }
}
}  // namespace

map::Map with_smaller_tiles_on_oom(const char* op_name, const Schedule& schedule,
                                   const std::function<map::Map(const Schedule&)>& op) {
  try {
    return op(schedule);
  } catch (...) {
    const auto first = std::current_exception();
    if (!out_of_device_memory(first) || schedule.tile_size / 2 < 16) throw;
    Schedule smaller = schedule;
    smaller.tile_size = schedule.tile_size / 2;
    std::fprintf(stderr,
                 "warning: %s: device memory ran out with %d-texel tiles; retrying once with %d\n",
                 op_name, schedule.tile_size, smaller.tile_size);
    try {
      return op(smaller);
    } catch (const std::exception& e) {
      if (!out_of_device_memory(std::current_exception())) throw;
      throw DeviceError(std::string(op_name) + ": device memory ran out with tiles of " +
                        std::to_string(schedule.tile_size) + " and of " +
                        std::to_string(smaller.tile_size) + " texels (" + e.what() +
                        "); raise --memory-budget or lower --tile-size");
    }
  }
}

void require_shape(const char* op, const char* what, const map::Map& m, int width, int height,
                   int channels) {
  if (m.width() != width || m.height() != height || (channels > 0 && m.channels() != channels))
    throw InputError(std::string("ops::") + op + "(): " + what + " is " +
                     std::to_string(m.width()) + "x" + std::to_string(m.height()) + " with " +
                     std::to_string(m.channels()) + " channel(s); expected " +
                     std::to_string(width) + "x" + std::to_string(height) +
                     (channels > 0 ? " with " + std::to_string(channels) + " channel(s)" : ""));
}

cl::Buffer& TileBuffers::get(graph::DeviceCall& call, std::size_t slot, std::size_t bytes) {
  if (slots.size() <= slot) {
    slots.resize(slot + 1);
    aliased.resize(slot + 1, 0);
  }
  if (!slots[slot]()) slots[slot] = call.buffer(bytes);
  return slots[slot];
}

namespace {
bool zero_copy_device(const opencl::Runtime& rt) {
  const char* env = std::getenv("FURROW_ZERO_COPY");
  return rt.info().host_unified_memory && !(env && std::string(env) == "0");
}
bool contiguous(const map::Map& m, const map::Rect& r) {
  return r.x == 0 && r.width == m.width();
}
}  // namespace

cl::Buffer& TileBuffers::in_place(graph::DeviceCall& call, std::size_t slot, std::size_t bytes,
                                  const map::Map& m, const map::Rect& r) {
  if (slots.size() <= slot) {
    slots.resize(slot + 1);
    aliased.resize(slot + 1, 0);
  }
  if (slots[slot]()) return slots[slot];
  const std::size_t texel = std::size_t(m.channels()) * map::bytes_per_channel(m.precision());
  if (zero_copy_device(call.runtime()) && contiguous(m, r) && r.area() * texel == bytes) {
    auto* base = static_cast<unsigned char*>(const_cast<void*>(m.data()));
    slots[slot] = cl::Buffer(call.runtime().context(), CL_MEM_USE_HOST_PTR | CL_MEM_READ_WRITE,
                             bytes, base + std::size_t(r.y) * std::size_t(m.width()) * texel);
    aliased[slot] = 1;
    return slots[slot];
  }
  return get(call, slot, bytes);
}

bool zero_copy(const Target& target) {
  for (const auto* d : target.executor().devices())
    if (!zero_copy_device(*d)) return false;
  return true;
}

bool aliases(const Target& target, const map::Map& m, const map::Rect& r) {
  return zero_copy(target) && contiguous(m, r);
}

map::TileGrid op_grid(const Target& target, int width, int height, const Schedule& sc, int halo) {
  return zero_copy(target) ? map::TileGrid::bands(width, height, sc.tile_size, halo)
                           : map::TileGrid(width, height, sc.tile_size, halo);
}

namespace {
std::array<std::size_t, 3> rect_origin(const map::Rect& r, std::size_t texel) {
  return {std::size_t(r.x) * texel, std::size_t(r.y), 0};
}
std::array<std::size_t, 3> rect_region(const map::Rect& r, std::size_t texel) {
  return {std::size_t(r.width) * texel, std::size_t(r.height), 1};
}
}  // namespace

graph::Task upload_task(graph::TaskGraph& g, graph::GroupId group, const std::string& name,
                        std::shared_ptr<TileBuffers> buffers, std::size_t slot,
                        std::size_t slot_bytes, std::size_t offset, const map::Map& m,
                        const map::Rect& r) {
  return g.device(name, group, [=, &m](graph::DeviceCall& c) {
    const std::size_t texel = std::size_t(m.channels()) * map::bytes_per_channel(m.precision());
    cl::Event e;
    if (offset == 0) {
      buffers->in_place(c, slot, slot_bytes, m, r);
      if (buffers->is_aliased(slot)) {  // zero copy: nothing to move, only the order to keep
        c.queue(opencl::QueueRole::upload).enqueueMarkerWithWaitList(c.wait_list(), &e);
        return e;
      }
    }
    cl::Buffer& b = buffers->get(c, slot, slot_bytes);
    c.queue(opencl::QueueRole::upload)
        .enqueueWriteBufferRect(b, CL_FALSE, {offset, 0, 0}, rect_origin(r, texel),
                                rect_region(r, texel), std::size_t(r.width) * texel, 0,
                                std::size_t(m.width()) * texel, 0, m.data(), c.wait_list(), &e);
    c.moved(r.area() * texel);
    return e;
  });
}

graph::Task download_task(graph::TaskGraph& g, graph::GroupId group, const std::string& name,
                          std::shared_ptr<TileBuffers> buffers, std::size_t slot, map::Map& m,
                          const map::Rect& r) {
  return g.device(name, group, [=, &m](graph::DeviceCall& c) {
    const std::size_t texel = std::size_t(m.channels()) * map::bytes_per_channel(m.precision());
    cl::Event e;
    if (buffers->is_aliased(slot)) {
      // Zero copy: mapping makes the device's writes visible in the host map; nothing moves.
      auto& q = c.queue(opencl::QueueRole::download);
      cl::Event mapped;
      void* p = q.enqueueMapBuffer(buffers->slots[slot], CL_FALSE, CL_MAP_READ, 0, r.area() * texel,
                                   c.wait_list(), &mapped);
      const std::vector<cl::Event> after{mapped};
      q.enqueueUnmapMemObject(buffers->slots[slot], p, &after, &e);
      return e;
    }
    c.queue(opencl::QueueRole::download)
        .enqueueReadBufferRect(buffers->slots.at(slot), CL_FALSE, {0, 0, 0}, rect_origin(r, texel),
                               rect_region(r, texel), std::size_t(r.width) * texel, 0,
                               std::size_t(m.width()) * texel, 0, m.data(), c.wait_list(), &e);
    c.moved(r.area() * texel);
    return e;
  });
}

void check_blend_weights(const char* op, const std::vector<std::vector<float>>& weights,
                         std::size_t K, std::size_t R) {
  const std::size_t cols = std::max<std::size_t>(1, R);
  if (weights.size() != K)
    throw InputError(std::string("ops::") + op + "(): " + std::to_string(weights.size()) +
                     " weight rows for " + std::to_string(K) +
                     " detail maps; expected one row per expression");
  for (const auto& row : weights)
    if (row.size() != cols)
      throw InputError(std::string("ops::") + op + "(): a weight row has " +
                       std::to_string(row.size()) + " entries; expected " + std::to_string(cols) +
                       " (one per region)");
}

float blend_weight_at(const std::vector<map::Map>& regions,
                      const std::vector<std::vector<float>>& weights, std::size_t k,
                      std::size_t i) {
  if (regions.empty()) return weights[k][0];
  float w = 0.0f;
  for (std::size_t r = 0; r < regions.size(); ++r) w += regions[r].get(i) * weights[k][r];
  return w;
}

ExtraArgs blend_args(const std::vector<std::vector<float>>& weights, std::size_t K, std::size_t R,
                     bool nlerp, const float* gain) {
  struct State {
    std::vector<float> flat;
    std::map<int, cl::Buffer> buffers;  // per device; the scheduler thread alone touches it
  };
  auto state = std::make_shared<State>();
  for (const auto& row : weights) state->flat.insert(state->flat.end(), row.begin(), row.end());
  const bool has_gain = gain != nullptr;
  const float g = gain ? *gain : 1.0f;
  return [=](graph::DeviceCall& c, cl::Kernel& k, int a) {
    auto it = state->buffers.find(c.device());
    if (it == state->buffers.end())
      it = state->buffers
               .emplace(c.device(),
                        cl::Buffer(c.runtime().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                   state->flat.size() * sizeof(float), state->flat.data()))
               .first;
    k.setArg(a++, cl_int(K));
    k.setArg(a++, cl_int(R));
    k.setArg(a++, it->second);
    k.setArg(a++, cl_int(nlerp ? 1 : 0));
    if (has_gain) k.setArg(a, g);
  };
}

namespace {
map::Map run_elementwise_once(const Target& target, const std::string& kernel_name,
                              const std::vector<PlaneGroup>& inputs, int width, int height,
                              int out_channels, const Numerics& nu, const Schedule& sc,
                              const ExtraArgs& set_extra, int texels_per_item) {
  const map::TileGrid grid = op_grid(target, width, height, sc, 0);
  const std::size_t bpc = map::bytes_per_channel(nu.storage);
  const std::string options = base_options(nu, sc);
  map::Map out(width, height, out_channels, nu.storage);
  // Inputs converted to the storage precision once, not per tile.
  std::vector<std::vector<map::Map>> converted(inputs.size());
  std::vector<std::vector<const map::Map*>> host(inputs.size());
  for (std::size_t g = 0; g < inputs.size(); ++g) {
    converted[g].resize(inputs[g].maps.size());
    for (std::size_t k = 0; k < inputs[g].maps.size(); ++k)
      host[g].push_back(&in_storage(*inputs[g].maps[k], nu.storage, converted[g][k]));
  }
  graph::TaskGraph g;
  for (const auto& tile : grid.tiles()) {
    const std::size_t n = tile.core.area();
    // A slot per input group (4 bytes for an empty one), then the output.
    std::vector<std::size_t> slot_bytes;
    std::size_t total = 0;  // device memory: what is not used in place
    for (const auto& h : host) {
      slot_bytes.push_back(h.empty() ? 4 : h.size() * n * std::size_t(h[0]->channels()) * bpc);
      if (!(h.size() == 1 && aliases(target, *h[0], tile.core))) total += slot_bytes.back();
    }
    slot_bytes.push_back(n * std::size_t(out_channels) * bpc);
    if (!aliases(target, out, tile.core)) total += slot_bytes.back();
    const auto group = g.group(kernel_name + " tile " + std::to_string(tile.index), total);
    auto buffers = std::make_shared<TileBuffers>();
    std::vector<graph::Task> uploads;
    for (std::size_t gi = 0; gi < host.size(); ++gi) {
      const std::size_t channels = host[gi].empty() ? 1 : std::size_t(host[gi][0]->channels());
      for (std::size_t k = 0; k < host[gi].size(); ++k)
        uploads.push_back(upload_task(g, group, "upload " + kernel_name, buffers, gi,
                                      slot_bytes[gi], k * n * channels * bpc, *host[gi][k],
                                      tile.core));
    }
    const std::size_t out_slot = host.size();
    auto launch = g.device(kernel_name, group, [=, &set_extra, &out](graph::DeviceCall& c) {
      cl::Kernel kernel = c.runtime().kernel("quaternion_ops.cl", kernel_name, options);
      for (std::size_t gi = 0; gi < out_slot; ++gi) buffers->get(c, gi, slot_bytes[gi]);
      buffers->in_place(c, out_slot, slot_bytes[out_slot], out, tile.core);
      int arg = 0;
      for (std::size_t gi = 0; gi <= out_slot; ++gi) kernel.setArg(arg++, buffers->slots[gi]);
      kernel.setArg(arg++, cl_int(n));
      if (set_extra) set_extra(c, kernel, arg);
      const std::size_t per =
          std::size_t(texels_per_item > 0 ? texels_per_item : sc.texels_per_item);
      const std::size_t items = (n + per - 1) / per;
      cl::Event e;
      c.queue().enqueueNDRangeKernel(kernel, cl::NullRange, global_1d(items, sc), local_1d(sc),
                                     c.wait_list(), &e);
      return e;
    });
    for (auto& u : uploads) u.precede(launch);
    auto down =
        download_task(g, group, "download " + kernel_name, buffers, out_slot, out, tile.core);
    launch.precede(down);
  }
  target.run(g);
  return out;
}
}  // namespace

map::Map run_elementwise(const Target& target, const std::string& kernel_name,
                         const std::vector<PlaneGroup>& inputs, int width, int height,
                         int out_channels, const Numerics& nu, const Schedule& sc,
                         const ExtraArgs& set_extra, int texels_per_item) {
  validate(sc);
  const std::string name = "ops::" + kernel_name + "()";
  return with_smaller_tiles_on_oom(name.c_str(), sc, [&](const Schedule& s) {
    return run_elementwise_once(target, kernel_name, inputs, width, height, out_channels, nu, s,
                                set_extra, texels_per_item);
  });
}

}  // namespace furrow::ops::detail
