#include "furrow/pipeline/engine_pack.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>

#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"
#include "furrow/mesh/bake.hpp"
#include "furrow/mesh/gltf_writer.hpp"
#include "furrow/mesh/udim.hpp"
#include "furrow/name_table.hpp"
#include "furrow/pipeline/frame_output.hpp"
#include "furrow/pipeline/metrics.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;
namespace {

constexpr double k_degrees = 180.0 / 3.14159265358979323846;

using V3 = std::array<double, 3>;

V3 texel(const map::Map& m, std::size_t i) {
  const std::size_t c = std::size_t(m.channels());
  return {m.get(c * i), m.get(c * i + 1), m.get(c * i + 2)};
}

// The first three channels of a tangent-space map (its fourth is coverage).
map::Map first_three(const map::Map& m) {
  map::Map out(m.width(), m.height(), 3);
  const std::size_t c = std::size_t(m.channels());
  for (std::size_t i = 0; i < m.texel_count(); ++i)
    for (std::size_t k = 0; k < 3; ++k) out.set(3 * i + k, m.get(c * i + k));
  return out;
}

// The transfer at `weights` with the own-UV maps at the pack's size, encoded against the bind
// pose's tangents under the frame's own normals (TangentBasis::bind_pose): by UDIM tile, those
// of `tiles` (all of the target's where empty).
std::map<int, map::Map> encoded_frame(const ops::Target& target, const TransferSetup& setup,
                                      TransferOptions transfer, int size, mesh::GreenAxis green,
                                      const std::vector<mesh::Tangent>& bind_tangents,
                                      const std::vector<float>& weights, const std::string& what,
                                      const std::vector<int>& tiles = {}) {
  transfer.own_size = size;
  transfer.own_uv_map_only = true;
  if (!tiles.empty()) transfer.udim_tiles = tiles;  // the other tiles' maps are not made
  const TransferResult r = transfer_frame(target, setup, weights, transfer);
  if (r.normal_own.empty())
    throw InputError(
        "pipeline::make_engine_pack(): the target has no UVs of its own, which an "
        "engine pack is laid out in");
  const mesh::Mesh frame = deformed_mesh(setup.target, r.deformed);
  std::map<int, map::Map> out;
  const auto encode = [&](int tile, const map::Map& normal) {
    if (!tiles.empty() && std::find(tiles.begin(), tiles.end(), tile) == tiles.end()) return;
    out[tile] = mesh::tangent_space_map(frame, bind_tangents, normal, green, transfer.padding, what,
                                        &setup.skin, tile);
  };
  if (r.first_tile || !r.udim) encode(mesh::k_first_udim, r.normal_own);
  for (const auto& t : r.other_tiles) encode(t.tile, t.normal);
  return out;
}

// The face tiles' maps one above the other (EnginePack::tiles), 3 channels.
map::Map stacked(const std::map<int, map::Map>& by_tile, const std::vector<int>& tiles) {
  const map::Map& first = by_tile.at(tiles.front());
  const int w = first.width(), h = first.height();
  map::Map out(w, h * int(tiles.size()), 3);
  const std::size_t c = std::size_t(first.channels()), n = std::size_t(w) * std::size_t(h);
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const map::Map& m = by_tile.at(tiles[k]);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < 3; ++j) out.set(3 * (k * n + i) + j, m.get(c * i + j));
  }
  return out;
}

std::vector<float> one_hot(std::size_t n, std::size_t e) {
  std::vector<float> w(n, 0.0f);
  w[e] = 1.0f;
  return w;
}

// The angles' measures; `max_at` is where the largest of them is, found as they were gathered.
BlendError summarize(std::vector<float>& angles, const TexelAt& max_at) {
  BlendError e;
  e.max_at = max_at;
  e.texels = angles.size();
  if (angles.empty()) return e;
  double sum = 0;
  for (float a : angles) sum += a;
  e.mean_degrees = sum / double(angles.size());
  const std::size_t k95 = std::size_t(0.95 * double(angles.size() - 1));
  std::nth_element(angles.begin(), angles.begin() + std::ptrdiff_t(k95), angles.end());
  e.p95_degrees = angles[k95];
  e.max_degrees = *std::max_element(angles.begin(), angles.end());
  return e;
}

