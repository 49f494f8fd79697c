#include "furrow/ops/gather.hpp"

#include <algorithm>
#include <functional>
#include <memory>
#include <string>

#include "furrow/error.hpp"
#include "furrow/graph/task_graph.hpp"
#include "furrow/opencl/fault_injection.hpp"
#include "tile_io.hpp"

namespace furrow::ops {
namespace {

constexpr const char* k_program = "gather.cl";

// Double arithmetic where the device has it, as the references compute (kernels/gather.cl).
std::string options(graph::DeviceCall& c) {
  return c.runtime().info().fp64 ? "-cl-std=CL1.2 -DGATHER_FP64" : "-cl-std=CL1.2";
}

// A host array as a read-only device buffer: in place on a zero-copy device (the array outlives
// the run), else copied when made. An empty array gives a small buffer no kernel reads.
template <class T>
cl::Buffer input(graph::DeviceCall& c, const std::vector<T>& v, bool in_place) {
  static const unsigned char none[16] = {0};
  if (v.empty())
    return cl::Buffer(c.runtime().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof none,
                      const_cast<unsigned char*>(none));
  opencl::fault_point(opencl::FaultSite::allocation, "ops::gather", "clCreateBuffer");
  const std::size_t bytes = v.size() * sizeof(T);
  c.moved(in_place ? 0 : bytes);
  return cl::Buffer(c.runtime().context(),
                    CL_MEM_READ_ONLY | (in_place ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR),
                    bytes, const_cast<T*>(v.data()));
}

// A host map the kernels only read, as input() takes an array.
cl::Buffer input(graph::DeviceCall& c, const map::Map& m, bool in_place) {
  opencl::fault_point(opencl::FaultSite::allocation, "ops::gather", "clCreateBuffer");
  c.moved(in_place ? 0 : m.byte_size());
  return cl::Buffer(c.runtime().context(),
                    CL_MEM_READ_ONLY | (in_place ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR),
                    m.byte_size(), const_cast<void*>(m.data()));
}

// Sets a kernel's arguments in order.
template <class... Args>
void set_args(cl::Kernel& k, const Args&... args) {
  cl_uint i = 0;
  (k.setArg(i++, args), ...);
}

// A float host map the kernels write: over its memory on a zero-copy device, else a device copy
// of its starting values (zeros, or a background), read back by finish().
struct Output {
  map::Map* map = nullptr;
  cl::Buffer buffer;
  bool in_place = false;
};
Output output(graph::DeviceCall& c, map::Map& m, bool in_place) {
  opencl::fault_point(opencl::FaultSite::allocation, "ops::gather", "clCreateBuffer");
  Output o{&m,
           cl::Buffer(c.runtime().context(),
                      CL_MEM_READ_WRITE | (in_place ? CL_MEM_USE_HOST_PTR : CL_MEM_COPY_HOST_PTR),
                      m.byte_size(), m.data()),
           in_place};
  c.moved(in_place ? 0 : m.byte_size());
  return o;
}

// The device's writes visible in the host map: a map and unmap in place, else a read.
cl::Event finish(graph::DeviceCall& c, const Output& o, const std::vector<cl::Event>& after) {
  auto& q = c.queue();
  cl::Event e;
  if (o.in_place) {
    cl::Event mapped;
    void* p =
        q.enqueueMapBuffer(o.buffer, CL_FALSE, CL_MAP_READ, 0, o.map->byte_size(), &after, &mapped);
    const std::vector<cl::Event> then{mapped};
    q.enqueueUnmapMemObject(o.buffer, p, &then, &e);
    return e;
  }
  q.enqueueReadBuffer(o.buffer, CL_FALSE, 0, o.map->byte_size(), o.map->data(), &after, &e);
  c.moved(o.map->byte_size());
  return e;
}

// Enqueues `kernel` over n work-items after `after`; the event in `after` for the next command.
void launch(graph::DeviceCall& c, cl::Kernel& kernel, std::size_t n,
            std::vector<cl::Event>& after) {
  if (n == 0) return;
  cl::Event e;
  opencl::fault_point(opencl::FaultSite::launch, "ops::gather", "clEnqueueNDRangeKernel");
  c.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(n), cl::NullRange,
                                 after.empty() ? c.wait_list() : &after, &e);
  c.first_command(e);
  after = {e};
}

// A padding plan's rounds on map m (C channels, the first P padded), one launch a round.
void pad(graph::DeviceCall& c, const PadView& plan, const Output& m, int C, int P, bool renorm,
         bool in_place, std::vector<cl::Event>& after) {
  const auto& round = *plan.round;
  if (plan.texel->empty()) return;
  const cl::Buffer texel = input(c, *plan.texel, in_place), begin = input(c, *plan.begin, in_place),
                   source = input(c, *plan.source, in_place);
  cl::Kernel k = c.runtime().kernel(k_program, "pad_round", options(c));
  for (std::size_t r = 0; r + 1 < round.size(); ++r) {
    const std::size_t first = round[r], n = round[r + 1] - round[r];
    set_args(k, texel, begin, source, m.buffer, cl_int(first), cl_int(n), cl_int(C), cl_int(P),
             cl_int(renorm ? 1 : 0));
    launch(c, k, n, after);
  }
}

void require_pad(const char* op, const PadView& p) {
  if (!p.texel || !p.begin || !p.source || !p.round || p.round->empty() ||
      p.begin->size() != p.texel->size() + 1 || p.round->back() != p.texel->size())
    throw InternalError(std::string("ops::") + op +
                        "(): the padding plan has no rounds or does not add up");
}

void require_table(const char* op, const GatherView& t) {
  if (!t.texel || !t.triangle || !t.corner || !t.weight || t.size < 1 ||
      t.corner->size() != t.texel->size() || t.weight->size() != t.texel->size() ||
      t.triangle->size() != t.texel->size())
    throw InternalError(std::string("ops::") + op + "(): the texel table does not add up");
  require_pad(op, t.pad);
}

// Bytes a device without the host's memory holds for the inputs and outputs (the group's
// declaration, what the executor admits under the memory budget).
template <class T>
std::size_t bytes_of(const std::vector<T>* v) {
  return v ? v->size() * sizeof(T) : 0;
}
std::size_t pad_bytes(const PadView& p) {
  return bytes_of(p.texel) + bytes_of(p.begin) + bytes_of(p.source);
}
std::size_t table_bytes(const GatherView& t) {
  return bytes_of(t.texel) + bytes_of(t.triangle) + bytes_of(t.corner) + bytes_of(t.weight) +
         pad_bytes(t.pad);
}

// One device task `fn` in a group of its own in g, which declares `bytes` unless the target
// works in the host's memory.
graph::Task one_task(const Target& target, graph::TaskGraph& g, const std::string& name,
                     std::size_t bytes,
                     std::function<cl::Event(graph::DeviceCall&, bool in_place)> fn) {
  const bool in_place = detail::zero_copy(target);
  const graph::GroupId group = g.group(name, in_place ? 0 : bytes);
  return g.device(name, group,
                  [fn = std::move(fn), in_place](graph::DeviceCall& c) { return fn(c, in_place); });
}

// A graph of one op's task, run: one short task, never cancelled half-way (a frame's writing
// calls the tangent-space map, and a cancelled take keeps whole frames: pipeline::write_frame).
void run_alone(const Target& target, graph::TaskGraph& g) {
  g.set_cancellable(false);
  target.run(g);
}

// `out` as an op's output: made (zeros) when it is empty, else already of that shape, as a new
// map is.
void make_output(map::Map& out, int size, int channels, const char* op) {
  if (out.empty()) {
    out = map::Map(size, size, channels);
    return;
  }
  if (out.width() != size || out.height() != size || out.channels() != channels ||
      out.precision() != map::Precision::f32)
    throw InternalError(std::string("ops::") + op + "(): the output map is not " +
                        std::to_string(size) + "x" + std::to_string(size) + "x" +
                        std::to_string(channels) + " float");
}

// gather_normals' commands into output o (C channels).
void enqueue_gather(graph::DeviceCall& c, const GatherView& t,
                    const std::vector<std::array<float, 3>>& normals, const Output& o, int C,
                    bool in_place, std::vector<cl::Event>& after) {
  const cl::Buffer texel = input(c, *t.texel, in_place), corner = input(c, *t.corner, in_place),
                   weight = input(c, *t.weight, in_place), n = input(c, normals, in_place);
  cl::Kernel k = c.runtime().kernel(k_program, "gather_normals", options(c));
  set_args(k, texel, corner, weight, n, o.buffer, cl_int(t.texel->size()), cl_int(C));
  launch(c, k, t.texel->size(), after);
  pad(c, t.pad, o, C, 3, true, in_place, after);
}

void require_corners(const char* op, const GatherView& t, std::size_t vertices) {
  for (const auto& c : *t.corner)
    for (std::uint32_t v : c)
      if (v >= vertices)
        throw InternalError(std::string("ops::") + op + "(): the table names vertex " +
                            std::to_string(v) + " of " + std::to_string(vertices));
}

}  // namespace

