// The examples into details: the neutral E0 and each expression Ei (E0's topology) baked into
// the atlas, their scales built and each expression's detail extracted against the neutral
// (docs/method.md 2 and 3). The one chain under `furrow run`, `demo`, `evaluate-jerry` and the
// pipeline benchmark.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/ops/target.hpp"
#include "furrow/pipeline/callbacks.hpp"
#include "furrow/pipeline/extract.hpp"

namespace furrow::pipeline {

struct BakedExamples {
  std::vector<std::string> names;  // the expressions, in order
  mesh::BakedMaps neutral;
  std::vector<mesh::BakedMaps> expressions;
};

// E0 in the atlas by `neutral_atlas`, each Ei corresponded like it (vertex i is vertex i),
// baked with `options` (its normal_map, if set, is the neutral's). `expression_normal_maps`:
// empty, or per expression an own-UV normal map to carry instead of the mesh's normals (a
// scan's detailed maps; nullptr for none).
BakedExamples bake_examples(const mesh::FaceTemplate& t, const mesh::Correspondence& neutral_atlas,
                            const std::vector<std::string>& names,
                            const std::vector<mesh::Mesh>& expressions,
                            const mesh::BakeOptions& options,
                            const std::vector<const map::Map*>& expression_normal_maps = {});

enum class DetailKind {
  cancelled,  // the method: each expression's detail with the neutral's cancelled
  raw,        // not cancelled (the paper's Figure 4, middle): a baseline for the evaluation
};

// Per expression its detail maps at `options`' sigmas, with the attributes furrow.template and
// furrow.cancel set. `progress` reports expressions done.
std::vector<DetailMaps> extract_details(const ops::Target& target, const BakedExamples& baked,
                                        const mesh::FaceTemplate& t, const ExtractOptions& options,
                                        DetailKind kind = DetailKind::cancelled,
                                        const Progress& progress = {});

}  // namespace furrow::pipeline