// `path` written through a temporary renamed into place by `fill`, which writes the stream.
template <class Fill>
void write_atomically(const std::string& path, const Fill& fill) {
  map::AtomicFile f(path);
  {
    std::ofstream out(f.temp_path());
    fill(out);
    if (!out.flush())
      throw OutputError("pipeline::write_engine_pack(): cannot write '" + f.temp_path() + "'");
  }
  f.commit();
}

constexpr auto k_pack_formats = name_table<PackFormat>(
    "pack format", {{PackFormat::png16, "png"}, {PackFormat::exr_half, "exr"}});

}  // namespace

PackFormat parse_pack_format(const std::string& text) {
  return k_pack_formats.parse<InputError>(text, "pipeline::parse_pack_format()");
}

EnginePack make_engine_pack(const ops::Target& target, const TransferSetup& setup,
                            const TransferOptions& transfer, const EnginePackOptions& options,
                            const Progress& progress) {
  const std::string what = "the engine pack of the target";
  if (!setup.target.has_uvs())
    throw InputError(
        "pipeline::make_engine_pack(): the target has no UVs of its own, which an "
        "engine pack is laid out in");
  EnginePack pack;
  pack.green = options.green;
  pack.size = options.size > 0         ? options.size
              : transfer.own_size > 0  ? transfer.own_size
              : !setup.details.empty() ? setup.details[0].size()
                                       : 1024;
  pack.bind_tangents = bind_pose_tangents(setup.target);
  const std::size_t E = setup.names.size();
  const std::size_t total = E + 2;
  std::size_t done = 0;
  const auto step = [&](const std::string& note) {
    if (progress) progress(++done, total, note);
  };

  // The base: the target at rest, in every UDIM tile of the target.
  std::map<int, map::Map> base_by_tile =
      encoded_frame(target, setup, transfer, pack.size, options.green, pack.bind_tangents,
                    std::vector<float>(E, 0.0f), what);
  step("the base");

  // The region masks per tile, in the own UVs, feathered as the transfer's weights are; the
  // face tiles are those the face's regions reach (the skin's, 1001 for most heads), the
  // others (eyes, teeth, the back of a head laid out apart) carry the base only.
  pack.region_names = setup.face_template->regions();
  const std::size_t R = pack.region_names.size();
  std::vector<std::vector<map::Map>> masks_of_tile;
  std::vector<map::Map> covered_of_tile;
  for (const auto& [tile, base4] : base_by_tile) {
    mesh::BakeOptions bo;
    bo.size = pack.size;
    bo.space = mesh::BakeSpace::own_uvs;
    bo.padding = transfer.padding;
    bo.feather = transfer.feather;
    bo.on_top = &setup.skin;
    bo.weights = true;
    bo.tile = tile;
    mesh::BakedMaps baked = mesh::bake(setup.target_atlas, *setup.face_template, bo, what);
    map::Map covered(pack.size, pack.size, 1);
    bool any = false;
    for (std::size_t i = 0; i < covered.texel_count(); ++i) {
      float in_regions = 0;
      for (const auto& m : baked.region_weights) in_regions += m.get(i);
      const bool skin = baked.support.get(i) > 0.5f && base4.get(4 * i + 3) > 0.5f;
      covered.set(i, skin && in_regions > 0 ? 1.0f : 0.0f);
      any = any || (skin && in_regions > 0);
    }
    if (any) {
      pack.tiles.push_back(tile);
      masks_of_tile.push_back(std::move(baked.region_weights));
      covered_of_tile.push_back(std::move(covered));
    } else {
      pack.plain_tiles.push_back({tile, first_three(base4)});
    }
  }
  if (pack.tiles.empty())
    throw InputError(
        "pipeline::make_engine_pack(): the target's face covers no texel of its own UVs "
        "(UDIM tiles " +
        mesh::udim_span(mesh::udim_tiles(setup.target)) +
        "), expected the face's regions there: is its correspondence the face's?");
  pack.base = stacked(base_by_tile, pack.tiles);
  base_by_tile.clear();
  const std::size_t T = pack.tiles.size(), n = std::size_t(pack.size) * std::size_t(pack.size);
  pack.covered = map::Map(pack.size, pack.size * int(T), 1);
  for (std::size_t r = 0; r < R; ++r)
    pack.region_masks.emplace_back(pack.size, pack.size * int(T), 1);
  for (std::size_t k = 0; k < T; ++k)
    for (std::size_t i = 0; i < n; ++i) {
      pack.covered.set(k * n + i, covered_of_tile[k].get(i));
      for (std::size_t r = 0; r < R; ++r)
        pack.region_masks[r].set(k * n + i, masks_of_tile[k][r].get(i));
    }
  masks_of_tile.clear();
  const std::size_t N = pack.base.texel_count();
  step("the region masks");

  // Each expression alone at full weight; its wrinkles; the regions that hold them.
  std::vector<map::Map> full(E);
  for (std::size_t e = 0; e < E; ++e) {
    full[e] = stacked(encoded_frame(target, setup, transfer, pack.size, options.green,
                                    pack.bind_tangents, one_hot(E, e), what, pack.tiles),
                      pack.tiles);
    PackedExpression p;
    p.name = setup.names[e];
    std::vector<double> in_region(R, 0.0);
    const map::Map from_base = angle_map(full[e], pack.base);
    for (std::size_t i = 0; i < N; ++i) {
      if (pack.covered.get(i) < 0.5f || from_base.get(i) <= options.wrinkle_degrees) continue;
      ++p.wrinkle_texels;
      for (std::size_t r = 0; r < R; ++r) in_region[r] += pack.region_masks[r].get(i);
    }
    const double all = std::accumulate(in_region.begin(), in_region.end(), 0.0);
    if (all > 0) {
      std::vector<std::size_t> order(R);
      std::iota(order.begin(), order.end(), std::size_t(0));
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return in_region[a] > in_region[b]; });
      double held = 0;
      for (std::size_t r : order) {
        if (held >= options.region_share * all || in_region[r] <= 0) break;
        p.regions.push_back(int(r));
        held += in_region[r];
      }
      std::sort(p.regions.begin(), p.regions.end());
      p.held_share = held / all;
    }
    pack.expressions.push_back(std::move(p));
    step(setup.names[e]);
  }

  // Groups: the expressions with most wrinkles first, each into the first map none of whose
  // expressions shares a region with it.
  std::vector<std::size_t> order(E);
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return pack.expressions[a].wrinkle_texels > pack.expressions[b].wrinkle_texels;
  });
  std::vector<std::vector<std::uint8_t>> used;  // per map, per region
  for (std::size_t e : order) {
    auto& p = pack.expressions[e];
    if (p.regions.empty()) continue;
    std::size_t k = 0;
    for (; k < used.size(); ++k) {
      bool free = true;
      for (int r : p.regions) free = free && !used[k][std::size_t(r)];
      if (free) break;
    }
    if (k == used.size()) {
      used.emplace_back(R, 0);
      pack.members.emplace_back();
    }
    for (int r : p.regions) used[k][std::size_t(r)] = 1;
    pack.members[k].push_back(e);
    p.map = int(k);
  }
  // Each map: per texel, the member whose masks weigh most there; elsewhere the base.
  for (const auto& members : pack.members) {
    map::Map w = pack.base;
    for (std::size_t i = 0; i < N; ++i) {
      float best = 0;
      std::size_t chosen = E;
      for (std::size_t e : members) {
        float m = 0;
        for (int r : pack.expressions[e].regions) m += pack.region_masks[std::size_t(r)].get(i);
        if (m > best) {
          best = m;
          chosen = e;
        }
      }
      if (chosen < E)
        for (std::size_t c = 0; c < 3; ++c) w.set(3 * i + c, full[chosen].get(3 * i + c));
    }
    pack.wrinkle_maps.push_back(std::move(w));
  }
  return pack;
}

