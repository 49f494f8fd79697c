#include "furrow/pipeline/examples.hpp"

#include <algorithm>
#include <cmath>

#include "furrow/error.hpp"
#include "furrow/graph/executor.hpp"
#include "furrow/graph/host_span.hpp"
#include "furrow/map/free_memory.hpp"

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
  mesh::BakeOptions for_extraction = options;
  for_extraction.weights = false;  // the details need the normals, support and positions only
  b.neutral = mesh::bake(neutral_atlas, t, for_extraction, "the neutral");
  for (std::size_t i = 0; i < names.size(); ++i) {
    mesh::BakeOptions o = for_extraction;
    o.normal_map = expression_normal_maps.empty() ? nullptr : expression_normal_maps[i];
    const std::string what = "'" + names[i] + "'";
    b.expressions.push_back(
        mesh::bake(mesh::correspond_like(expressions[i], neutral_atlas, what), t, o, what));
  }
  return b;
}

map::Map neutral_detail_scale(const mesh::BakedMaps& neutral, const mesh::BakedMaps& expression) {
  const map::Map &P0 = neutral.position, &Pi = expression.position;
  const int w = P0.width(), h = P0.height();
  if (Pi.width() != w || Pi.height() != h)
    throw InternalError("pipeline::neutral_detail_scale(): bakes of different sizes");
  // The texel's surface: the cross product of the position's forward differences (the bake pads
  // positions outward, so the last row and column use their neighbour before).
  const auto area = [&](const map::Map& P, int x, int y) {
    const int x0 = std::min(x, w - 2), y0 = std::min(y, h - 2);
    double u[3], v[3];
    for (int c = 0; c < 3; ++c) {
      u[c] = double(P.get(x0 + 1, y0, c)) - P.get(x0, y0, c);
      v[c] = double(P.get(x0, y0 + 1, c)) - P.get(x0, y0, c);
    }
    return std::sqrt(std::pow(u[1] * v[2] - u[2] * v[1], 2) +
                     std::pow(u[2] * v[0] - u[0] * v[2], 2) +
                     std::pow(u[0] * v[1] - u[1] * v[0], 2));
  };
  map::Map f(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float g = 1.0f;
      if (w > 1 && h > 1 && neutral.support.get(x, y, 0) > 0.5f &&
          expression.support.get(x, y, 0) > 0.5f) {
        const double a0 = area(P0, x, y), ai = area(Pi, x, y);
        if (a0 > 0 && ai > 0 && std::isfinite(a0 / ai))
          g = float(std::clamp(std::sqrt(a0 / ai), 0.0, 2.0));
      }
      f.set(x, y, 0, g);
    }
  return f;
}

double coarsest_sigma(const BakedExamples& baked, const ExtractOptions& options) {
  const auto sigmas =
      resolve_sigmas(options, baked.neutral.normal.width(), baked.neutral.normal.height());
  return double(sigmas.back()) * texel_size(baked.neutral);
}

namespace {

// A large-scale shape (corresponded like the neutral) in the atlas: its mesh normals and support.
map::Map bake_large_scale_of(const mesh::Mesh& m, const mesh::FaceTemplate& t,
                             const mesh::Correspondence& neutral_atlas,
                             const mesh::BakeOptions& options, const std::string& what) {
  mesh::BakeOptions o = options;
  o.normal_map = nullptr;  // the shape's own normals
  o.displacement = nullptr;
  o.weights = false;  // its normals and support only
  return mesh::bake(mesh::correspond_like(m, neutral_atlas, what), t, o, what).normal_and_support();
}

void mark_provenance(DetailMaps& d, const mesh::FaceTemplate& t, const ExtractOptions& options,
                     DetailKind kind, const LargeScaleRecord& record) {
  d.attributes["furrow.template"] = t.name;
  d.attributes["furrow.cancel"] = options.form == ops::CancelForm::frame ? "frame" : "object";
  d.attributes["furrow.large_scale"] = record.attribute();
  if (kind == DetailKind::cancelled)
    d.attributes["furrow.follow_stretch"] = options.follow_stretch ? "yes" : "no";
}

// One expression's details against the neutral's scales s0, as extract_details makes them.
DetailMaps extract_one(const ops::Target& target, const ScaleStack& s0,
                       const mesh::BakedMaps& neutral, const mesh::BakedMaps& b,
                       const map::Map* large_scale, const mesh::FaceTemplate& t,
                       const ExtractOptions& options, DetailKind kind,
                       const LargeScaleRecord& record) {
  const auto si = build_scales(target, b.normal, &b.support, options, large_scale);
  DetailMaps d;
  if (kind == DetailKind::raw) {
    d.sigmas = si.sigmas;
    d.details = raw_details(target, si, options);
    for (std::size_t s = 1; s < si.normals.size(); ++s) d.frames.push_back(si.normals[s]);
  } else {
    const map::Map stretch = options.follow_stretch ? neutral_detail_scale(neutral, b) : map::Map();
    d = extract_expression(target, s0, si, options, options.follow_stretch ? &stretch : nullptr);
  }
  mark_provenance(d, t, options, kind, record);
  return d;
}

}  // namespace

