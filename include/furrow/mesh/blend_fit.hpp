// Weights of a coarse capture frame (docs/method.md 5, the paper's input animation): the frame's
// rigid head motion is removed, then the non-negative blend of the transferred expressions
// that best explains what is left is found, over the whole face and per template region, so
// that the brows can follow one expression while the mouth follows another.
#pragma once

#include <string>
#include <vector>

#include "furrow/mesh/align.hpp"
#include "furrow/mesh/mesh.hpp"

namespace furrow::mesh {

// min |A w - b|^2 over w >= 0 from the normal equations G = A^T A (k x k, row-major) and
// h = A^T b, by Lawson and Hanson's active set method (the k here is the number of expressions,
// a few dozen at most, so the dense k x k form is the cheap one).
std::vector<double> nonnegative_least_squares(const std::vector<double>& gram,
                                              const std::vector<double>& rhs, int k);

struct BlendFitOptions {
  // Gauss-Newton rounds of the head motion and weights, until neither moves by `tolerance`.
  int max_rounds = 30;
  double tolerance = 1e-9;
};

struct BlendFit {
  Similarity head;                                 // rigid (scale 1): the model -> the frame
  std::vector<double> weights;                     // per expression, over every fitted vertex
  std::vector<std::vector<double>> group_weights;  // per group, per expression
  double rms = 0;  // residual after the fit, mesh units, over the fitted vertices
  int rounds = 0;
};

// `neutral`: the target's rest shape; `shapes[i]`: the target in expression i (same vertices);
// `frame`: the capture frame (same vertices, any head pose); `vertex_group[v]`: the region a
// vertex's weights are fitted in (-1: used for the head motion only, e.g. the back of the head);
// `groups`: the number of groups. Throws InputError naming `what` when the sizes disagree.
BlendFit fit_blend(const std::vector<Vec3>& neutral, const std::vector<std::vector<Vec3>>& shapes,
                   const std::vector<Vec3>& frame, const std::vector<int>& vertex_group, int groups,
                   const std::string& what, const BlendFitOptions& options = {});

}  // namespace furrow::mesh