map::Map pack_tile(const EnginePack& pack, const map::Map& stacked, std::size_t k) {
  if (k >= pack.tiles.size() || stacked.width() != pack.size ||
      stacked.height() != pack.size * int(pack.tiles.size()))
    throw InternalError("pipeline::pack_tile(): tile " + std::to_string(k) + " of a " +
                        std::to_string(stacked.width()) + " x " + std::to_string(stacked.height()) +
                        " map, expected one of " + std::to_string(pack.tiles.size()) +
                        " tiles of " + std::to_string(pack.size));
  map::Map out(pack.size, pack.size, stacked.channels());
  const std::size_t values = out.texel_count() * std::size_t(out.channels());
  for (std::size_t i = 0; i < values; ++i) out.set(i, stacked.get(k * values + i));
  return out;
}

map::Map realtime_blend(const EnginePack& pack, const std::vector<float>& weights) {
  if (weights.size() != pack.expressions.size())
    throw InputError("pipeline::realtime_blend(): " + std::to_string(weights.size()) +
                     " weights, expected one per expression (" +
                     std::to_string(pack.expressions.size()) + ")");
  map::Map out = pack.base;
  const std::size_t N = out.texel_count();
  for (std::size_t i = 0; i < N; ++i) {
    V3 t = texel(pack.base, i);
    for (std::size_t e = 0; e < weights.size(); ++e) {
      const auto& p = pack.expressions[e];
      if (p.map < 0 || weights[e] == 0) continue;
      double mask = 0;
      for (int r : p.regions) mask += pack.region_masks[std::size_t(r)].get(i);
      const double a = std::clamp(double(weights[e]) * mask, 0.0, 1.0);
      if (a == 0) continue;
      const V3 w = texel(pack.wrinkle_maps[std::size_t(p.map)], i), b = texel(pack.base, i);
      for (std::size_t c = 0; c < 3; ++c) t[c] += a * (w[c] - b[c]);
    }
    const double l = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (std::size_t c = 0; c < 3; ++c) out.set(3 * i + c, float(l > 0 ? t[c] / l : t[c]));
  }
  return out;
}

