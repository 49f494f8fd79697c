// The files of one transferred frame, in the target's own topology and UV layout: the normal
// map in object space (half EXR), the same in tangent space for the deformed mesh under
// MikkTSpace frames (half EXR), the deformed mesh (OBJ with the target's UVs and the normals
// the tangent space was made with), and optional PNG previews. Every file is written to a
// temporary name and renamed into place.
#pragma once

#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "furrow/graph/executor.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/exr_compression.hpp"
#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline {

// Which MikkTSpace frames a frame's tangent-space map is encoded against. `frame`: each frame's
// deformed mesh (for renderers that recompute tangents on deformed meshes: Blender, offline
// renderers). `bind_pose`: the undeformed target's, under each frame's own normals (for engines
// that keep the bind pose's tangents under blend shapes and skinning, B = sign * cross(N, T)
// from the frame's N). Recorded in each map's furrow.tangents.
enum class TangentBasis { frame, bind_pose };
// "frame" or "bind-pose"; anything else is an InputError listing both.
TangentBasis parse_tangent_basis(const std::string& text);

// A frame's EXR codec by name: none, rle, zips, zip, piz or pxr24 (those exact on the half
// values the maps are written in); a lossy one (b44, b44a, dwaa, dwab) or an unknown name is an
// InputError naming it.
map::ExrCompression frame_compression(const std::string& text);
// zlib's level for a frame's zip or zips EXRs (FrameOutputOptions::zip_level): 0 (OpenEXR's
// default, 4) or 1 (fastest) to 9 (smallest); another value, or a level with another codec, is an
// InputError naming both.
void check_frame_zip_level(int level, map::ExrCompression compression);
const char* tangent_basis_name(TangentBasis basis);

struct FrameOutputOptions {
  bool tangent_space = true;
  mesh::GreenAxis green = mesh::GreenAxis::y_up;
  TangentBasis tangents = TangentBasis::frame;
  // The bind pose's tangents (mikktspace_tangents(deformed_mesh(target, target.positions))),
  // made once per take by the caller; made here when missing.
  std::shared_ptr<const std::vector<mesh::Tangent>> bind_pose_tangents;
  bool previews = false;  // shaded.png (the normal map under a light) and normal_ts.png
  int padding = 4;
  // The EXRs' codec (output.compression): one exact on half values (frame_compression()).
  map::ExrCompression compression = map::ExrCompression::zip;
  // zlib's level for zip and zips (output.zip_level), 1 (fastest) to 9 (smallest); 0: OpenEXR's
  // default (4). The same pixels at any level; level 1 encodes a frame's EXRs in a quarter to a
  // third less time for about 14 % more bytes (README "zlib's level for the frames").
  int zip_level = 0;
  std::map<std::string, std::string> attributes;  // provenance added to the EXR headers
  graph::HostRecorder* trace = nullptr;           // where the writing's steps are recorded
  // Where the writing's files are encoded at once, as host tasks of one graph (normal.exr,
  // normal_ts.exr, mesh.obj, the previews); none: one after another. The files are the same
  // bytes either way.
  graph::Executor* executor = nullptr;
  // Where the tangent-space map is encoded when the frame was made through the setup's binding
  // (ops::tangent_space_map); none: on the host (mesh::tangent_space_map, its reference).
  const ops::Target* device = nullptr;
};

// A still (`furrow transfer`): files without a frame number.
constexpr int k_still = std::numeric_limits<int>::min();

// "normal" and 7 -> "normal.0007", -12 -> "normal.-0012", 123456 -> "normal.123456": the frame
// number zero-padded to four digits, a minus sign before a negative one (docs/jobs.md); k_still
// -> "normal".
std::string frame_file_stem(const std::string& stem, int frame);

// Names carry `frame` (frame_file_stem: normal.0001.exr, normal_ts.0001.exr, mesh.0001.obj,
// shaded.0001.png); k_still: normal.exr, normal_ts.exr, mesh.obj, shaded.png. A result with
// other UDIM tiles (TransferResult::other_tiles) has its own-UV maps written per tile, every
// tile's name carrying its number: normal.1001.0001.exr, normal.1002.0001.exr, ... (k_still:
// normal.1001.exr). Returns the paths written. Throws OutputError naming the file when one cannot
// be written. `skin`: per target triangle, drawn last in the tangent-space map
// (TransferSetup::skin).
std::vector<std::string> write_frame(const std::string& dir, int frame, const mesh::Mesh& target,
                                     const TransferResult& result,
                                     const FrameOutputOptions& options,
                                     const std::vector<std::uint8_t>* skin = nullptr);

// A frame made ready for its files ahead of their writing (render_sequence does this in the
// frame's compute, so that a frame waiting to be written holds its maps at the files' precision:
// 268 MB at 4096, not 536): the deformed mesh, and per own-UV tile (as write_frame names them)
// the object-space and tangent-space maps, half where no preview is made (previews are made from
// the floats).
struct PreparedFrame {
  mesh::Mesh mesh;
  bool tiled = false;  // per-tile file names (TransferResult::udim)
  struct Tile {
    int tile = 0;
    map::Map normal, tangent_space;  // tangent_space empty where none is written
  };
  std::vector<Tile> tiles;
  // A target without UVs has no own-UV maps: its normal map in furrow's atlas layout
  // (normal_atlas.NNNN.exr), which the target's atlas mesh (furrow correspond) is laid out in.
  map::Map atlas_normal;
};
// Takes `result`'s own-UV maps (each released once converted). `mesh`: the frame's deformed
// mesh (deformed_mesh(target, result.deformed)) and `tangents` its MikkTSpace tangents (for
// TangentBasis::frame), where the caller made them ahead; made here when empty. The
// tangent-space maps are encoded on options.device where the result has its binding.
PreparedFrame prepare_frame(const mesh::Mesh& target, TransferResult& result,
                            const FrameOutputOptions& options,
                            const std::vector<std::uint8_t>* skin = nullptr, mesh::Mesh mesh = {},
                            std::vector<mesh::Tangent> tangents = {});
// A prepared frame's files, as write_frame names them; write_frame is prepare_frame and this
// (the same bytes).
std::vector<std::string> write_prepared_frame(const std::string& dir, int frame,
                                              const PreparedFrame& frame_maps,
                                              const FrameOutputOptions& options);

// A map as its file holds it, taken from `m` (which is left empty): half, unless a preview is
// made from it too (from the floats, so that the PNGs are those of the float maps).
map::Map at_file_precision(map::Map& m, const FrameOutputOptions& options);

// The deformed target as written: its positions, smooth per-vertex normals, its UVs.
mesh::Mesh deformed_mesh(const mesh::Mesh& target, const std::vector<mesh::Vec3>& positions);

// The MikkTSpace tangents of the target at rest, as written (its smooth normals): the bind pose's.
std::vector<mesh::Tangent> bind_pose_tangents(const mesh::Mesh& target);

}  // namespace furrow::pipeline
