#include "furrow/ops/blur.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "furrow/error.hpp"
#include "furrow/map/tile_grid.hpp"
#include "furrow/opencl/fault_injection.hpp"
#include "furrow/ops/tile_chain.hpp"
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

std::vector<int> box_radii(float sigma) {
  blur_radius(sigma);  // the same range check
  const double n = k_box_passes, s2 = double(sigma) * sigma;
  int wl = int(std::floor(std::sqrt(12.0 * s2 / n + 1.0)));
  if (wl % 2 == 0) --wl;
  const int wu = wl + 2;
  const int m =
      int(std::lround((12.0 * s2 - n * wl * wl - 4.0 * n * wl - 3.0 * n) / (-4.0 * wl - 4.0)));
  std::vector<int> r(k_box_passes);
  for (int i = 0; i < k_box_passes; ++i) r[std::size_t(i)] = ((i < m ? wl : wu) - 1) / 2;
  return r;
}

namespace {

// One running-sum box pass of radius r along x (dx = 1) or y, as kernels/box_blur.cl: the sums
// in fixed point (v 2^S rounded half up, S = 28 - ceil(log2(2 r + 1)), v clamped to [-4, 4]),
// exact, so that every window's sum is the same integer whichever texel the sum started at.
void box_pass(const std::vector<float>& in, std::vector<float>& out, int w, int h, int r,
              bool along_x) {
  int bits = 0;
  while ((1 << bits) < 2 * r + 1) ++bits;
  const int S = 28 - bits;
  const float scale = std::ldexp(1.0f, S), unit = (1.0f / float(2 * r + 1)) * std::ldexp(1.0f, -S);
  auto fixed = [scale](float v) {
    return int(std::floor(std::min(4.0f, std::max(-4.0f, v)) * scale + 0.5f));
  };
  const int lines = along_x ? h : w, len = along_x ? w : h;
  for (int l = 0; l < lines; ++l) {
    auto at = [&](int i) { return along_x ? std::size_t(l) * w + i : std::size_t(i) * w + l; };
    int sum[4] = {0, 0, 0, 0};
    for (int i = 0; i <= r && i < len; ++i)
      for (int c = 0; c < 4; ++c) sum[c] += fixed(in[4 * at(i) + c]);
    for (int i = 0; i < len; ++i) {
      for (int c = 0; c < 4; ++c) out[4 * at(i) + c] = float(sum[c]) * unit;
      if (i + r + 1 < len)
        for (int c = 0; c < 4; ++c) sum[c] += fixed(in[4 * at(i + r + 1) + c]);
      if (i - r >= 0)
        for (int c = 0; c < 4; ++c) sum[c] -= fixed(in[4 * at(i - r) + c]);
    }
  }
}

}  // namespace

map::Map box_blur_reference(const map::Map& in, float sigma, bool normalize_xyz) {
  if (in.channels() != 4)
    throw InputError("ops::box_blur_reference(): the map has " + std::to_string(in.channels()) +
                     " channel(s); expected 4 (m nx, m ny, m nz, m)");
  const auto radii = box_radii(sigma);
  const int w = in.width(), h = in.height();
  const map::Map src = in.converted(map::Precision::f32);
  std::vector<float> a(src.f32(), src.f32() + src.value_count()), b(a.size());
  for (int axis = 0; axis < 2; ++axis)
    for (int r : radii) {
      box_pass(a, b, w, h, r, axis == 0);
      a.swap(b);
    }
  map::Map out(w, h, 4);
  for (std::size_t i = 0; i < out.texel_count(); ++i) {
    float* o = out.f32() + 4 * i;
    for (int c = 0; c < 4; ++c) o[c] = a[4 * i + std::size_t(c)];
    if (normalize_xyz) {
      const float l = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
      for (int c = 0; c < 3; ++c) o[c] = l > 0.0f ? (1.0f / l) * o[c] : 0.0f;
    }
  }
  return out;
}

int blur_halo(float sigma, const Numerics& nu) {
  if (blur_algorithm_for(nu.blur, sigma) == BlurAlgorithm::direct) return blur_radius(sigma);
  int halo = 0;
  for (int r : box_radii(sigma)) halo += r;
  return halo;
}

