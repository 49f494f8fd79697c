#include "furrow/ops/blur.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "furrow/error.hpp"
#include "furrow/map/tile_grid.hpp"
#include "tile_io.hpp"

namespace furrow::ops {

int blur_radius(float sigma) {
  if (!(sigma > 0.0f) || sigma > 512.0f)
    throw UsageError("ops::blur_radius(): sigma " + std::to_string(sigma) +
                     " texels is out of range; expected 0 < sigma <= 512");
  return int(std::ceil(3.0f * sigma));
}

std::vector<float> gaussian_weights(float sigma) {
  const int r = blur_radius(sigma);
  std::vector<double> w(std::size_t(2 * r + 1));
  double sum = 0;
  for (int k = -r; k <= r; ++k) {
    w[std::size_t(k + r)] = std::exp(-double(k) * k / (2.0 * double(sigma) * sigma));
    sum += w[std::size_t(k + r)];
  }
  std::vector<float> out(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) out[i] = float(w[i] / sum);
  return out;
}

map::Map blur_reference(const map::Map& in, float sigma, bool normalize_xyz) {
  if (in.channels() != 4)
    throw InputError("ops::blur_reference(): the map has " + std::to_string(in.channels()) +
                     " channel(s); expected 4 (m nx, m ny, m nz, m)");
  const int r = blur_radius(sigma), W = in.width(), H = in.height();
  const auto wt = gaussian_weights(sigma);
  map::Map src = in.converted(map::Precision::f32);
  std::vector<float> tmp(src.value_count(), 0.0f);
  const float* s = src.f32();
  // Same order of summation as kernels/blur.cl: k from -r to r, outside the map skipped.
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      float acc[4] = {0, 0, 0, 0};
      for (int k = -r; k <= r; ++k) {
        const int xx = x + k;
        if (xx < 0 || xx >= W) continue;
        for (int c = 0; c < 4; ++c)
          acc[c] += wt[std::size_t(k + r)] * s[4 * (std::size_t(y) * W + xx) + c];
      }
      for (int c = 0; c < 4; ++c) tmp[4 * (std::size_t(y) * W + x) + c] = acc[c];
    }
  map::Map out(W, H, 4);
  float* o = out.f32();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      float acc[4] = {0, 0, 0, 0};
      for (int k = -r; k <= r; ++k) {
        const int yy = y + k;
        if (yy < 0 || yy >= H) continue;
        for (int c = 0; c < 4; ++c)
          acc[c] += wt[std::size_t(k + r)] * tmp[4 * (std::size_t(yy) * W + x) + c];
      }
      if (normalize_xyz) {
        const float l = std::sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2]);
        for (int c = 0; c < 3; ++c) acc[c] = l > 0.0f ? (1.0f / l) * acc[c] : 0.0f;
      }
      for (int c = 0; c < 4; ++c) o[4 * (std::size_t(y) * W + x) + c] = acc[c];
    }
  return out;
}

