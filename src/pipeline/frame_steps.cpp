#include "frame_steps.hpp"

#include <algorithm>
#include <string>

#include "furrow/error.hpp"
#include "furrow/pipeline/sequence.hpp"

namespace furrow::pipeline::detail {

ActiveWeights active_weights(const TransferSetup& s, const std::vector<float>& weights,
                             const TransferOptions& o) {
  if (weights.size() != s.names.size())
    throw InternalError("pipeline::transfer_frame(): " + std::to_string(weights.size()) +
                        " weights for " + std::to_string(s.names.size()) + " expressions");
  for (std::size_t i = 0; i < weights.size(); ++i)
    if (!is_valid_weight(weights[i]))
      throw InputError("pipeline::transfer_frame(): the weight of '" + s.names[i] + "' is " +
                       std::to_string(weights[i]) + ", " + kWeightExpected);
  for (const auto& d : s.details)
    if (d.form != DetailForm::logs)
      throw InternalError(
          "pipeline::transfer_frame(): the setup's details are quaternions; give them as logs "
          "(pipeline::as_logs)");
  const auto regions = s.face_template->regions();
  for (const auto& [region, per] : o.region_weights) {
    if (s.face_template->regions_named(region).empty())
      throw InputError("pipeline::transfer_frame(): region '" + region +
                       "' is not a region of template '" + s.face_template->name +
                       "'; its regions: " + mesh::region_list(*s.face_template));
    for (const auto& [name, w] : per) {
      if (std::find(s.names.begin(), s.names.end(), name) == s.names.end())
        throw InputError("pipeline::transfer_frame(): region '" + region + "' names expression '" +
                         name + "', which is not among the expressions");
      if (!is_valid_weight(w))
        throw InputError("pipeline::transfer_frame(): the weight of '" + name + "' in region '" +
                         region + "' is " + std::to_string(w) + ", " + kWeightExpected);
    }
  }
  // A region's override is given by its own name, else by its side-less name ("brow" for
  // "brow_l", FaceTemplate::regions_named).
  const auto weight_in = [&](std::size_t i, const std::string& region) {
    for (const std::string& name : {region, mesh::region_without_side(region)}) {
      const auto r = o.region_weights.find(name);
      if (r == o.region_weights.end()) continue;
      const auto e = r->second.find(s.names[i]);
      if (e != r->second.end()) return e->second;
    }
    return weights[i];
  };
  ActiveWeights a;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    bool any = weights[i] != 0.0f && o.region_weights.empty();
    if (!o.region_weights.empty())
      for (const auto& region : regions) any = any || weight_in(i, region) != 0.0f;
    if (!any) continue;
    a.active.push_back(i);
    if (o.region_weights.empty()) {
      a.rows.push_back({weights[i]});
      continue;
    }
    std::vector<float> row;
    for (const auto& region : regions) row.push_back(weight_in(i, region));
    a.rows.push_back(std::move(row));
  }
  return a;
}

}  // namespace furrow::pipeline::detail