namespace {

void require_blur_tiles(const DeviceTile& in, const DeviceTile& out) {
  const map::Rect &i = in.rect, &o = out.rect;
  if (in.channels != 4 || out.channels != 4 || in.planes != 1 || out.planes != 1 || o.x < i.x ||
      o.y < i.y || o.x + o.width > i.x + i.width || o.y + o.height > i.y + i.height)
    throw InternalError(
        "ops::blur(): the output tile must lie inside the input tile, both with "
        "4 channels");
}

// The rows of `in` that the output's rows need: out's rows grown by `halo`, inside in's.
map::Rect pass_rows(const DeviceTile& in, const DeviceTile& out, int halo) {
  const int y0 = std::max(in.rect.y, out.rect.y - halo);
  const int y1 = std::min(in.rect.y + in.rect.height, out.rect.y + out.rect.height + halo);
  return {in.rect.x, y0, in.rect.width, y1 - y0};
}

// box5: one kernel for the five passes along x (a work-item per four rows) and one for the five
// along y (per four columns of the output), ping-ponging between two buffers (never the input,
// which may be the host map itself); the last pass writes the output.
void box_blur_chain(TileChain& chain, const DeviceTile& in, const DeviceTile& out, float sigma,
                    bool normalize_xyz) {
  static_assert(k_box_passes == 5, "kernels/box_blur.cl runs five passes per axis");
  const auto radii = box_radii(sigma);
  int halo = 0;
  for (int r : radii) halo += r;
  const map::Rect hr = pass_rows(in, out, halo);
  const Schedule& sc = chain.schedule();
  std::string options = detail::base_options(chain.numerics(), sc);
  if (normalize_xyz) options += " -DNORMALIZE_XYZ";
  const std::size_t wg = sc.work_group_size > 0 ? std::size_t(sc.work_group_size) : 0;
  auto range = [=](int items) {
    return cl::NDRange(wg ? (std::size_t(items) + wg - 1) / wg * wg : std::size_t(items));
  };
  const cl::NDRange local = wg ? cl::NDRange(wg) : cl::NullRange;
  auto set_radii = [radii](cl::Kernel& k, cl_uint first) {
    for (cl_uint i = 0; i < cl_uint(k_box_passes); ++i) k.setArg(first + i, cl_int(radii[i]));
  };
  const DeviceTile a = chain.tile(hr, 4), b = chain.tile(hr, 4);
  const int first = (hr.y - in.rect.y) * in.rect.width;
  chain.task("box5_h", {in}, {a, b}, [=](graph::DeviceCall& c, const TileBufferAccess& buf) {
    cl::Kernel k = c.runtime().kernel("box_blur.cl", "box5_h", options);
    k.setArg(0, buf[in]);
    k.setArg(1, buf[a]);
    k.setArg(2, buf[b]);
    k.setArg(3, cl_int(hr.width));
    k.setArg(4, cl_int(hr.height));
    set_radii(k, 5);
    k.setArg(10, cl_int(first));
    cl::Event e;
    opencl::fault_point(opencl::FaultSite::launch, "ops::blur()", "clEnqueueNDRangeKernel");
    c.queue().enqueueNDRangeKernel(k, cl::NullRange, range((hr.height + 3) / 4), local,
                                   c.wait_list(), &e);
    return e;
  });
  const map::Rect core = out.rect;
  chain.task("box5_v", {a, b}, {a, b, out}, [=](graph::DeviceCall& c, const TileBufferAccess& buf) {
    cl::Kernel k = c.runtime().kernel("box_blur.cl", "box5_v", options);
    k.setArg(0, buf[a]);
    k.setArg(1, buf[b]);
    k.setArg(2, buf[out]);
    k.setArg(3, cl_int(hr.width));
    k.setArg(4, cl_int(hr.height));
    k.setArg(5, cl_int(core.x - hr.x));
    k.setArg(6, cl_int(core.width));
    k.setArg(7, cl_int(core.y - hr.y));
    k.setArg(8, cl_int(core.y - hr.y + core.height));
    k.setArg(9, cl_int(core.width));
    set_radii(k, 10);
    cl::Event e;
    opencl::fault_point(opencl::FaultSite::launch, "ops::blur()", "clEnqueueNDRangeKernel");
    c.queue().enqueueNDRangeKernel(k, cl::NullRange, range((core.width + 3) / 4), local,
                                   c.wait_list(), &e);
    return e;
  });
  chain.release(a);
  chain.release(b);
}

void direct_blur_chain(TileChain& chain, const DeviceTile& in, const DeviceTile& out, float sigma,
                       bool normalize_xyz) {
  const int r = blur_radius(sigma);
  const Schedule& sc = chain.schedule();
  std::string options =
      detail::base_options(chain.numerics(), sc) + " -DRADIUS=" + std::to_string(r);
  if (normalize_xyz) options += " -DNORMALIZE_XYZ";
  const std::size_t tpi = std::size_t(sc.texels_per_item);
  // Groups are one row high. Work-group size 0 takes the driver's preferred width: left to
  // itself, PoCL 3.1 picks 256 x 16 groups for these 2D ranges, whose private rows overflow its
  // worker thread's stack in blur_v at 16 texels per item (a segfault).
  auto width_of = [wg_size = sc.work_group_size](const cl::Kernel& k, graph::DeviceCall& c) {
    if (wg_size > 0) return std::size_t(wg_size);
    return std::max<std::size_t>(
        1, k.getWorkGroupInfo<CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE>(c.runtime().device()));
  };
  // Work-items make 4 texels along x; in the vertical pass also TPI rows (kernels/blur.cl).
  auto range_h = [=](int w, int hh, std::size_t wg) {
    return cl::NDRange(((std::size_t(w) + 3) / 4 + wg - 1) / wg * wg, std::size_t(hh));
  };
  auto range_v = [=](int w, int hh, std::size_t wg) {
    return cl::NDRange(((std::size_t(w) + 3) / 4 + wg - 1) / wg * wg,
                       (std::size_t(hh) + tpi - 1) / tpi);
  };
  // The weights, a buffer per device; only the scheduler thread touches the map.
  struct Weights {
    std::vector<float> taps;
    std::map<int, cl::Buffer> buffers;
    cl::Buffer& on(graph::DeviceCall& c) {
      auto it = buffers.find(c.device());
      if (it == buffers.end()) {
        opencl::fault_point(opencl::FaultSite::allocation, "ops::blur()", "clCreateBuffer");
        it = buffers
                 .emplace(c.device(),
                          cl::Buffer(c.runtime().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                     taps.size() * sizeof(float), taps.data()))
                 .first;
      }
      return it->second;
    }
  };
  auto weights = std::make_shared<Weights>();
  weights->taps = gaussian_weights(sigma);
  const map::Rect hr = pass_rows(in, out, r), core = out.rect;
  const DeviceTile tmp = chain.tile(hr, 4);
  const int first = (hr.y - in.rect.y) * in.rect.width;
  chain.task("blur_h", {in}, {tmp}, [=](graph::DeviceCall& c, const TileBufferAccess& buf) {
    cl::Kernel h = c.runtime().kernel("blur.cl", "blur_h", options);
    h.setArg(0, buf[in]);
    h.setArg(1, buf[tmp]);
    h.setArg(2, cl_int(hr.width));
    h.setArg(3, cl_int(hr.height));
    h.setArg(4, weights->on(c));
    h.setArg(5, cl_int(first));
    cl::Event e;
    const std::size_t wg = width_of(h, c);
    opencl::fault_point(opencl::FaultSite::launch, "ops::blur()", "clEnqueueNDRangeKernel");
    c.queue().enqueueNDRangeKernel(h, cl::NullRange, range_h(hr.width, hr.height, wg),
                                   cl::NDRange(wg, 1), c.wait_list(), &e);
    return e;
  });
  chain.task("blur_v", {tmp}, {out}, [=](graph::DeviceCall& c, const TileBufferAccess& buf) {
    cl::Kernel v = c.runtime().kernel("blur.cl", "blur_v", options);
    v.setArg(0, buf[tmp]);
    v.setArg(1, buf[out]);
    v.setArg(2, cl_int(hr.width));
    v.setArg(3, cl_int(hr.height));
    v.setArg(4, cl_int(core.x - hr.x));
    v.setArg(5, cl_int(core.y - hr.y));
    v.setArg(6, cl_int(core.width));
    v.setArg(7, cl_int(core.height));
    v.setArg(8, weights->on(c));
    cl::Event e;
    const std::size_t wg = width_of(v, c);
    opencl::fault_point(opencl::FaultSite::launch, "ops::blur()", "clEnqueueNDRangeKernel");
    c.queue().enqueueNDRangeKernel(v, cl::NullRange, range_v(core.width, core.height, wg),
                                   cl::NDRange(wg, 1), c.wait_list(), &e);
    return e;
  });
  chain.release(tmp);
}

// The one-call blur: a chain per tile of the op's grid (upload the halo, blur, download the
// core, which on zero-copy devices the blur writes in place).
map::Map blur_once(const Target& target, const map::Map& in, float sigma, bool normalize_xyz,
                   const Numerics& nu, const Schedule& sc) {
  map::Map tmp;
  const map::Map& src = detail::in_storage(in, nu.storage, tmp);
  const map::TileGrid grid =
      detail::op_grid(target, in.width(), in.height(), sc, blur_halo(sigma, nu));
  map::Map out(in.width(), in.height(), 4, nu.storage);
  graph::TaskGraph g;
  for (const auto& tile : grid.tiles()) {
    TileChain chain(target, g, "blur tile " + std::to_string(tile.index), nu, sc);
    const DeviceTile halo = chain.upload(src, tile.halo, 4, src.width());
    const DeviceTile core = chain.host_tile(out, tile.core, 4, out.width());
    blur(chain, halo, core, sigma, normalize_xyz);
    chain.download(core, out, tile.core);
  }
  target.run(g);
  return out;
}

}  // namespace

void blur(TileChain& chain, const DeviceTile& in, const DeviceTile& out, float sigma,
          bool normalize_xyz) {
  require_blur_tiles(in, out);
  if (blur_algorithm_for(chain.numerics().blur, sigma) == BlurAlgorithm::box5)
    box_blur_chain(chain, in, out, sigma, normalize_xyz);
  else
    direct_blur_chain(chain, in, out, sigma, normalize_xyz);
}

map::Map blur(const Target& target, const map::Map& in, float sigma, bool normalize_xyz,
              const Numerics& nu, const Schedule& sc) {
  validate(sc);
  if (in.channels() != 4)
    throw InputError("ops::blur(): the map has " + std::to_string(in.channels()) +
                     " channel(s); expected 4 (m nx, m ny, m nz, m)");
  blur_radius(sigma);  // the range check, before any tile
  return detail::with_smaller_tiles_on_oom("ops::blur()", sc, [&](const Schedule& s) {
    return blur_once(target, in, sigma, normalize_xyz, nu, s);
  });
}

}  // namespace furrow::ops