graph::Task gather_normals_task(const Target& target, graph::TaskGraph& g, const GatherView& t,
                                const std::vector<std::array<float, 3>>& vertex_normals,
                                bool with_support, map::Map& out) {
  require_table("gather_normals", t);
  require_corners("gather_normals", t, vertex_normals.size());
  const int C = with_support ? 4 : 3;
  const std::size_t out_bytes = std::size_t(t.size) * std::size_t(t.size) * std::size_t(C) * 4;
  return one_task(target, g, "gather the normals",
                  table_bytes(t) + bytes_of(&vertex_normals) + out_bytes,
                  [t, &vertex_normals, &out, C](graph::DeviceCall& c, bool in_place) {
                    make_output(out, t.size, C, "gather_normals");
                    const Output o = output(c, out, in_place);
                    std::vector<cl::Event> after;
                    enqueue_gather(c, t, vertex_normals, o, C, in_place, after);
                    return finish(c, o, after);
                  });
}

map::Map gather_normals(const Target& target, const GatherView& t,
                        const std::vector<std::array<float, 3>>& vertex_normals,
                        bool with_support) {
  map::Map out;
  graph::TaskGraph g;
  gather_normals_task(target, g, t, vertex_normals, with_support, out);
  run_alone(target, g);
  return out;
}

