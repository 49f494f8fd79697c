#include "tile_io.hpp"

#include <algorithm>
#include <array>

#include "furrow/cl/cl_error.hpp"
#include "furrow/error.hpp"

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

void write_rect(::cl::CommandQueue& q, const ::cl::Buffer& buf, std::size_t offset,
                const map::Map& m, const map::Rect& r) {
  const std::size_t texel = std::size_t(m.channels()) * map::bytes_per_channel(m.precision());
  const std::array<std::size_t, 3> buffer_origin{offset, 0, 0};
  const std::array<std::size_t, 3> host_origin{std::size_t(r.x) * texel, std::size_t(r.y), 0};
  const std::array<std::size_t, 3> region{std::size_t(r.width) * texel, std::size_t(r.height), 1};
  q.enqueueWriteBufferRect(buf, CL_FALSE, buffer_origin, host_origin, region,
                           std::size_t(r.width) * texel, 0, std::size_t(m.width()) * texel, 0,
                           m.data());
}

void read_rect(::cl::CommandQueue& q, const ::cl::Buffer& buf, map::Map& m, const map::Rect& r) {
  const std::size_t texel = std::size_t(m.channels()) * map::bytes_per_channel(m.precision());
  const std::array<std::size_t, 3> buffer_origin{0, 0, 0};
  const std::array<std::size_t, 3> host_origin{std::size_t(r.x) * texel, std::size_t(r.y), 0};
  const std::array<std::size_t, 3> region{std::size_t(r.width) * texel, std::size_t(r.height), 1};
  q.enqueueReadBufferRect(buf, CL_TRUE, buffer_origin, host_origin, region,
                          std::size_t(r.width) * texel, 0, std::size_t(m.width()) * texel, 0,
                          m.data());
}

::cl::NDRange global_1d(std::size_t items, const Schedule& sc) {
  const std::size_t wg = sc.work_group_size > 0 ? std::size_t(sc.work_group_size) : 1;
  return ::cl::NDRange((items + wg - 1) / wg * wg);
}

::cl::NDRange local_1d(const Schedule& sc) {
  return sc.work_group_size > 0 ? ::cl::NDRange(std::size_t(sc.work_group_size))
                                 : ::cl::NullRange;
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

map::Map run_elementwise(cl::Runtime& rt, const std::string& kernel_name,
                         const std::vector<PlaneGroup>& inputs, int width, int height,
                         int out_channels, const Numerics& nu, const Schedule& sc,
                         const std::function<void(::cl::Kernel&, int)>& set_extra) {
  validate(sc);
  const map::TileGrid grid(width, height, sc.tile_size, 0);
  const std::size_t tile_texels = std::size_t(std::min(sc.tile_size, width)) *
                                  std::size_t(std::min(sc.tile_size, height));
  const std::size_t bpc = map::bytes_per_channel(nu.storage);
  const std::string where = "ops::" + kernel_name + "()";
  map::Map out(width, height, out_channels, nu.storage);
  try {
    // Inputs converted to the storage precision once, not per tile.
    std::vector<std::vector<map::Map>> converted(inputs.size());
    std::vector<std::vector<const map::Map*>> host(inputs.size());
    std::vector<::cl::Buffer> buffers;
    for (std::size_t g = 0; g < inputs.size(); ++g) {
      converted[g].resize(inputs[g].maps.size());
      for (std::size_t k = 0; k < inputs[g].maps.size(); ++k)
        host[g].push_back(&in_storage(*inputs[g].maps[k], nu.storage, converted[g][k]));
      const std::size_t channels = inputs[g].maps.empty() ? 1 : inputs[g].maps[0]->channels();
      const std::size_t planes = std::max<std::size_t>(1, inputs[g].maps.size());
      const std::size_t bytes = inputs[g].maps.empty() ? 4 : planes * tile_texels * channels * bpc;
      buffers.emplace_back(rt.context(), CL_MEM_READ_ONLY, bytes);
    }
    ::cl::Buffer out_buf(rt.context(), CL_MEM_WRITE_ONLY,
                         tile_texels * std::size_t(out_channels) * bpc);
    ::cl::Kernel kernel = rt.kernel("quaternion_ops.cl", kernel_name, base_options(nu, sc));
    auto& q = rt.queue();
    for (const auto& tile : grid.tiles()) {
      const std::size_t n = tile.core.area();
      for (std::size_t g = 0; g < inputs.size(); ++g) {
        const std::size_t channels = host[g].empty() ? 1 : std::size_t(host[g][0]->channels());
        for (std::size_t k = 0; k < host[g].size(); ++k)
          write_rect(q, buffers[g], k * n * channels * bpc, *host[g][k], tile.core);
      }
      int arg = 0;
      for (auto& b : buffers) kernel.setArg(arg++, b);
      kernel.setArg(arg++, out_buf);
      kernel.setArg(arg++, cl_int(n));
      if (set_extra) set_extra(kernel, arg);
      const std::size_t items = (n + std::size_t(sc.texels_per_item) - 1) /
                                std::size_t(sc.texels_per_item);
      q.enqueueNDRangeKernel(kernel, ::cl::NullRange, global_1d(items, sc), local_1d(sc));
      read_rect(q, out_buf, out, tile.core);
    }
  } catch (const ::cl::Error& e) {
    cl::rethrow(e, where.c_str());
  }
  return out;
}

}  // namespace furrow::ops::detail
