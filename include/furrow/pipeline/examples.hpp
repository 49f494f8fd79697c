// The examples into details: the neutral E0 and each expression Ei (E0's topology) baked into
// the atlas, their scales built and each expression's detail extracted against the neutral
// (docs/method.md 2 and 3). The one chain under `furrow run`, `demo`, `evaluate-jerry` and the
// pipeline benchmark.
#pragma once

#include <functional>

#include <string>
#include <vector>

#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/callbacks.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/large_scale.hpp"

namespace furrow::pipeline {

struct BakedExamples {
  std::vector<std::string> names;  // the expressions, in order
  mesh::BakedMaps neutral;
  std::vector<mesh::BakedMaps> expressions;
  // The large scale's normals (n, support) in the atlas when the examples were split
  // (docs/method.md 4.1): the coarsest detail is taken against them. Empty otherwise.
  LargeScaleRecord large_scale;
  map::Map neutral_large_scale;
  std::vector<map::Map> expressions_large_scale;
};

// E0 in the atlas by `neutral_atlas`, each Ei corresponded like it (vertex i is vertex i),
// baked with `options` (its normal_map, if set, is the neutral's) for extraction: normals,
// support and positions only (BakeOptions::weights off). `expression_normal_maps`:
// empty, or per expression an own-UV normal map to carry instead of the mesh's normals (a
// scan's detailed maps; nullptr for none).
BakedExamples bake_examples(const mesh::FaceTemplate& t, const mesh::Correspondence& neutral_atlas,
                            const std::vector<std::string>& names,
                            const std::vector<mesh::Mesh>& expressions,
                            const mesh::BakeOptions& options,
                            const std::vector<const map::Map*>& expression_normal_maps = {});

// The coarsest detail scale on the skin, in mesh units: the last of `options`' sigmas (texels)
// times the atlas's texel size measured on the baked neutral.
double coarsest_sigma(const BakedExamples& baked, const ExtractOptions& options);

// The large scale of the examples (split_examples, given_large_scale or replay_large_scale)
// baked into the atlas like the examples, its mesh normals only, for extract_details. Nothing
// when `large.record` is none.
void bake_large_scale(BakedExamples& baked, const ExampleLargeScale& large,
                      const mesh::FaceTemplate& t, const mesh::Correspondence& neutral_atlas,
                      const mesh::BakeOptions& options);

// Per texel of the atlas, how much of the neutral's detail survives on the expression's skin
// (docs/method.md 3): a detail carried onto skin stretched by lambda is flattened by it, so the
// factor is sqrt(area_0 / area_i) of the texel's surface in the two bakes (from their baked
// positions), held to [0, 2]; 1 where either is off the surface.
map::Map neutral_detail_scale(const mesh::BakedMaps& neutral, const mesh::BakedMaps& expression);

enum class DetailKind {
  cancelled,  // the method: each expression's detail with the neutral's cancelled
  raw,        // not cancelled (the paper's Figure 4, middle): a baseline for the evaluation
};

// Per expression its detail maps at `options`' sigmas, with the attributes furrow.template,
// furrow.cancel and furrow.large_scale set; the coarsest scale against the large scale's
// normals where `baked` has them. `progress` reports expressions done.
std::vector<DetailMaps> extract_details(const ops::Target& target, const BakedExamples& baked,
                                        const mesh::FaceTemplate& t, const ExtractOptions& options,
                                        DetailKind kind = DetailKind::cancelled,
                                        const Progress& progress = {});

// bake_examples, the large scale (`large_scale(coarsest_sigma)`: split_examples or
// given_large_scale), bake_large_scale and extract_details in one pass that holds the bakes of
// the neutral and of one expression at a time, not every example's (at 4096 a face's bake is
// 0.5 GB, its large scale 0.27 GB): the neutral is baked and its scales built once, then each
// expression is baked, extracted and let go. The details are those of the four calls as logs
// held in the files' precision (as_logs, in_precision(ExtractOptions::file_precision)), each
// step in the executor's trace.
struct ExtractedExamples {
  std::vector<DetailMaps> details;
  ExampleLargeScale large;
};
using LargeScaleOf = std::function<ExampleLargeScale(double coarsest_sigma)>;
// Called with each expression's details as they are made (expression index, its details, the
// large scale's record): run_job writes its detail file there and then holds the details by
// tiles, so that no two expressions' dense details are held at once.
using DetailsMade = std::function<void(std::size_t, DetailMaps&, const LargeScaleRecord&)>;
ExtractedExamples bake_and_extract(const ops::Target& target, const mesh::FaceTemplate& t,
                                   const mesh::Correspondence& neutral_atlas,
                                   const std::vector<std::string>& names,
                                   const std::vector<mesh::Mesh>& expressions,
                                   const mesh::BakeOptions& options, const ExtractOptions& extract,
                                   const LargeScaleOf& large_scale, const DetailsMade& made = {});

}  // namespace furrow::pipeline