namespace {
map::Map blur_once(const Target& target, const map::Map& in, float sigma, bool normalize_xyz,
                   const Numerics& nu, const Schedule& sc) {
  validate(sc);
  if (in.channels() != 4)
    throw InputError("ops::blur(): the map has " + std::to_string(in.channels()) +
                     " channel(s); expected 4 (m nx, m ny, m nz, m)");
  const int r = blur_radius(sigma);
  const auto wt = gaussian_weights(sigma);
  map::Map tmp;
  const map::Map& src = detail::in_storage(in, nu.storage, tmp);
  const map::TileGrid grid = detail::op_grid(target, in.width(), in.height(), sc, r);
  const std::size_t texel = 4 * map::bytes_per_channel(nu.storage);
  map::Map out(in.width(), in.height(), 4, nu.storage);
  std::string options = detail::base_options(nu, sc) + " -DRADIUS=" + std::to_string(r);
  if (normalize_xyz) options += " -DNORMALIZE_XYZ";
  const std::size_t tpi = std::size_t(sc.texels_per_item);
  const std::size_t wg = sc.work_group_size > 0 ? std::size_t(sc.work_group_size) : 0;
  // Work-items make 4 texels along x; in the vertical pass also TPI rows (kernels/blur.cl).
  auto round_up = [=](std::size_t items) { return wg ? (items + wg - 1) / wg * wg : items; };
  auto range_h = [=](int w, int hh) {
    return ::cl::NDRange(round_up((std::size_t(w) + 3) / 4), std::size_t(hh));
  };
  auto range_v = [=](int w, int hh) {
    return ::cl::NDRange(round_up((std::size_t(w) + 3) / 4), (std::size_t(hh) + tpi - 1) / tpi);
  };
  const ::cl::NDRange local = wg ? ::cl::NDRange(wg, 1) : ::cl::NullRange;
  std::map<int, ::cl::Buffer> weights;  // per device; only the scheduler thread touches it
  auto weights_on = [&](graph::DeviceCall& c) -> ::cl::Buffer& {
    auto it = weights.find(c.device());
    if (it == weights.end())
      it = weights
               .emplace(c.device(),
                        ::cl::Buffer(c.runtime().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                     wt.size() * sizeof(float), const_cast<float*>(wt.data())))
               .first;
    return it->second;
  };
  graph::TaskGraph g;
  for (const auto& tile : grid.tiles()) {
    const map::Rect hr = tile.halo, core = tile.core;
    const std::size_t halo_bytes = hr.area() * texel, core_bytes = core.area() * texel;
    const std::size_t device_bytes = halo_bytes +
                                     (detail::aliases(target, src, hr) ? 0 : halo_bytes) +
                                     (detail::aliases(target, out, core) ? 0 : core_bytes);
    const auto group = g.group("blur tile " + std::to_string(tile.index), device_bytes);
    auto buffers = std::make_shared<detail::TileBuffers>();
    auto up = detail::upload_task(g, group, "upload halo", buffers, 0, halo_bytes, 0, src, hr);
    auto horizontal = g.device("blur_h", group, [=, &weights_on](graph::DeviceCall& c) {
      ::cl::Kernel h = c.runtime().kernel("blur.cl", "blur_h", options);
      h.setArg(0, buffers->slots[0]);
      h.setArg(1, buffers->get(c, 1, halo_bytes));
      h.setArg(2, cl_int(hr.width));
      h.setArg(3, cl_int(hr.height));
      h.setArg(4, weights_on(c));
      ::cl::Event e;
      c.queue().enqueueNDRangeKernel(h, ::cl::NullRange, range_h(hr.width, hr.height), local,
                                     c.wait_list(), &e);
      return e;
    });
    auto vertical = g.device("blur_v", group, [=, &weights_on, &out](graph::DeviceCall& c) {
      ::cl::Kernel v = c.runtime().kernel("blur.cl", "blur_v", options);
      v.setArg(0, buffers->slots[1]);
      v.setArg(1, buffers->in_place(c, 2, core_bytes, out, core));
      v.setArg(2, cl_int(hr.width));
      v.setArg(3, cl_int(hr.height));
      v.setArg(4, cl_int(core.x - hr.x));
      v.setArg(5, cl_int(core.y - hr.y));
      v.setArg(6, cl_int(core.width));
      v.setArg(7, cl_int(core.height));
      v.setArg(8, weights_on(c));
      ::cl::Event e;
      c.queue().enqueueNDRangeKernel(v, ::cl::NullRange, range_v(core.width, core.height), local,
                                     c.wait_list(), &e);
      return e;
    });
    auto down = detail::download_task(g, group, "download blur", buffers, 2, out, core);
    up.precede(horizontal);
    horizontal.precede(vertical);
    vertical.precede(down);
  }
  target.run(g);
  return out;
}
}  // namespace

map::Map blur(const Target& target, const map::Map& in, float sigma, bool normalize_xyz,
              const Numerics& nu, const Schedule& sc) {
  validate(sc);
  return detail::with_smaller_tiles_on_oom("ops::blur()", sc, [&](const Schedule& s) {
    return blur_once(target, in, sigma, normalize_xyz, nu, s);
  });
}

}  // namespace furrow::ops
