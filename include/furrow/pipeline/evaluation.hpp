// Measuring a method against a truth (docs/method.md "Ground-truth evaluation"): per
// expression and method the area-weighted angle to the true normals over the face, the
// expression's wrinkle region and (where there is one) the region of the example's own lines
// that must not leak; written as JSON lines and tables.
#pragma once

#include <string>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/pipeline/metrics.hpp"

namespace furrow::pipeline {

struct EvaluationRow {
  std::string examples;  // which example set (the demo's coarse and dense ones); may be empty
  std::string expression, method;
  AngleStats face, wrinkles, leak;
};

// The masks an evaluation measures in, in the target's own UVs: where the atlas reaches
// (the resampled support's alpha is full) and, within it, where `region` is above 0.5.
struct EvaluationMasks {
  map::Map face, wrinkles, leak;
};
// `support_own`: the large-scale transfer's atlas map resampled into the target's own UVs (its
// 4th channel the support); `wrinkles`, `leak`: 1-channel regions (leak may be empty).
EvaluationMasks evaluation_masks(const map::Map& support_own, const map::Map& wrinkles,
                                 const map::Map& leak);

// One row: `output` and `truth` in the target's own UVs, `area` the texels' surface area.
EvaluationRow measure(const std::string& expression, const std::string& method,
                      const map::Map& output, const map::Map& truth, const map::Map& area,
                      const EvaluationMasks& masks);

// One JSON object per row (examples where set, expression, method, face_mean, face_p95,
// wrinkles_mean, wrinkles_p95, leak_mean), written atomically.
void write_results_jsonl(const std::string& path, const std::vector<EvaluationRow>& rows);

// A Markdown table (with the leak column when `leak`, the examples column when a row names its
// example set), and the same as fixed-width text.
std::string results_markdown(const std::vector<EvaluationRow>& rows, bool leak);
std::string results_text(const std::vector<EvaluationRow>& rows, bool leak);

}  // namespace furrow::pipeline
