#include "furrow/pipeline/examples.hpp"

#include "furrow/error.hpp"

namespace furrow::pipeline {

BakedExamples bake_examples(const mesh::FaceTemplate& t, const mesh::Correspondence& neutral_atlas,
                            const std::vector<std::string>& names,
                            const std::vector<mesh::Mesh>& expressions,
                            const mesh::BakeOptions& options,
                            const std::vector<const map::Map*>& expression_normal_maps) {
  if (names.size() != expressions.size() ||
      (!expression_normal_maps.empty() && expression_normal_maps.size() != names.size()))
    throw InternalError("pipeline::bake_examples(): " + std::to_string(names.size()) + " names, " +
                        std::to_string(expressions.size()) + " meshes and " +
                        std::to_string(expression_normal_maps.size()) + " normal maps");
  BakedExamples b;
  b.names = names;
  b.neutral = mesh::bake(neutral_atlas, t, options, "the neutral");
  for (std::size_t i = 0; i < names.size(); ++i) {
    mesh::BakeOptions o = options;
    o.normal_map = expression_normal_maps.empty() ? nullptr : expression_normal_maps[i];
    const std::string what = "'" + names[i] + "'";
    b.expressions.push_back(
        mesh::bake(mesh::correspond_like(expressions[i], neutral_atlas, what), t, o, what));
  }
  return b;
}

std::vector<DetailMaps> extract_details(const ops::Target& target, const BakedExamples& baked,
                                        const mesh::FaceTemplate& t, const ExtractOptions& options,
                                        DetailKind kind, const Progress& progress) {
  const auto s0 = build_scales(target, baked.neutral.normal, &baked.neutral.support, options);
  std::vector<DetailMaps> out;
  for (std::size_t i = 0; i < baked.expressions.size(); ++i) {
    const auto& b = baked.expressions[i];
    const auto si = build_scales(target, b.normal, &b.support, options);
    DetailMaps d;
    if (kind == DetailKind::raw) {
      d.sigmas = si.sigmas;
      d.details = raw_details(target, si, options);
      for (std::size_t s = 1; s < si.normals.size(); ++s) d.frames.push_back(si.normals[s]);
    } else {
      d = extract_expression(target, s0, si, options);
    }
    d.attributes["furrow.template"] = t.name;
    d.attributes["furrow.cancel"] = options.form == ops::CancelForm::frame ? "frame" : "object";
    out.push_back(std::move(d));
    if (progress) progress(i + 1, baked.expressions.size(), baked.names[i]);
  }
  return out;
}

}  // namespace furrow::pipeline
