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
#include "furrow/opencl/fault_injection.hpp"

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

cl::Buffer& TileBuffers::at(graph::DeviceCall& call, std::size_t slot) {
  // Every slot's place made at once, before any reference into `slots` is handed out: the
  // table is complete when the graph runs.
  if (slots.size() < info.size()) {
    slots.resize(info.size());
    aliased.resize(info.size(), 0);
  }
  const SlotInfo& i = info.at(slot);
  return i.host ? in_place(call, slot, i.bytes, *i.host, i.rect) : get(call, slot, i.bytes);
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
    opencl::fault_point(opencl::FaultSite::allocation, "ops::TileIo", "clCreateBuffer");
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
    if (it == state->buffers.end()) {
      opencl::fault_point(opencl::FaultSite::allocation, "ops::TileIo", "clCreateBuffer");
      it = state->buffers
               .emplace(c.device(),
                        cl::Buffer(c.runtime().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                   state->flat.size() * sizeof(float), state->flat.data()))
               .first;
    }
    k.setArg(a++, cl_int(K));
    k.setArg(a++, cl_int(R));
    k.setArg(a++, it->second);
    k.setArg(a++, cl_int(nlerp ? 1 : 0));
    if (has_gain) k.setArg(a, g);
  };
}

void elementwise(TileChain& chain, const std::string& kernel_name,
                 const std::vector<const DeviceTile*>& inputs, const DeviceTile& out,
                 const ExtraArgs& set_extra, int texels_per_item) {
  const std::size_t n = out.texels();
  std::vector<DeviceTile> reads;
  std::vector<int> present;  // per input: 1 when given
  for (const DeviceTile* t : inputs) {
    present.push_back(t != nullptr);
    if (!t) continue;
    if (t->rect.width != out.rect.width || t->rect.height != out.rect.height)
      throw InternalError("ops::" + kernel_name + "(): an input tile is " +
                          std::to_string(t->rect.width) + "x" + std::to_string(t->rect.height) +
                          " but the output is " + std::to_string(out.rect.width) + "x" +
                          std::to_string(out.rect.height));
    reads.push_back(*t);
  }
  const std::string options = base_options(chain.numerics(), chain.schedule());
  const Schedule sc = chain.schedule();
  const std::size_t per = std::size_t(texels_per_item > 0 ? texels_per_item : sc.texels_per_item);
  chain.task(kernel_name, reads, {out}, [=](graph::DeviceCall& c, const TileBufferAccess& b) {
    cl::Kernel kernel = c.runtime().kernel("quaternion_ops.cl", kernel_name, options);
    int arg = 0;
    std::size_t next = 0;
    // An absent input (no regions) gets the output's buffer, which the kernel never
    // reads then.
    for (int p : present) kernel.setArg(arg++, p ? b[reads[next++]] : b[out]);
    kernel.setArg(arg++, b[out]);
    kernel.setArg(arg++, cl_int(n));
    if (set_extra) set_extra(c, kernel, arg);
    const std::size_t items = (n + per - 1) / per;
    cl::Event e;
    opencl::fault_point(opencl::FaultSite::launch, "ops::TileIo", "clEnqueueNDRangeKernel");
    c.queue().enqueueNDRangeKernel(kernel, cl::NullRange, global_1d(items, sc), local_1d(sc),
                                   c.wait_list(), &e);
    return e;
  });
}

namespace {
// The one-call op: a chain per tile of the op's grid (upload the inputs, the kernel, download
// the output, which on zero-copy devices the kernel writes in place).
map::Map run_elementwise_once(const Target& target, const std::string& kernel_name,
                              const std::vector<PlaneGroup>& inputs, int width, int height,
                              int out_channels, const Numerics& nu, const Schedule& sc,
                              const ExtraArgs& set_extra, int texels_per_item) {
  const map::TileGrid grid = op_grid(target, width, height, sc, 0);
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
    TileChain chain(target, g, kernel_name + " tile " + std::to_string(tile.index), nu, sc);
    std::vector<DeviceTile> tiles(host.size());
    std::vector<const DeviceTile*> args;
    for (std::size_t gi = 0; gi < host.size(); ++gi) {
      if (host[gi].empty()) {
        args.push_back(nullptr);
        continue;
      }
      tiles[gi] = chain.upload_planes(host[gi], tile.core, host[gi][0]->channels(), width);
      args.push_back(&tiles[gi]);
    }
    const DeviceTile result = chain.host_tile(out, tile.core, out_channels, width);
    elementwise(chain, kernel_name, args, result, set_extra, texels_per_item);
    chain.download(result, out, tile.core);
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
