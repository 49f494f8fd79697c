// The examples' large scale and details, each band counted once (docs/method.md 4.1). Example
// scans carry their wrinkles, pores and aging lines in their geometry: transferring the meshes
// as they are would move the wrinkles onto the target while the detail maps add them again. So
// the deformation transfer takes the examples' large scale, L(E0) -> L(Ei), with L one linear
// smoothing operator built on E0 (mesh::LargeScaleFilter) for the coarsest detail scale, and
// the coarsest detail is taken against the normals of L(Ei) (extract_details), so that large
// scale plus details add up to the example exactly. Or the caller gives coarse meshes (a
// capture's tracked meshes) beside the detailed ones, and the same holds for them. Meshes that
// are already coarse (smoothing them changes their normals by less than a bound) stay as they
// are: the coarsest detail is then the blur of section 2, as before.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/large_scale.hpp"
#include "furrow/mesh/mesh.hpp"
#include "furrow/pipeline/callbacks.hpp"

namespace furrow::pipeline {

enum class LargeScaleMode {
  automatic,  // smooth when the examples carry detail in their geometry (above the bound)
  smooth,     // always smooth
  off,        // the meshes as they are, the coarsest detail against the blur (before the split)
};
const char* to_string(LargeScaleMode m);  // "auto", "smooth", "off"
// Throws UsageError naming `what` (an option or a job key) for another word.
LargeScaleMode parse_large_scale_mode(const std::string& text, const std::string& what);

struct LargeScaleOptions {
  LargeScaleMode mode = LargeScaleMode::automatic;
  // `automatic` smooths when any example's 95th-percentile normal change exceeds this: well
  // above what smoothing a coarse tracked mesh changes (its large features turn by a fraction
  // of a degree), well below a scan's wrinkles (several degrees).
  double bound_degrees = 1.0;
  int steps = 4;  // implicit diffusion steps
};

// What was done, as the detail files record it (furrow.large_scale), so that a later transfer
// of those files takes the same large scale.
struct LargeScaleRecord {
  enum class Kind { none, diffusion, given };
  Kind kind = Kind::none;
  double sigma = 0;  // mesh units: the coarsest detail scale on the skin
  double time = 0;   // diffusion time, squared mesh units (sigma^2 / 2)
  int steps = 0;
  // "none", "diffusion sigma=S time=T steps=K" or "given coarse meshes".
  std::string attribute() const;
  // Throws InputError naming `what` for text that is none of those.
  static LargeScaleRecord parse(const std::string& text, const std::string& what);
  bool split() const { return kind != Kind::none; }
};

// The examples' large scale: the shapes the deformation transfer takes.
struct ExampleLargeScale {
  LargeScaleRecord record;
  mesh::Mesh neutral;                   // L(E0), or E0 (none), or the coarse neutral (given)
  std::vector<mesh::Mesh> expressions;  // L(Ei), ...
  // Per example (the neutral first, then the expressions): how far the smoothing turned its
  // normals over the face; empty where nothing was smoothed.
  std::vector<mesh::NormalChange> removed;
};

// The examples as they are: their meshes are the large scale (record none).
ExampleLargeScale as_given(const mesh::Mesh& neutral, const std::vector<mesh::Mesh>& expressions);

// The atlas's texel on the skin, in mesh units: the median distance between neighbouring
// texels' baked positions, over the surface.
double texel_size(const mesh::BakedMaps& baked);

// The split of `neutral` and its `expressions` (E0's topology) for a coarsest detail scale of
// `sigma` mesh units, by `options.mode`; `neutral_atlas` says which vertices are on the face
// (the normal change is measured there). Logs per example the normal change.
ExampleLargeScale split_examples(const mesh::Mesh& neutral,
                                 const mesh::Correspondence& neutral_atlas,
                                 const std::vector<std::string>& names,
                                 const std::vector<mesh::Mesh>& expressions, double sigma,
                                 const LargeScaleOptions& options, const Log& log = {});

// Coarse meshes given beside the detailed ones: each of the detailed neutral's topology
// (vertex i is vertex i). Throws InputError naming the expression otherwise.
ExampleLargeScale given_large_scale(const mesh::Mesh& neutral, const mesh::Mesh& coarse_neutral,
                                    const std::vector<std::string>& names,
                                    const std::vector<mesh::Mesh>& coarse_expressions);

// The large scale a detail file recorded, made again from the examples' meshes (a transfer of
// detail files extracted earlier). A `given` record needs the coarse meshes again
// (given_large_scale): InputError naming `detail_file`.
ExampleLargeScale replay_large_scale(const LargeScaleRecord& record, const mesh::Mesh& neutral,
                                     const std::vector<std::string>& names,
                                     const std::vector<mesh::Mesh>& expressions,
                                     const std::string& detail_file);

}  // namespace furrow::pipeline