namespace {

void require_resample(const ResampleView& r) {
  require_pad("resample_into_own_uvs", r.pad);
  if (!r.texel || !r.tap || !r.fraction || r.tap->size() != r.texel->size() ||
      r.fraction->size() != r.texel->size() || r.size < 1)
    throw InternalError("ops::resample_into_own_uvs(): the resampling table does not add up");
}

void require_atlas_map(const ResampleView& r, const map::Map& atlas_map) {
  if (atlas_map.width() != r.atlas_width || atlas_map.height() != r.atlas_height ||
      atlas_map.channels() != 4 || atlas_map.precision() != map::Precision::f32)
    throw InternalError(
        "ops::resample_into_own_uvs(): the atlas map is " + std::to_string(atlas_map.width()) +
        "x" + std::to_string(atlas_map.height()) + "x" + std::to_string(atlas_map.channels()) +
        ", expected " + std::to_string(r.atlas_width) + "x" + std::to_string(r.atlas_height) +
        "x4 float");
}

// An empty rotation map is none: the own normals as they are.
void require_resampled(const map::Map& rotation, const GatherView& own) {
  if (rotation.empty()) return;
  if (rotation.width() != own.size || rotation.height() != own.size || rotation.channels() != 4 ||
      rotation.precision() != map::Precision::f32)
    throw InternalError(
        "ops::rotate_own_normals(): the resampled rotation is not the table's size, 4 "
        "float channels");
}

void require_tangent_inputs(const GatherView& t, const std::vector<std::array<float, 4>>& tangents,
                            const std::vector<std::array<std::uint32_t, 3>>& corner_normal,
                            const std::vector<std::array<float, 3>>& unit_normals) {
  require_table("tangent_space_map", t);
  if (tangents.size() != 3 * corner_normal.size())
    throw InternalError("ops::tangent_space_map(): one tangent per corner expected");
  for (std::uint32_t tri : *t.triangle)
    if (tri >= corner_normal.size())
      throw InternalError("ops::tangent_space_map(): the table names triangle " +
                          std::to_string(tri) + " of " + std::to_string(corner_normal.size()));
  for (const auto& c : corner_normal)
    for (std::uint32_t v : c)
      if (v >= unit_normals.size())
        throw InternalError("ops::tangent_space_map(): a corner names normal " + std::to_string(v) +
                            " of " + std::to_string(unit_normals.size()));
}

void require_object_normals(const GatherView& t, const map::Map& object_normals) {
  if (object_normals.width() != t.size || object_normals.height() != t.size ||
      object_normals.channels() < 3 || object_normals.precision() != map::Precision::f32)
    throw InternalError(
        "ops::tangent_space_map(): the object-space map is not the table's size "
        "with 3 or 4 float channels");
}

std::size_t map_bytes(int width, int height, int channels) {
  return std::size_t(width) * std::size_t(height) * std::size_t(channels) * 4;
}

}  // namespace