void bake_large_scale(BakedExamples& baked, const ExampleLargeScale& large,
                      const mesh::FaceTemplate& t, const mesh::Correspondence& neutral_atlas,
                      const mesh::BakeOptions& options) {
  baked.large_scale = large.record;
  baked.neutral_large_scale = map::Map();
  baked.expressions_large_scale.clear();
  if (!large.record.split()) return;
  if (large.expressions.size() != baked.expressions.size())
    throw InternalError(
        "pipeline::bake_large_scale(): " + std::to_string(large.expressions.size()) +
        " large-scale shapes for " + std::to_string(baked.expressions.size()) + " expressions");
  const auto bake_one = [&](const mesh::Mesh& m, const std::string& what) {
    return bake_large_scale_of(m, t, neutral_atlas, options, what);
  };
  baked.neutral_large_scale = bake_one(large.neutral, "the neutral's large scale");
  for (std::size_t i = 0; i < large.expressions.size(); ++i)
    baked.expressions_large_scale.push_back(
        bake_one(large.expressions[i], "the large scale of '" + baked.names[i] + "'"));
}

std::vector<DetailMaps> extract_details(const ops::Target& target, const BakedExamples& baked,
                                        const mesh::FaceTemplate& t, const ExtractOptions& options,
                                        DetailKind kind, const Progress& progress) {
  const bool split = baked.large_scale.split();
  const auto s0 = build_scales(target, baked.neutral.normal, &baked.neutral.support, options,
                               split ? &baked.neutral_large_scale : nullptr);
  std::vector<DetailMaps> out;
  for (std::size_t i = 0; i < baked.expressions.size(); ++i) {
    out.push_back(extract_one(target, s0, baked.neutral, baked.expressions[i],
                              split ? &baked.expressions_large_scale[i] : nullptr, t, options, kind,
                              baked.large_scale));
    if (progress) progress(i + 1, baked.expressions.size(), baked.names[i]);
  }
  return out;
}

ExtractedExamples bake_and_extract(const ops::Target& target, const mesh::FaceTemplate& t,
                                   const mesh::Correspondence& neutral_atlas,
                                   const std::vector<std::string>& names,
                                   const std::vector<mesh::Mesh>& expressions,
                                   const mesh::BakeOptions& options, const ExtractOptions& extract,
                                   const LargeScaleOf& large_scale, const DetailsMade& made) {
  if (names.size() != expressions.size())
    throw InternalError("pipeline::bake_and_extract(): " + std::to_string(names.size()) +
                        " names and " + std::to_string(expressions.size()) + " meshes");
  using graph::in_span;
  constexpr auto work = graph::HostSpan::Kind::work;
  graph::Executor& ex = target.executor();
  const map::FreeMemoryBeforeMaps free_memory;  // the bakes' and scales' maps are many sizes
  mesh::BakeOptions for_extraction = options;
  for_extraction.weights = false;
  BakedExamples neutral;  // the neutral alone: coarsest_sigma measures it
  neutral.neutral = in_span(ex, "bake the neutral", work, [&] {
    return mesh::bake(neutral_atlas, t, for_extraction, "the neutral");
  });
  ExtractedExamples out;
  out.large = in_span(ex, "split the large scale", work,
                      [&] { return large_scale(coarsest_sigma(neutral, extract)); });
  const bool split = out.large.record.split();
  if (split && out.large.expressions.size() != names.size())
    throw InternalError(
        "pipeline::bake_and_extract(): " + std::to_string(out.large.expressions.size()) +
        " large-scale shapes for " + std::to_string(names.size()) + " expressions");
  // What is held is let go as soon as nothing later reads it: at 8192 a float map of 4 channels
  // is 1 GB, and holding every bake, scale and detail of an expression at once did not fit 24 GB.
  const auto s0 = in_span(ex, "the neutral's scales", graph::HostSpan::Kind::stage, [&] {
    const map::Map neutral_large =
        split ? in_span(ex, "bake the neutral's large scale", work,
                        [&] {
                          return bake_large_scale_of(out.large.neutral, t, neutral_atlas, options,
                                                     "the neutral's large scale");
                        })
              : map::Map();
    return build_scales(target, neutral.neutral.normal, &neutral.neutral.support, extract,
                        split ? &neutral_large : nullptr);
  });
  neutral.neutral.normal = map::Map();  // the stretch reads the positions and support only
  map::return_free_memory();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string what = "'" + names[i] + "'";
    mesh::BakedMaps b = in_span(ex, "bake " + what, work, [&] {
      return mesh::bake(mesh::correspond_like(expressions[i], neutral_atlas, what), t,
                        for_extraction, what);
    });
    map::Map large =
        split ? in_span(ex, "bake the large scale of " + what, work,
                        [&] {
                          return bake_large_scale_of(out.large.expressions[i], t, neutral_atlas,
                                                     options, "the large scale of " + what);
                        })
              : map::Map();
    // Held as logs in the files' precision as each is made (extract_expression_logs, the values
    // of extract_details' as_logs and in_precision): every expression's float details at once
    // would be 1.4 GB each at 4096.
    out.details.push_back(in_span(ex, "extract " + what, graph::HostSpan::Kind::stage, [&] {
      const map::Map stretch =
          extract.follow_stretch ? neutral_detail_scale(neutral.neutral, b) : map::Map();
      map::Map normal = std::move(b.normal), support = std::move(b.support);
      b = mesh::BakedMaps();
      DetailMaps d = extract_expression_logs(
          target, s0, std::move(normal), std::move(support), std::move(large), extract,
          extract.follow_stretch ? &stretch : nullptr, extract.file_precision);
      mark_provenance(d, t, extract, DetailKind::cancelled, out.large.record);
      return d;
    }));
    if (made) made(i, out.details.back(), out.large.record);
    map::return_free_memory();  // this expression's bakes, scales and quaternions
  }
  return out;
}

}  // namespace furrow::pipeline
