// Transfer (docs/method.md 4 and 5) for one weight vector: the target deformed by the blend of the
// transferred expressions (deformation transfer), its normals baked in the atlas, rotated by the
// blended, composed detail quaternions, and carried back into the target's own UV layout.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/deformation_transfer.hpp"
#include "furrow/mesh/texel_binding.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/extract.hpp"

namespace furrow::pipeline {

// The examples and the target, put into the atlas, with the expressions' large-scale shapes on
// the target computed once (they blend linearly per frame).
struct TransferSetup {
  std::vector<std::string> names;  // expressions, in order
  // Per expression, all of one size and sigmas, as logs (pipeline::as_logs): what the ops of
  // transfer_frame consume.
  std::vector<DetailMaps> details;
  ops::CancelForm form = ops::CancelForm::frame;  // from the detail files
  const mesh::FaceTemplate* face_template = nullptr;
  mesh::Mesh target;
  mesh::Correspondence target_atlas;
  std::vector<std::vector<mesh::Vec3>> shapes;  // per expression: the target's transferred shape
  bool shared_topology = false;                 // shapes by the shared topology, not the atlas
  std::vector<std::uint8_t> skin;  // per target triangle: the skin piece (mesh::skin_triangles)
  // The target's transfer and region weights (mesh::vertex_fields), feathered on its neutral
  // once per feather by the first frame that asks and shared by every later one (and by copies
  // of the setup): the face's layout, which its expressions do not move.
  struct FieldsCache {
    std::mutex mutex;
    std::map<double, mesh::VertexFields> by_feather;
  };
  std::shared_ptr<FieldsCache> target_fields = std::make_shared<FieldsCache>();
  // What the frames' bakes and resampling need that the target's motion does not change
  // (mesh/texel_binding.hpp), bound by the first frame that asks, per atlas size, own size,
  // padding, feather and whether the frames weigh regions, and shared by every later frame: a
  // frame then gathers its normals instead of corresponding and rasterizing the target again.
  struct Binding {
    mesh::TexelBinding atlas, own;
    mesh::ResampleTable own_from_atlas;
    map::Map support, transfer;            // in the atlas, as a bake of the target gives them
    std::vector<map::Map> region_weights;  // in the atlas, where the frames weigh regions
    map::Map own_support;
    // The same own-UV tables (own, own_from_atlas, own_support: those above are UDIM tile
    // 1001's) for each other tile the target's UVs lie in (mesh/udim.hpp), increasing.
    struct OwnTile {
      int tile = 0;
      mesh::TexelBinding own;
      mesh::ResampleTable own_from_atlas;
      map::Map own_support;
    };
    std::vector<OwnTile> other_tiles;
    std::size_t bytes() const;
  };
  struct BindingCache {
    std::mutex mutex;
    // size, own size, padding, feather, regional, and the UDIM tiles bound (empty: all)
    std::map<std::tuple<int, int, int, double, bool, std::vector<int>>,
             std::shared_ptr<const Binding>>
        by_key;
  };
  std::shared_ptr<BindingCache> bindings = std::make_shared<BindingCache>();
  // Where bindings are kept across processes (the setup cache's, pipeline/setup_cache.hpp): a
  // binding the memory lacks is read from there, and one made is written there. Empty: none.
  std::string binding_folder;
};

// One expression of the example set: its name, its detail maps (and where they came from, for
// messages) and its mesh Ei, of the neutral's topology.
struct ExampleExpression {
  std::string name;
  DetailMaps details;
  std::string details_source;  // a file, or a description ("baked here")
  mesh::Mesh mesh;
};

// Everything the transfer is prepared from.
struct TransferSources {
  const mesh::FaceTemplate* face_template = nullptr;
  const mesh::Mesh* neutral = nullptr;  // E0
  const mesh::Correspondence* neutral_atlas = nullptr;
  std::vector<ExampleExpression> expressions;
  const mesh::Mesh* target = nullptr;  // F
  const mesh::Correspondence* target_atlas = nullptr;
  // The large-scale transfer through the atlas even where the target has the examples'
  // topology (how a face of another topology would go).
  bool through_atlas = false;
  // The precision the setup holds the details in: half by default, as the detail files store
  // them (ExtractOptions::file_precision), so that a job's frames are the same whether its
  // details were extracted in the run or read back from its files, at half the memory (at
  // 4096, 0.7 GB an expression of three scales). The frames' uploads widen them on the device.
  map::Precision detail_precision = map::Precision::f16;
  // Details held by tiles (pipeline/sparse_details.hpp): a tile whose detail angle stays within
  // this bound at every texel is not stored; 0 drops exactly-zero tiles only (the same bytes as
  // dense), a negative bound holds every map densely.
  double sparse_bound_degrees = 1e-3;
  // The expressions' shapes on the target, transferred before with these sources (the setup
  // cache's): taken as they are, each of the target's vertex count, rather than transferred
  // again.
  const std::vector<std::vector<mesh::Vec3>>* shapes = nullptr;
};

// Checks that detail maps were extracted together (one size, one set of sigmas) in `t`'s
// atlas, naming the file at fault (`detail_paths`) in an InputError; returns their cancel form.
ops::CancelForm check_detail_maps(const std::vector<DetailMaps>& details,
                                  const std::vector<std::string>& detail_paths,
                                  const mesh::FaceTemplate& t);

// Checks the details agree (check_detail_maps) and transfers each expression's shape: by
// the shared topology where the target has the examples' (a registered face), else through the
// atlas. Throws InputError naming the file or expression at fault.
TransferSetup prepare_transfer(TransferSources sources);

// Whether the details' coarsest scale was taken against the examples' large scale
// (furrow.large_scale not none): the frame form then carries it into the deformed target's own
// normal, the target's large scale, rather than into its blur (docs/method.md 4.1).
bool taken_against_large_scale(const DetailMaps& details);

struct TransferOptions {
  // Per-region weights (docs/method.md "Beyond the paper"): region label -> expression -> weight,
  // overriding the frame's weight there, so that brows can follow one expression while the
  // mouth follows another. Regions blend through the template's feathered region weights.
  std::map<std::string, std::map<std::string, float>> region_weights;
  std::vector<float> gains;  // per scale (empty: 1)
  ops::BlendMode mode = ops::BlendMode::log;
  int own_size = 0;  // the target's own-UV maps (0: the details' size)
  int padding = 4;
  double feather = 0.5;  // mesh units (transfer weight feathering)
  ops::Numerics numerics;
  ops::Schedule schedule;
  // The frame as it was made before the target was bound and the details became one graph:
  // the deformed target corresponded, baked and resampled anew, and the ops run one call at a
  // time with host maps between them. The reference the tests hold the default path to.
  bool reference = false;
  // The bound path's gathers (the deformed target's normals, the resampling into the own UVs)
  // on the host (mesh/texel_binding.hpp) rather than the device (ops/gather.hpp): the device
  // ops' references, kept for the tests and the benchmarks' A/B.
  bool host_gathers = false;
  // Only the own-UV map (and the mesh) in the result, which is all a take's writing reads: the
  // large scale in the atlas goes once the details are made, which make only the rotation for
  // the own UVs (no atlas map), and that rotation and the own large scale go once the own-UV
  // map is, so that fewer whole maps are held at once (at 4096, 268 MB each). Where the target
  // has no own UVs, the atlas maps stay.
  bool own_uv_map_only = false;
  // The UDIM tiles whose own-UV maps are made and written (the job's output.udim_tiles, e.g.
  // {1001} for the face's alone); empty: every tile of the target. Tile 1001's map is made
  // regardless (normal_own: the previews, sheets and evaluations read it).
  std::vector<int> udim_tiles;
};

struct TransferResult {
  std::vector<mesh::Vec3> deformed;  // the target's vertices
  map::Map large_scale_atlas;        // deformed target's normals (4: n, support), atlas
  map::Map normal_atlas;             // with the details (4: n, support), atlas
  // The same in the target's own UVs (4), the deformed target's own normals where the atlas
  // does not reach; empty if the target has no UVs.
  map::Map normal_own;
  map::Map large_scale_own;  // the deformed target's own normals in its own UVs (4)
  // The two above are UDIM tile 1001's; the target's other tiles (mesh/udim.hpp), increasing,
  // have theirs here: none where its UVs lie in one tile.
  struct OwnTile {
    int tile = 0;
    map::Map normal, large_scale;
  };
  std::vector<OwnTile> other_tiles;
  // The target's UVs lie beyond tile 1001: its own-UV files carry their tile's number.
  bool udim = false;
  // Tile 1001's maps are to be written: the target has UVs there and they are asked for
  // (TransferOptions::udim_tiles).
  bool first_tile = true;
  // The setup's binding the frame was made through (none on the reference path): the writing
  // draws the tangent-space map through its own-UV binding too.
  std::shared_ptr<const TransferSetup::Binding> binding;
};

// A frame of a coarse capture (the paper's input animation) as the large-scale shape: the
// frame's vertices with its head motion removed, and that motion (mesh::fit_blend). The
// details are applied to the unposed frame and the results turned by the head, so that they
// follow it in either form (docs/method.md 3, 4.3).
struct CaptureFrame {
  std::vector<mesh::Vec3> unposed;
  mesh::Similarity head;
};

// A frame's target vertices, as transfer_frame gives them in TransferResult::deformed: the blend
// of the transferred shapes by `weights`, or the capture frame turned by its head. For the work
// that needs the frame's mesh alone (its tangents), ahead of the frame's maps.
std::vector<mesh::Vec3> frame_positions(const TransferSetup& setup,
                                        const std::vector<float>& weights,
                                        const CaptureFrame* capture = nullptr);

// The binding of the setup's target for an atlas of size x size and own-UV maps of own x own
// (0: none), made anew (transfer_frame makes it through this once per setup and options, and
// keeps it in TransferSetup::bindings). `fields`: the target's mesh::vertex_fields for this
// feather where the caller has them, else made here. `udim_tiles`: the UDIM tiles whose own-UV
// tables are made besides 1001's (made always), as TransferOptions::udim_tiles asks; empty:
// every tile of the target. A tile's tables at 8192 are about 2 GB, so a take that writes the
// face's tile alone binds that one.
TransferSetup::Binding make_binding(const TransferSetup& setup, int size, int own, int padding,
                                    double feather, bool regional,
                                    const mesh::VertexFields* fields = nullptr,
                                    const std::vector<int>& udim_tiles = {});

// `weights`: one per expression (additive, docs/method.md 5).
// `capture`: the large-scale shape of a capture frame instead of the blend of the transferred
// shapes (the weights then drive the details only).
TransferResult transfer_frame(const ops::Target& target, const TransferSetup& setup,
                              const std::vector<float>& weights, const TransferOptions& options,
                              const CaptureFrame* capture = nullptr);

}  // namespace furrow::pipeline