map::Map exact_tangent_space(const ops::Target& target, const TransferSetup& setup,
                             const TransferOptions& transfer, const EnginePack& pack,
                             const std::vector<float>& weights) {
  return stacked(encoded_frame(target, setup, transfer, pack.size, pack.green, pack.bind_tangents,
                               weights, "the exact frame", pack.tiles),
                 pack.tiles);
}

PackEvaluation evaluate_engine_pack(const ops::Target& target, const TransferSetup& setup,
                                    const TransferOptions& transfer, const EnginePack& pack,
                                    const EnginePackOptions& options, const Sequence& sequence,
                                    const std::vector<int>& frames, const Progress& progress,
                                    const std::function<void(int, map::Map&&)>& each_exact) {
  PackEvaluation ev;
  std::vector<float> face, wrinkles;
  TexelAt face_max, wrinkles_max;
  float face_largest = 0, wrinkles_largest = 0;
  const auto at = [&](int frame, std::size_t i) {
    const std::size_t per_tile = std::size_t(pack.size) * std::size_t(pack.size);
    const std::size_t k = i / per_tile, in_tile = i % per_tile;
    return TexelAt{frame, pack.tiles[k], int(in_tile % std::size_t(pack.size)),
                   int(in_tile / std::size_t(pack.size))};
  };
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto it = std::find(sequence.frames.begin(), sequence.frames.end(), frames[f]);
    if (it == sequence.frames.end())
      throw InputError("pipeline::evaluate_engine_pack(): frame " + std::to_string(frames[f]) +
                       " is not in the take");
    const auto& w = sequence.weights[std::size_t(it - sequence.frames.begin())];
    const map::Map exact = exact_tangent_space(target, setup, transfer, pack, w);
    const map::Map apart = angle_map(exact, realtime_blend(pack, w));
    const map::Map from_base = angle_map(exact, pack.base);
    for (std::size_t i = 0; i < exact.texel_count(); ++i) {
      if (pack.covered.get(i) < 0.5f) continue;
      const float a = apart.get(i);
      if (face.empty() || a > face_largest) {
        face_largest = a;
        face_max = at(frames[f], i);
      }
      face.push_back(a);
      if (from_base.get(i) > options.wrinkle_degrees) {
        if (wrinkles.empty() || a > wrinkles_largest) {
          wrinkles_largest = a;
          wrinkles_max = at(frames[f], i);
        }
        wrinkles.push_back(a);
      }
    }
    ev.frames.push_back(frames[f]);
    if (each_exact) each_exact(frames[f], map::Map(exact));
    if (progress) progress(f + 1, frames.size(), "frame " + std::to_string(frames[f]));
  }
  ev.face = summarize(face, face_max);
  ev.wrinkles = summarize(wrinkles, wrinkles_max);
  return ev;
}