graph::Task resample_into_own_uvs_task(const Target& target, graph::TaskGraph& g,
                                       const ResampleView& r, const map::Map& atlas_map,
                                       map::Map& out) {
  require_resample(r);
  const std::size_t bytes = bytes_of(r.texel) + bytes_of(r.tap) + bytes_of(r.fraction) +
                            pad_bytes(r.pad) + map_bytes(r.atlas_width, r.atlas_height, 4) +
                            map_bytes(r.size, r.size, 4);
  return one_task(
      target, g, "resample into the own UVs", bytes,
      [r, &atlas_map, &out](graph::DeviceCall& c, bool in_place) {
        require_atlas_map(r, atlas_map);
        make_output(out, r.size, 4, "resample_into_own_uvs");
        const Output normal = output(c, out, in_place);
        std::vector<cl::Event> after;
        const cl::Buffer texel = input(c, *r.texel, in_place), tap = input(c, *r.tap, in_place),
                         fraction = input(c, *r.fraction, in_place);
        const cl::Buffer atlas = input(c, atlas_map, in_place);
        cl::Kernel k = c.runtime().kernel(k_program, "resample_taps", options(c));
        set_args(k, texel, tap, fraction, atlas, normal.buffer, cl_int(r.texel->size()), cl_int(4));
        launch(c, k, r.texel->size(), after);
        pad(c, r.pad, normal, 4, 4, false, in_place, after);
        return finish(c, normal, after);
      });
}

map::Map resample_into_own_uvs(const Target& target, const ResampleView& r,
                               const map::Map& atlas_map) {
  require_resample(r);
  require_atlas_map(r, atlas_map);
  map::Map out;
  graph::TaskGraph g;
  resample_into_own_uvs_task(target, g, r, atlas_map, out);
  run_alone(target, g);
  return out;
}

graph::Task rotate_own_normals_task(const Target& target, graph::TaskGraph& g, map::Map& normal,
                                    const GatherView& own,
                                    const std::vector<std::array<float, 3>>& vertex_normals,
                                    map::Map& large) {
  require_table("rotate_own_normals", own);
  require_corners("rotate_own_normals", own, vertex_normals.size());
  const std::size_t bytes =
      table_bytes(own) + bytes_of(&vertex_normals) + 2 * map_bytes(own.size, own.size, 4);
  return one_task(
      target, g, "the own normals turned by the details", bytes,
      [own, &normal, &vertex_normals, &large](graph::DeviceCall& c, bool in_place) {
        require_resampled(normal, own);
        make_output(normal, own.size, 4, "rotate_own_normals");  // none: zeros, no rotation
        make_output(large, own.size, 4, "rotate_own_normals");
        const Output to = output(c, normal, in_place), from = output(c, large, in_place);
        std::vector<cl::Event> after;
        enqueue_gather(c, own, vertex_normals, from, 4, in_place, after);
        cl::Kernel turn = c.runtime().kernel(k_program, "rotate_own_normals", options(c));
        set_args(turn, to.buffer, from.buffer, cl_int(normal.texel_count()));
        launch(c, turn, normal.texel_count(), after);
        const cl::Event a = finish(c, from, after);
        return finish(c, to, {a});
      });
}

