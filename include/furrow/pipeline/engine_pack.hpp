// The engine pack (furrow export): what a real-time renderer animates wrinkles with instead of
// a normal map per frame (Oat 2007's animated wrinkle maps; MetaHuman's wrinkle maps with their
// masks). In the target's own UVs, tangent space against the bind pose's MikkTSpace tangents:
//
//  - the base normal map (the target at rest);
//  - a few wrinkle maps, each holding the full-weight detail of a group of expressions whose
//    regions do not overlap, so that one map serves several expressions;
//  - the template's regions as masks, left and right apart, feathered as the transfer feathers
//    them;
//  - per expression: its map, its masks, and its weight curve (the take's, a glTF morph target's
//    animation).
//
// The blend a shader does per texel (pack.json "blend"), with t the tangent-space vectors:
//   t = normalize(base + sum over expressions e of clamp(w_e * mask_e, 0, 1) * (W[map_e] - base))
// where mask_e is the sum of e's region masks. evaluate_engine_pack measures it against
// furrow's exact per-frame maps (encoded against the same bind-pose tangents).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/callbacks.hpp"
#include "furrow/pipeline/sequence.hpp"
#include "furrow/pipeline/transfer.hpp"

namespace furrow::pipeline {

struct EnginePackOptions {
  int size = 0;  // texels of the own-UV maps (0: the transfer's own size, else the details')
  mesh::GreenAxis green = mesh::GreenAxis::y_up;
  // A texel belongs to an expression's wrinkles where its full-weight map leaves the base by
  // more than this angle.
  double wrinkle_degrees = 2.0;
  // An expression is masked by the fewest regions that hold this share of its wrinkles (the
  // rest of its detail is what the real-time blend gives up, and the evaluation measures).
  double region_share = 0.95;
};

struct PackedExpression {
  std::string name;
  int map = -1;              // its wrinkle map; -1: no wrinkles (it moves the mesh only)
  std::vector<int> regions;  // indices into EnginePack::region_names
  std::size_t wrinkle_texels = 0;
  double held_share = 0;  // of its wrinkles, the share its regions' masks hold
};

// The maps below are size wide and size x tiles.size() high: the face tiles' (the UDIM tiles the
// face's regions reach, mesh/udim.hpp; 1001 alone for most heads) one above the other, tile k's
// rows k size .. (k + 1) size - 1 (pack_tile). The target's other tiles carry no wrinkles: their
// files hold the base there, and no mask.
struct EnginePack {
  int size = 0;
  mesh::GreenAxis green = mesh::GreenAxis::y_up;
  std::vector<int> tiles;  // the face tiles, increasing
  struct PlainTile {
    int tile = 0;
    map::Map base;  // 3 channels, tangent space
  };
  std::vector<PlainTile> plain_tiles;             // the target's other tiles, increasing
  map::Map base;                                  // 3 channels, tangent space
  std::vector<map::Map> wrinkle_maps;             // 3 channels each, tangent space
  std::vector<std::vector<std::size_t>> members;  // per map, the expressions it holds
  std::vector<std::string> region_names;          // the template's, left and right apart
  std::vector<map::Map> region_masks;             // 1 channel each, feathered, summing to 1
  std::vector<PackedExpression> expressions;      // in the setup's order
  map::Map covered;                               // 1 channel: 1 where the face's skin is
  std::vector<mesh::Tangent> bind_tangents;       // the tangents the maps are encoded against
};

// The pack for `setup`'s target: each expression transferred alone at full weight (as
// write_transfer_sheet does), encoded against the bind pose's tangents under that shape's own
// normals; wrinkle areas, regions and groups as above. Throws InputError where the target has
// no UVs or the face's regions reach none of its texels.
EnginePack make_engine_pack(const ops::Target& target, const TransferSetup& setup,
                            const TransferOptions& transfer, const EnginePackOptions& options,
                            const Progress& progress = {});

// Face tile `k`'s part (EnginePack::tiles[k]) of one of the pack's maps: size x size.
map::Map pack_tile(const EnginePack& pack, const map::Map& stacked, std::size_t k);

// The real-time blend (above) at one weight per expression: 3 channels, tangent space.
map::Map realtime_blend(const EnginePack& pack, const std::vector<float>& weights);

// furrow's exact frame at `weights`, encoded as the pack is (tangent space against the bind
// pose's tangents under the frame's normals): 3 channels, the face tiles stacked as the pack's.
map::Map exact_tangent_space(const ops::Target& target, const TransferSetup& setup,
                             const TransferOptions& transfer, const EnginePack& pack,
                             const std::vector<float>& weights);

// Where a blend's largest angle is, so that it can be looked at (the viewer, the map files).
struct TexelAt {
  int frame = 0;     // the take's frame number
  int tile = 0;      // the UDIM tile (EnginePack::tiles)
  int x = 0, y = 0;  // column and row in the tile's maps, row 0 the files' first (top)
};
struct BlendError {
  std::size_t texels = 0;
  double mean_degrees = 0, p95_degrees = 0, max_degrees = 0;
  TexelAt max_at;  // the texel of max_degrees (the first such), when texels > 0
};
struct PackEvaluation {
  std::vector<int> frames;  // the take's frames measured
  BlendError face;          // every texel of the face's regions
  BlendError wrinkles;      // those where the exact frame leaves the base by wrinkle_degrees
};

// The real-time blend against the exact frames at `frames` of `sequence` (its frame numbers),
// the angle between the two tangent-space normals per texel. `each_exact` is handed each exact
// frame (the viewer's proxies).
PackEvaluation evaluate_engine_pack(const ops::Target& target, const TransferSetup& setup,
                                    const TransferOptions& transfer, const EnginePack& pack,
                                    const EnginePackOptions& options, const Sequence& sequence,
                                    const std::vector<int>& frames, const Progress& progress = {},
                                    const std::function<void(int, map::Map&&)>& each_exact = {});

enum class PackFormat { png16, exr_half };
PackFormat parse_pack_format(const std::string& text);  // "png" or "exr"; InputError else

// Writes the pack into `dir` (created): base_normal, wrinkle_K and mask_REGION images per UDIM
// tile of the target (NAME.1001.png, NAME.1002.png, ...; the masks in the face tiles),
// weights.csv (the take's curves), target.glb (the bind pose with the expressions as morph
// targets, the take as their animation, TANGENT the bind pose's, the base map as its normal
// texture) and pack.json (which expression drives which map in which masks with which curve,
// the blend, and `evaluation` when it has frames). Every file through a temporary name.
// Returns the files written.
std::vector<std::string> write_engine_pack(const std::string& dir, const EnginePack& pack,
                                           const TransferSetup& setup, const Sequence& sequence,
                                           const PackEvaluation& evaluation, PackFormat format,
                                           const std::string& target_name);

}  // namespace furrow::pipeline