std::vector<std::string> write_engine_pack(const std::string& dir, const EnginePack& pack,
                                           const TransferSetup& setup, const Sequence& sequence,
                                           const PackEvaluation& evaluation, PackFormat format,
                                           const std::string& target_name) {
  map::make_output_folder(dir, "pipeline::write_engine_pack()");
  if (!sequence.regions.empty())
    throw InputError("pipeline::write_engine_pack(): the take weighs regions apart (" +
                     sequence.source +
                     "), which a morph-target animation cannot carry, expected one weight per "
                     "expression and frame");
  std::vector<std::string> written;
  const auto path = [&](const std::string& name) { return (fs::path(dir) / name).string(); };
  // UDIM names, a file per tile of the target (NAME.1001.png, NAME.1002.png, ...); pack.json
  // names them with the <UDIM> token.
  const std::string ext = format == PackFormat::png16 ? ".png" : ".exr";
  const auto tile_file = [&](const std::string& stem, int tile) {
    return stem + "." + std::to_string(tile) + ext;
  };
  const auto write_one = [&](const std::string& file, const map::Map& m, bool normals) {
    if (format == PackFormat::png16) {
      if (normals)
        map::write_png(path(file), m, 16, map::Encoding::normal);
      else
        map::write_png(path(file), m, 16);
    } else {
      map::ExrWriteOptions o;
      o.precision = map::Precision::f16;
      if (normals) o.attributes["furrow.space"] = "tangent space, MikkTSpace of the bind pose";
      map::write_exr(path(file), m, o);
    }
    written.push_back(path(file));
  };
  // A normal map: the face tiles' parts, and the base in the other tiles.
  const auto write_normal = [&](const std::string& stem, const map::Map& m) {
    for (std::size_t k = 0; k < pack.tiles.size(); ++k)
      write_one(tile_file(stem, pack.tiles[k]), pack_tile(pack, m, k), true);
    for (const auto& t : pack.plain_tiles) write_one(tile_file(stem, t.tile), t.base, true);
    return stem + ".<UDIM>" + ext;
  };
  // A mask: the face tiles' parts, 0 in the other tiles.
  const map::Map no_mask(pack.size, pack.size, 1);
  const auto write_mask = [&](const std::string& stem, const map::Map& m) {
    for (std::size_t k = 0; k < pack.tiles.size(); ++k)
      write_one(tile_file(stem, pack.tiles[k]), pack_tile(pack, m, k), false);
    for (const auto& t : pack.plain_tiles) write_one(tile_file(stem, t.tile), no_mask, false);
    return stem + ".<UDIM>" + ext;
  };

  nlohmann::ordered_json j;
  j["furrow_pack"] = 1;
  j["target"] = target_name;
  j["size"] = pack.size;
  {
    std::vector<int> all = pack.tiles;
    for (const auto& t : pack.plain_tiles) all.push_back(t.tile);
    std::sort(all.begin(), all.end());
    j["uv_tiles"] = all;
  }
  j["face_tiles"] = pack.tiles;
  j["tiles_note"] =
      "the files are per UDIM tile, <UDIM> in their names standing for the tile's number; the "
      "masks and wrinkles lie in the face tiles; in the other tiles the wrinkle maps are the "
      "base and the masks 0";
  j["space"] = std::string(
                   "tangent space against the bind pose's MikkTSpace tangents (the "
                   "TANGENT of target.glb) under the animated normals, ") +
               (pack.green == mesh::GreenAxis::y_up ? "y+ (OpenGL, glTF)" : "y- (DirectX)");
  j["encoding"] = format == PackFormat::png16 ? "16-bit PNG, rgb = (n + 1) / 2; masks grey 0-1"
                                              : "half EXR, rgb = n; masks one channel 0-1";
  j["blend"] =
      "per texel: t = normalize(base + sum over expressions e of clamp(w_e * mask_e, 0, 1) * "
      "(wrinkle[map_e] - base)), with mask_e the sum of e's masks and w_e its weight this frame";
  j["base"] = write_normal("base_normal", pack.base);
  nlohmann::ordered_json maps = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < pack.wrinkle_maps.size(); ++k) {
    nlohmann::ordered_json m;
    m["file"] = write_normal("wrinkle_" + std::to_string(k), pack.wrinkle_maps[k]);
    nlohmann::ordered_json names = nlohmann::ordered_json::array();
    for (std::size_t e : pack.members[k]) names.push_back(pack.expressions[e].name);
    m["expressions"] = names;
    maps.push_back(m);
  }
  j["maps"] = maps;
  nlohmann::ordered_json masks = nlohmann::ordered_json::object();
  std::vector<std::uint8_t> mask_used(pack.region_names.size(), 0);
  for (const auto& p : pack.expressions)
    for (int r : p.regions) mask_used[std::size_t(r)] = 1;
  for (std::size_t r = 0; r < pack.region_names.size(); ++r)
    if (mask_used[r])
      masks[pack.region_names[r]] =
          write_mask("mask_" + pack.region_names[r], pack.region_masks[r]);
  j["masks"] = masks;
  nlohmann::ordered_json exprs = nlohmann::ordered_json::array();
  for (std::size_t e = 0; e < pack.expressions.size(); ++e) {
    const auto& p = pack.expressions[e];
    nlohmann::ordered_json x;
    x["name"] = p.name;
    x["map"] = p.map;
    nlohmann::ordered_json rs = nlohmann::ordered_json::array();
    for (int r : p.regions) rs.push_back(pack.region_names[std::size_t(r)]);
    x["masks"] = rs;
    x["morph_target"] = e;
    x["curve"] = "weights.csv column " + p.name + " (target.glb animation \"take\", morph target " +
                 std::to_string(e) + ")";
    x["wrinkle_texels"] = p.wrinkle_texels;
    x["held_share"] = p.held_share;
    exprs.push_back(x);
  }
  j["expressions"] = exprs;

  // The take's curves.
  {
    write_atomically(path("weights.csv"), [&](std::ostream& out) {
      out << "frame,time";
      for (const auto& p : pack.expressions) out << ',' << p.name;
      out << '\n' << std::setprecision(9);
      for (std::size_t i = 0; i < sequence.size(); ++i) {
        out << sequence.frames[i] << ','
            << double(sequence.frames[i] - sequence.frames.front()) / sequence.fps;
        for (float w : sequence.weights[i]) out << ',' << w;
        out << '\n';
      }
    });
    written.push_back(path("weights.csv"));
  }

  // The glTF: the bind pose, its expressions as morph targets, the take as their animation.
  {
    mesh::GltfScene s;
    s.name = target_name;
    s.mesh = deformed_mesh(setup.target, setup.target.positions);
    s.tangents = pack.bind_tangents;
    s.target_names = setup.names;
    s.target_positions = setup.shapes;
    for (const auto& shape : setup.shapes)
      s.target_normals.push_back(deformed_mesh(setup.target, shape).normals);
    s.animation_name = "take";
    for (std::size_t i = 0; i < sequence.size(); ++i) {
      s.times.push_back(double(sequence.frames[i] - sequence.frames.front()) / sequence.fps);
      s.weights.push_back(sequence.weights[i]);
    }
    if (format == PackFormat::png16) {
      for (int tile : pack.tiles) s.normal_textures[tile] = tile_file("base_normal", tile);
      for (const auto& t : pack.plain_tiles)
        s.normal_textures[t.tile] = tile_file("base_normal", t.tile);
    }
    mesh::write_glb(path("target.glb"), s, "the export of " + target_name);
    written.push_back(path("target.glb"));
    j["gltf"] = "target.glb";
  }
  j["animation"] = {{"fps", sequence.fps},
                    {"frames", sequence.size()},
                    {"first_frame", sequence.frames.empty() ? 0 : sequence.frames.front()},
                    {"weights", "weights.csv"}};
  if (!evaluation.frames.empty()) {
    const auto err = [](const BlendError& e) {
      return nlohmann::ordered_json{{"texels", e.texels},
                                    {"mean_degrees", e.mean_degrees},
                                    {"p95_degrees", e.p95_degrees},
                                    {"max_degrees", e.max_degrees},
                                    {"max_at",
                                     {{"frame", e.max_at.frame},
                                      {"tile", e.max_at.tile},
                                      {"x", e.max_at.x},
                                      {"y", e.max_at.y}}}};
    };
    j["realtime_vs_exact"] = {{"frames", evaluation.frames},
                              {"face", err(evaluation.face)},
                              {"wrinkles", err(evaluation.wrinkles)}};
  }
  {
    write_atomically(path("pack.json"), [&](std::ostream& out) { out << j.dump(2) << '\n'; });
    written.push_back(path("pack.json"));
  }
  return written;
}

}  // namespace furrow::pipeline