map::Map rotate_own_normals(const Target& target, map::Map& normal, const GatherView& own,
                            const std::vector<std::array<float, 3>>& vertex_normals) {
  require_table("rotate_own_normals", own);
  require_resampled(normal, own);
  map::Map large;
  graph::TaskGraph g;
  rotate_own_normals_task(target, g, normal, own, vertex_normals, large);
  run_alone(target, g);
  return large;
}

OwnFrame own_uv_frame(const Target& target, const ResampleView& r, const map::Map& rotation,
                      const GatherView& own,
                      const std::vector<std::array<float, 3>>& vertex_normals) {
  if (r.size != own.size)
    throw InternalError(
        "ops::own_uv_frame(): the resampling table and the own table differ in size");
  OwnFrame f;
  f.normal = resample_into_own_uvs(target, r, rotation);
  f.large_scale = rotate_own_normals(target, f.normal, own, vertex_normals);
  return f;
}

graph::Task tangent_space_map_task(const Target& target, graph::TaskGraph& g, const GatherView& t,
                                   const std::vector<std::array<float, 4>>& tangents,
                                   const std::vector<std::array<std::uint32_t, 3>>& corner_normal,
                                   const std::vector<std::array<float, 3>>& unit_normals,
                                   const map::Map& object_normals, bool y_down, map::Map& out) {
  require_tangent_inputs(t, tangents, corner_normal, unit_normals);
  const std::size_t bytes = table_bytes(t) + bytes_of(&tangents) + bytes_of(&corner_normal) +
                            bytes_of(&unit_normals) + 2 * map_bytes(t.size, t.size, 4);
  return one_task(
      target, g, "the tangent-space map", bytes,
      [t, &tangents, &corner_normal, &unit_normals, &object_normals, y_down, &out](
          graph::DeviceCall& c, bool in_place) {
        require_object_normals(t, object_normals);
        out = map::Map(t.size, t.size, 4);
        float* o = out.f32();
        for (std::size_t i = 0; i < out.texel_count(); ++i) o[4 * i + 2] = 1.0f;  // straight up
        const Output ts = output(c, out, in_place);
        std::vector<cl::Event> after;
        const cl::Buffer texel = input(c, *t.texel, in_place),
                         triangle = input(c, *t.triangle, in_place),
                         weight = input(c, *t.weight, in_place), tg = input(c, tangents, in_place),
                         cn = input(c, corner_normal, in_place),
                         un = input(c, unit_normals, in_place);
        const cl::Buffer object = input(c, object_normals, in_place);
        cl::Kernel k = c.runtime().kernel(k_program, "encode_tangent_space", options(c));
        set_args(k, texel, triangle, weight, tg, cn, un, object, cl_int(object_normals.channels()),
                 ts.buffer, cl_int(t.texel->size()), cl_int(y_down ? 1 : 0));
        launch(c, k, t.texel->size(), after);
        pad(c, t.pad, ts, 4, 4, true, in_place, after);
        return finish(c, ts, after);
      });
}

map::Map tangent_space_map(const Target& target, const GatherView& t,
                           const std::vector<std::array<float, 4>>& tangents,
                           const std::vector<std::array<std::uint32_t, 3>>& corner_normal,
                           const std::vector<std::array<float, 3>>& unit_normals,
                           const map::Map& object_normals, bool y_down) {
  require_tangent_inputs(t, tangents, corner_normal, unit_normals);
  require_object_normals(t, object_normals);
  map::Map out;
  graph::TaskGraph g;
  tangent_space_map_task(target, g, t, tangents, corner_normal, unit_normals, object_normals,
                         y_down, out);
  run_alone(target, g);
  return out;
}

}  // namespace furrow::ops
