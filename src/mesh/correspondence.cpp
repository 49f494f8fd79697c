#include "furrow/mesh/correspondence.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "disk_parameterize.hpp"
#include "furrow/error.hpp"
#include "furrow/map/content_hash.hpp"
#include "furrow/mesh/correspondence_check.hpp"
#include "patch_parameterize.hpp"
#include "pocket_cut.hpp"
#include "template_overlay.hpp"

namespace furrow::mesh {

namespace {

double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

// Which template patch holds point p, given the patches' corners at `corner` (-1: none).
// `first`, where not -1, is tried before the others.
int patch_at(const FaceTemplate& t, const std::vector<Vec2>& corner, const Vec2& p,
             int first = -1) {
  const auto inside = [&](std::size_t q) {
    const auto& vs = t.patches[q].vertices;
    for (std::size_t k = 0; k < vs.size(); ++k)
      if (signed_area(corner[std::size_t(vs[k])], corner[std::size_t(vs[(k + 1) % vs.size()])], p) <
          0)
        return false;
    return true;
  };
  if (first >= 0 && inside(std::size_t(first))) return first;
  for (std::size_t q = 0; q < t.patches.size(); ++q)
    if (inside(q)) return int(q);
  return -1;
}

}  // namespace

Mesh Correspondence::atlas_mesh() const {
  Mesh out;
  std::vector<std::int64_t> remap(mesh.positions.size(), -1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (triangle_patch[t] < 0) continue;
    Tri tri;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = mesh.triangles[t][std::size_t(c)];
      if (remap[v] < 0) {
        remap[v] = std::int64_t(out.positions.size());
        out.positions.push_back(mesh.positions[v]);
        out.uvs.push_back(atlas_uv[v]);
      }
      tri[std::size_t(c)] = std::uint32_t(remap[v]);
    }
    out.triangles.push_back(tri);
    out.triangle_uvs.push_back(tri);
    out.triangle_polygon.push_back(std::uint32_t(t));
  }
  return out;
}

std::vector<Vec2> Correspondence::input_uv() const {
  std::vector<Vec2> out(input_vertices, Vec2{0, 0});
  for (std::size_t v = 0; v < input_vertex.size(); ++v)
    if (input_vertex[v] >= 0 && in_atlas[v]) out[std::size_t(input_vertex[v])] = atlas_uv[v];
  return out;
}

std::vector<std::uint8_t> Correspondence::input_in_atlas() const {
  std::vector<std::uint8_t> out(input_vertices, 0);
  for (std::size_t v = 0; v < input_vertex.size(); ++v)
    if (input_vertex[v] >= 0 && in_atlas[v]) out[std::size_t(input_vertex[v])] = 1;
  return out;
}

namespace {

// The correspondence and its check's findings (in report.problems); with `pockets`, the
// openings the mesh closes are cut away first.
// Said where a face that fails is wound inward: landmarks placed by fitting a reference and the
// tracing of the lips fare worse on it (ICP-placed landmarks on the Lee Perry-Smith head with
// its faces reversed: 63 patches folded; the same landmarks: the lips broken; as wound: whole).
const char* const k_inward_hint =
    "; note that this face's triangles are wound inward (clockwise seen from outside, its "
    "normals pointing into the head): reverse their winding and try again";

Correspondence correspond_traced(const Mesh& face, const FaceTemplate& t,
                                 const std::vector<SurfacePoint>& given, const std::string& what,
                                 const CorrespondOptions& options, bool pockets) {
  std::vector<SurfacePoint> landmarks = given;  // a pocket's cut moves those on it
  if (landmarks.size() != t.vertices.size())
    throw InternalError("mesh::correspond(): " + std::to_string(landmarks.size()) +
                        " landmarks for " + std::to_string(t.vertices.size()) +
                        " template vertices");
  const auto edges = t.edges();
  std::vector<std::pair<std::string, double>> stages;
  auto stage_start = std::chrono::steady_clock::now();
  const auto stage = [&](const char* name) {
    const auto now = std::chrono::steady_clock::now();
    stages.push_back({name, std::chrono::duration<double>(now - stage_start).count()});
    stage_start = now;
  };

  // 1. The face region: the connected pieces that carry landmarks (eyeballs and teeth are
  // apart), cropped to what lies near the landmarks.
  const auto whole = connected_pieces(face);
  const auto find = [&](std::uint32_t v) { return whole[v]; };
  std::vector<std::uint8_t> carries(face.positions.size(), 0);
  for (const auto& l : landmarks) carries[find(face.triangles[l.triangle][0])] = 1;
  // A point of a triangle patch lies within 1/sqrt(3) of its longest edge from a corner.
  std::vector<double> reach(landmarks.size(), 0);
  for (const auto& e : edges) {
    const double l =
        length(landmarks[std::size_t(e[0])].position - landmarks[std::size_t(e[1])].position);
    if (!(l > 0))
      throw InputError("mesh::correspond(): " + what + ": landmarks '" +
                       t.vertices[std::size_t(e[0])].name + "' and '" +
                       t.vertices[std::size_t(e[1])].name +
                       "' lie on the same point; expected distinct landmarks");
    for (int k = 0; k < 2; ++k)
      reach[std::size_t(e[k])] = std::max(reach[std::size_t(e[k])], options.keep_radius * l);
  }
  std::vector<std::uint8_t> near(face.positions.size(), 0);
  for (std::size_t v = 0; v < face.positions.size(); ++v)
    for (std::size_t i = 0; i < landmarks.size() && !near[v]; ++i) {
      const Vec3 d = face.positions[v] - landmarks[i].position;
      near[v] = dot(d, d) <= reach[i] * reach[i];
    }
  // Cropping can leave islands (a bit of an ear, of the mouth's inside): only the piece of the
  // cropped surface that holds the landmarks stays.
  std::vector<std::uint8_t> kept(face.triangles.size(), 0);
  for (std::uint32_t ti = 0; ti < face.triangles.size(); ++ti) {
    const Tri& tri = face.triangles[ti];
    kept[ti] = carries[find(tri[0])] && (near[tri[0]] || near[tri[1]] || near[tri[2]]);
  }
  // A mouth the mesh closes (a mouth bag, the inside of a closed head) is cut open: a hole
  // then, as an open mouth is.
  std::vector<std::pair<std::string, std::size_t>> pockets_cut;
  if (pockets) pockets_cut = cut_pockets(face, t, landmarks, kept);
  const auto cropped = connected_pieces(face, &kept);
  std::unordered_map<std::uint32_t, std::size_t> votes;
  for (const auto& l : landmarks)
    if (kept[l.triangle]) ++votes[cropped[face.triangles[l.triangle][0]]];
  std::uint32_t main_piece = 0;
  std::size_t most = 0;
  for (const auto& [piece, n] : votes)
    if (n > most) most = n, main_piece = piece;
  Mesh region;
  std::vector<std::int64_t> local(face.positions.size(), -1);
  std::vector<std::uint32_t> region_vertex_input;
  std::vector<std::int64_t> local_triangle(face.triangles.size(), -1);
  // A triangle that names a vertex twice has no surface, and one given twice would make the
  // region no manifold (a scan's stray copies): both are left out of the region (a landmark on
  // a copy is on the first), and the report says how many.
  std::map<std::array<std::uint32_t, 3>, std::int64_t> seen;
  std::size_t left_out = 0;
  for (std::uint32_t ti = 0; ti < face.triangles.size(); ++ti) {
    const Tri& tri = face.triangles[ti];
    if (!kept[ti] || cropped[tri[0]] != main_piece) continue;
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) {
      ++left_out;
      continue;
    }
    std::array<std::uint32_t, 3> key{tri[0], tri[1], tri[2]};
    std::sort(key.begin(), key.end());
    if (const auto copy = seen.find(key); copy != seen.end()) {
      local_triangle[ti] = copy->second;
      ++left_out;
      continue;
    }
    seen.emplace(key, std::int64_t(region.triangles.size()));
    Tri lt;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = tri[std::size_t(k)];
      if (local[v] < 0) {
        local[v] = std::int64_t(region.positions.size());
        region.positions.push_back(face.positions[v]);
        region_vertex_input.push_back(v);
      }
      lt[std::size_t(k)] = std::uint32_t(local[v]);
    }
    local_triangle[ti] = std::int64_t(region.triangles.size());
    region.triangles.push_back(lt);
    region.triangle_polygon.push_back(ti);
  }
  for (std::size_t i = 0; i < landmarks.size(); ++i)
    if (local_triangle[landmarks[i].triangle] < 0)
      throw InputError(
          "mesh::correspond(): " + what + ": landmark '" + t.vertices[i].name +
          "' lies apart from the others (on another piece of the mesh); expected every landmark on "
          "one connected face");

  stage("face region");
  // 2. Flat onto a disk; the landmarks there.
  DiskMap disk = parameterize_disk(region, what);
  stage("flattening");
  std::vector<Vec2> corner(landmarks.size());
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const Tri& lt = region.triangles[std::size_t(local_triangle[landmarks[i].triangle])];
    const auto& b = landmarks[i].bary;
    for (int a = 0; a < 2; ++a)
      corner[i][std::size_t(a)] = b[0] * disk.uv[lt[0]][std::size_t(a)] +
                                  b[1] * disk.uv[lt[1]][std::size_t(a)] +
                                  b[2] * disk.uv[lt[2]][std::size_t(a)];
  }
  // The atlas is counter-clockwise seen from outside; a mesh wound inwards lays the template
  // out mirrored: mirror the domain back.
  Correspondence c;
  c.report.pockets_cut = std::move(pockets_cut);
  double total = 0;
  for (const auto& p : t.patches)
    total += signed_area(corner[std::size_t(p.vertices[0])], corner[std::size_t(p.vertices[1])],
                         corner[std::size_t(p.vertices[2])]);
  if (total < 0) {
    for (Vec2& uv : disk.uv) uv[0] = -uv[0];
    for (Vec2& uv : corner) uv[0] = -uv[0];
    c.report.flipped_orientation = true;
    c.report.warnings.push_back(
        "the face is wound inward (its triangles face into the head): the atlas is mirrored "
        "back, but its normals, and the maps made from them, point inward; reverse its winding "
        "(\"flip normals\") for outward ones");
  }
  std::string folded;
  std::size_t folds = 0;
  for (std::size_t p = 0; p < t.patches.size(); ++p) {
    const auto& vs = t.patches[p].vertices;
    for (std::size_t k = 0; k < vs.size(); ++k)
      if (signed_area(corner[std::size_t(vs[k])], corner[std::size_t(vs[(k + 1) % vs.size()])],
                      corner[std::size_t(vs[(k + 2) % vs.size()])]) <= 0) {
        if (folds++ < 4) folded += (folded.empty() ? "" : ", ") + patch_label(t, p);
        break;
      }
  }
  if (folds)
    throw InputError("mesh::correspond(): " + what + ": " + std::to_string(folds) +
                     " template patch(es) lie folded over on this face, e.g. " + folded +
                     "; the landmarks around them are out of order or misplaced (fix them in the "
                     "landmark file)" +
                     (c.report.flipped_orientation ? k_inward_hint : ""));

  // 3. Cut along the template's edges; patches by where each piece lies.
  Overlay o = overlay_template(disk, t, corner, what);
  c.mesh = std::move(o.mesh);
  c.input_vertices = face.positions.size();
  c.input_vertex.assign(c.mesh.positions.size(), -1);
  for (std::size_t v = 0; v < o.source.size(); ++v)
    if (o.source[v] >= 0 && std::size_t(o.source[v]) < disk.region_vertices)
      c.input_vertex[v] = region_vertex_input[std::size_t(o.source[v])];
  // Every working vertex as a blend of input vertices (a closed hole's centre is the mean of its
  // border), and the input's smooth normals blended the same way: a point the cut adds inside a
  // triangle gets the interpolated normal, not the flat triangle's.
  {
    const auto input_normals = vertex_normals(face);
    c.vertex_weights.resize(c.mesh.positions.size());
    c.vertex_normal.resize(c.mesh.positions.size());
    for (std::size_t v = 0; v < c.mesh.positions.size(); ++v) {
      // Most vertices are one vertex of the region: no blend to gather.
      if (o.weights[v].size() == 1 && o.weights[v][0].first < disk.region_vertices) {
        const std::uint32_t iv = region_vertex_input[o.weights[v][0].first];
        c.vertex_weights[v].push_back({iv, o.weights[v][0].second});
        c.vertex_normal[v] = normalized(o.weights[v][0].second * input_normals[iv]);
        continue;
      }
      std::map<std::uint32_t, double> w;
      for (const auto& [d, wd] : o.weights[v]) {
        if (d < disk.region_vertices) {
          w[region_vertex_input[d]] += wd;
        } else {
          const auto& loop = disk.fill_loops[d - disk.region_vertices];
          for (std::uint32_t r : loop) w[region_vertex_input[r]] += wd / double(loop.size());
        }
      }
      Vec3 n{0, 0, 0};
      for (const auto& [iv, wv] : w) {
        if (wv == 0) continue;
        c.vertex_weights[v].push_back({iv, wv});
        n = n + wv * input_normals[iv];
      }
      c.vertex_normal[v] = normalized(n);
    }
  }
  c.landmark_vertex.assign(o.landmark_vertex.begin(), o.landmark_vertex.end());
  // The face's own UVs on the cut mesh, per corner (seams stay seams): each cut triangle lies in
  // one input triangle, whose corner UVs interpolate at its corners.
  c.input_triangle.assign(c.mesh.triangles.size(), -1);
  for (std::size_t ti = 0; ti < c.mesh.triangles.size(); ++ti)
    if (o.parent[ti] < disk.region_triangles)
      c.input_triangle[ti] = region.triangle_polygon[o.parent[ti]];
  if (face.has_uvs()) {
    for (std::size_t ti = 0; ti < c.mesh.triangles.size(); ++ti) {
      Tri corners{0, 0, 0};
      const std::int64_t it = c.input_triangle[ti];
      for (int k = 0; k < 3; ++k) {
        Vec2 uv{0, 0};
        if (it >= 0) {
          const Tri& dt = disk.closed.triangles[o.parent[ti]];
          const Vec2 &a = disk.uv[dt[0]], &b = disk.uv[dt[1]], &d = disk.uv[dt[2]];
          const Vec2& p = o.domain[c.mesh.triangles[ti][std::size_t(k)]];
          const double den = (b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]);
          const double l1 =
              den != 0 ? ((p[0] - a[0]) * (d[1] - a[1]) - (p[1] - a[1]) * (d[0] - a[0])) / den : 0;
          const double l2 =
              den != 0 ? ((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])) / den : 0;
          const double l[3] = {1 - l1 - l2, l1, l2};
          for (int q = 0; q < 3; ++q)
            for (int e = 0; e < 2; ++e)
              uv[std::size_t(e)] +=
                  l[q] *
                  face.uvs[face.triangle_uvs[std::size_t(it)][std::size_t(q)]][std::size_t(e)];
        }
        corners[std::size_t(k)] = std::uint32_t(c.mesh.uvs.size());
        c.mesh.uvs.push_back(uv);
      }
      c.mesh.triangle_uvs.push_back(corners);
    }
  }
  // Patches are the pieces the traced paths cut the surface into: each piece takes the patch
  // that holds most of its area (by where its triangles' centres lie), so that a sliver left by
  // rounding next to a path cannot end up across it.
  {
    const auto key = [](std::uint32_t a, std::uint32_t b) {
      return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
    };
    std::unordered_set<std::uint64_t> cut;
    for (const auto& path : o.paths)
      for (std::size_t k = 0; k + 1 < path.size(); ++k) cut.insert(key(path[k], path[k + 1]));
    // Every triangle's edges, sorted by edge: a triangle's neighbours are its edges' runs.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> by_edge;
    by_edge.reserve(3 * c.mesh.triangles.size());
    for (std::uint32_t ti = 0; ti < c.mesh.triangles.size(); ++ti)
      for (int k = 0; k < 3; ++k)
        by_edge.push_back({key(c.mesh.triangles[ti][std::size_t(k)],
                               c.mesh.triangles[ti][std::size_t((k + 1) % 3)]),
                           ti});
    std::sort(by_edge.begin(), by_edge.end());
    int last_patch = -1;  // neighbouring triangles mostly lie in one patch: it is tried first
    c.triangle_patch.assign(c.mesh.triangles.size(), -1);
    std::vector<int> piece(c.mesh.triangles.size(), -1);
    int pieces = 0;
    for (std::uint32_t seed = 0; seed < c.mesh.triangles.size(); ++seed) {
      if (piece[seed] >= 0) continue;
      std::vector<std::uint32_t> stack{seed}, members;
      piece[seed] = pieces;
      std::map<int, double> area;
      while (!stack.empty()) {
        const std::uint32_t ti = stack.back();
        stack.pop_back();
        members.push_back(ti);
        const Tri& tri = c.mesh.triangles[ti];
        const Vec2 m{(o.domain[tri[0]][0] + o.domain[tri[1]][0] + o.domain[tri[2]][0]) / 3,
                     (o.domain[tri[0]][1] + o.domain[tri[1]][1] + o.domain[tri[2]][1]) / 3};
        last_patch = patch_at(t, corner, m, last_patch);
        area[last_patch] +=
            std::abs(signed_area(o.domain[tri[0]], o.domain[tri[1]], o.domain[tri[2]]));
        for (int k = 0; k < 3; ++k) {
          const std::uint64_t e = key(tri[std::size_t(k)], tri[std::size_t((k + 1) % 3)]);
          if (cut.count(e)) continue;
          for (auto it = std::lower_bound(by_edge.begin(), by_edge.end(),
                                          std::pair<std::uint64_t, std::uint32_t>{e, 0});
               it != by_edge.end() && it->first == e; ++it)
            if (piece[it->second] < 0) piece[it->second] = pieces, stack.push_back(it->second);
        }
      }
      int best = -1;
      double most = -1;
      for (const auto& [p, a] : area)
        if (a > most) most = a, best = p;
      for (std::uint32_t ti : members) c.triangle_patch[ti] = best;
      ++pieces;
    }
    for (int p : c.triangle_patch) (p >= 0 ? c.report.faces_in_atlas : c.report.faces_dropped)++;
  }
  c.report.region_triangles = disk.region_triangles;
  c.report.closed_holes = disk.closed.positions.size() - disk.region_vertices;

  stage("cut along the template");
  // 4. Borders by arc length along each template edge, then each patch's interior.
  c.atlas_uv.assign(c.mesh.positions.size(), Vec2{0, 0});
  c.in_atlas.assign(c.mesh.positions.size(), 0);
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const auto& path = o.paths[i];
    double len = 0;
    for (std::size_t k = 0; k + 1 < path.size(); ++k)
      len += length(c.mesh.positions[path[k + 1]] - c.mesh.positions[path[k]]);
    const Vec2 A = t.vertices[std::size_t(edges[i][0])].uv,
               B = t.vertices[std::size_t(edges[i][1])].uv;
    double s = 0;
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (k) s += length(c.mesh.positions[path[k]] - c.mesh.positions[path[k - 1]]);
      const double f = len > 0 ? s / len : 0;
      c.atlas_uv[path[k]] = {A[0] + f * (B[0] - A[0]), A[1] + f * (B[1] - A[1])};
      c.in_atlas[path[k]] = 1;
    }
  }
  std::vector<std::vector<std::uint32_t>> members(t.patches.size());
  for (std::uint32_t ti = 0; ti < c.mesh.triangles.size(); ++ti)
    if (c.triangle_patch[ti] >= 0) members[std::size_t(c.triangle_patch[ti])].push_back(ti);
  c.report.patches.resize(t.patches.size());
  // A patch on the template's outer border that covers no surface is where the face ends
  // short of the template (a forehead cut below the temples, a coarse scan): it is left out of
  // the atlas and reported. An inner patch with no surface means broken landmarks: an error.
  std::map<std::pair<int, int>, int> edge_uses;
  for (const auto& tp : t.patches)
    for (std::size_t k = 0; k < tp.vertices.size(); ++k) {
      const int a = tp.vertices[k], b = tp.vertices[(k + 1) % tp.vertices.size()];
      ++edge_uses[{std::min(a, b), std::max(a, b)}];
    }
  const auto on_border = [&](std::size_t p) {
    const auto& vs = t.patches[p].vertices;
    for (std::size_t k = 0; k < vs.size(); ++k) {
      const int a = vs[k], b = vs[(k + 1) % vs.size()];
      if (edge_uses[{std::min(a, b), std::max(a, b)}] == 1) return true;
    }
    return false;
  };
  for (std::size_t p = 0; p < t.patches.size(); ++p) {
    if (members[p].empty() && on_border(p)) {
      c.report.missing_patches.push_back(p);
      continue;
    }
    if (members[p].empty())
      throw InputError("mesh::correspond(): " + what + ": " + patch_label(t, p) +
                       " covers no surface");
    c.report.patches[p] = parameterize_patch(c.mesh, members[p], c.atlas_uv, c.in_atlas,
                                             what + ": " + patch_label(t, p));
    c.report.flipped += c.report.patches[p].flipped;
  }
  stage("patches");
  // 5. The result checks itself: a misplaced landmark gives a valid but broken atlas (a lip
  // patch that swallows the mouth's inside), which must not pass silently.
  const CorrespondCheck check = check_correspondence(c, t);
  stage("check");
  c.report.stages = stages;
  c.report.warnings.insert(c.report.warnings.end(), check.warnings.begin(), check.warnings.end());
  if (left_out)
    c.report.warnings.push_back(std::to_string(left_out) +
                                " triangle(s) of the face region left out: each names a vertex "
                                "twice or repeats another triangle");
  c.report.problems = check.problems;
  return c;
}

}  // namespace

Correspondence correspond(const Mesh& face, const FaceTemplate& t,
                          const std::vector<SurfacePoint>& landmarks, const std::string& what,
                          const CorrespondOptions& options) {
  Correspondence c = correspond_traced(face, t, landmarks, what, options, false);
  // A broken result on a mesh that closes its mouth (a mouth bag, the inside of a closed
  // head): the lip patches may have taken in what lies behind the lips. Traced again with that
  // cut away; kept when it passes. Faces that pass as they are stay as they were.
  if (!c.report.problems.empty() && options.cut_closed_openings) {
    try {
      Correspondence cut = correspond_traced(face, t, landmarks, what, options, true);
      if (!cut.report.pockets_cut.empty() && cut.report.problems.empty()) c = std::move(cut);
    } catch (const InputError&) {
      // The face with its openings cut does not correspond at all: the first result stands.
    }
  }
  if (!c.report.problems.empty() && !options.force) {
    const auto& problems = c.report.problems;
    std::string list;
    for (std::size_t i = 0; i < problems.size() && i < 6; ++i) list += "\n  " + problems[i];
    if (problems.size() > 6) list += "\n  ... and " + std::to_string(problems.size() - 6) + " more";
    throw InputError("mesh::correspond(): " + what + ": the correspondence is broken (" +
                     std::to_string(problems.size()) + " finding(s)):" + list +
                     "\nfix the landmarks (furrow landmarks, or by hand in the landmark file; "
                     "docs/templates.md) or keep the result anyway (furrow correspond --force)" +
                     (c.report.flipped_orientation ? k_inward_hint : ""));
  }
  c.input_topology = topology_hash(face);
  return c;
}

std::string topology_hash(const Mesh& mesh) {
  // Per source polygon its vertices, not the triangles: quads are split by their shape on
  // reading (adopt_triangulation), so a neutral and its blendshape differ in triangles.
  const bool by_polygon = mesh.triangle_polygon.size() == mesh.triangles.size();
  std::map<std::uint32_t, std::vector<std::uint32_t>> polygons;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    auto& p = polygons[by_polygon ? mesh.triangle_polygon[t] : std::uint32_t(t)];
    p.insert(p.end(), mesh.triangles[t].begin(), mesh.triangles[t].end());
  }
  std::string bytes;
  bytes.reserve(mesh.triangles.size() * 16);
  const auto put = [&](std::uint32_t v) {
    for (int b = 0; b < 4; ++b) bytes += char((v >> (8 * b)) & 0xff);
  };
  for (auto& [id, vertices] : polygons) {
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    put(std::uint32_t(vertices.size()));
    for (std::uint32_t v : vertices) put(v);
  }
  return map::sha256_hex(bytes);
}

Correspondence correspond_like(const Mesh& face, const Correspondence& reference,
                               const std::string& what) {
  if (face.positions.size() != reference.input_vertices)
    throw InputError("mesh::correspond_like(): " + what + " has " +
                     std::to_string(face.positions.size()) + " vertices, expected " +
                     std::to_string(reference.input_vertices) +
                     " (the topology of the face whose correspondence it follows)");
  if (!reference.input_topology.empty() && topology_hash(face) != reference.input_topology)
    throw InputError("mesh::correspond_like(): " + what + " has the vertex count (" +
                     std::to_string(face.positions.size()) +
                     ") of the face whose correspondence it follows, but other triangles or its "
                     "vertices in another order; expected that face's topology, or a "
                     "correspondence of its own (furrow correspond)");
  Correspondence c = reference;
  const auto normals = vertex_normals(face);
  for (std::size_t v = 0; v < c.mesh.positions.size(); ++v) {
    Vec3 p{0, 0, 0}, n{0, 0, 0};
    for (const auto& [iv, w] : c.vertex_weights[v]) {
      p = p + w * face.positions[iv];
      n = n + w * normals[iv];
    }
    c.mesh.positions[v] = p;
    c.vertex_normal[v] = normalized(n);
  }
  // The face's own UVs, which need not be the reference's (the same topology laid out anew, a
  // UDIM layout). Per working corner, interpolated from its input triangle's corner UVs: by its
  // vertex weights where they name that triangle's corners (as correspond() made them), else
  // (a corner whose weights name a neighbour's vertex) at its barycentric coordinates there
  // from the positions. Only where the face's layout is not the reference's, as found at the
  // corners of the first kind: a face of the reference's own layout keeps its very UVs. A face
  // without UVs has none here either, whatever the reference had (else its maps "in its own
  // UVs" were the reference's layout); a face with UVs gets them where the reference had none.
  if (!face.has_uvs()) {
    c.mesh.uvs.clear();
    c.mesh.triangle_uvs.clear();
  }
  const bool reference_uvs = c.mesh.has_uvs();
  if (face.has_uvs() && c.input_triangle.size() == c.mesh.triangles.size() &&
      face.triangle_uvs.size() == face.triangles.size()) {
    std::vector<Vec2> uvs;
    // Without the reference's UVs, a corner with no input triangle (a closed hole's) lies at
    // (0, 0): a triangle of no UV area, drawn nowhere in the face's own UVs.
    std::vector<Tri> triangle_uvs =
        reference_uvs ? c.mesh.triangle_uvs : std::vector<Tri>(c.mesh.triangles.size(), {0, 0, 0});
    if (!reference_uvs) c.mesh.uvs.assign(1, Vec2{0, 0});
    bool differ = !reference_uvs;
    for (std::size_t ti = 0; ti < c.mesh.triangles.size(); ++ti) {
      const std::int64_t it = c.input_triangle[ti];
      if (it < 0 || std::size_t(it) >= face.triangles.size()) continue;
      const Tri& input = face.triangles[std::size_t(it)];
      const Tri& corner_uv = face.triangle_uvs[std::size_t(it)];
      for (std::size_t k = 0; k < 3; ++k) {
        double l[3] = {0, 0, 0};
        bool by_weights = true;
        for (const auto& [iv, w] : c.vertex_weights[c.mesh.triangles[ti][k]]) {
          const auto q = std::find(input.begin(), input.end(), iv);
          if (q == input.end()) {
            by_weights = false;
            break;
          }
          l[q - input.begin()] += w;
        }
        if (!by_weights) {
          const Vec3 &a = face.positions[input[0]], e1 = face.positions[input[1]] - a,
                     e2 = face.positions[input[2]] - a;
          const double d11 = dot(e1, e1), d12 = dot(e1, e2), d22 = dot(e2, e2);
          const double den = d11 * d22 - d12 * d12;
          if (!(den > 0)) {  // a degenerate input triangle: the reference's UV stays
            if (reference_uvs) continue;
            l[0] = 1;  // or its first corner's
            l[1] = l[2] = 0;
          } else {
            const Vec3 p = c.mesh.positions[c.mesh.triangles[ti][k]] - a;
            const double dp1 = dot(p, e1), dp2 = dot(p, e2);
            l[1] = (d22 * dp1 - d12 * dp2) / den;
            l[2] = (d11 * dp2 - d12 * dp1) / den;
            l[0] = 1 - l[1] - l[2];
          }
        }
        Vec2 uv{0, 0};
        for (std::size_t q = 0; q < 3; ++q)
          uv = {uv[0] + l[q] * face.uvs[corner_uv[q]][0], uv[1] + l[q] * face.uvs[corner_uv[q]][1]};
        if (reference_uvs) {
          const Vec2& before = c.mesh.uvs[c.mesh.triangle_uvs[ti][k]];
          if (by_weights &&
              (std::abs(uv[0] - before[0]) > 1e-7 || std::abs(uv[1] - before[1]) > 1e-7))
            differ = true;
        }
        triangle_uvs[ti][k] = std::uint32_t(c.mesh.uvs.size() + uvs.size());
        uvs.push_back(uv);
      }
    }
    if (differ) {
      c.mesh.uvs.insert(c.mesh.uvs.end(), uvs.begin(), uvs.end());
      c.mesh.triangle_uvs = std::move(triangle_uvs);
    }
  }
  c.report.patches =
      measure_patches(c.mesh, c.triangle_patch, c.atlas_uv, reference.report.patches.size());
  c.report.flipped = 0;
  for (const auto& p : c.report.patches) c.report.flipped += p.flipped;
  return c;
}

Correspondence correspond_by_uvs(const Mesh& face, const FaceTemplate& t,
                                 const std::vector<Vec2>& input_uv,
                                 const std::vector<std::uint8_t>& valid, const std::string& what) {
  if (face.positions.size() != input_uv.size() || valid.size() != input_uv.size())
    throw InputError("mesh::correspond_by_uvs(): " + what + " has " +
                     std::to_string(face.positions.size()) + " vertices, expected " +
                     std::to_string(input_uv.size()));
  Correspondence c;
  c.input_vertices = face.positions.size();
  c.mesh.positions = face.positions;
  c.mesh.uvs = face.uvs;
  c.input_vertex.resize(face.positions.size());
  c.vertex_weights.resize(face.positions.size());
  for (std::size_t v = 0; v < face.positions.size(); ++v) {
    c.input_vertex[v] = std::int64_t(v);
    c.vertex_weights[v] = {{std::uint32_t(v), 1.0}};
  }
  c.vertex_normal = vertex_normals(face);
  c.atlas_uv = input_uv;
  c.in_atlas = valid;
  const PatchLocator patches(t);
  for (std::size_t ti = 0; ti < face.triangles.size(); ++ti) {
    const Tri& tri = face.triangles[ti];
    if (!valid[tri[0]] || !valid[tri[1]] || !valid[tri[2]]) {
      ++c.report.faces_dropped;
      continue;
    }
    // A triangle across an opening (upper to lower lip) has its centre in no patch.
    const Vec2 m{(input_uv[tri[0]][0] + input_uv[tri[1]][0] + input_uv[tri[2]][0]) / 3,
                 (input_uv[tri[0]][1] + input_uv[tri[1]][1] + input_uv[tri[2]][1]) / 3};
    const int p = patches.locate(m).patch;
    if (p < 0) {
      ++c.report.faces_dropped;
      continue;
    }
    c.mesh.triangles.push_back(tri);
    c.triangle_patch.push_back(p);
    c.input_triangle.push_back(std::int64_t(ti));
    if (face.has_uvs()) c.mesh.triangle_uvs.push_back(face.triangle_uvs[ti]);
    ++c.report.faces_in_atlas;
  }
  c.report.patches = measure_patches(c.mesh, c.triangle_patch, c.atlas_uv, t.patches.size());
  for (const auto& p : c.report.patches) c.report.flipped += p.flipped;
  c.input_topology = topology_hash(face);
  return c;
}

std::vector<Vec2> flatten_disk(const Mesh& face, const std::string& what, bool* conformal) {
  const DiskMap d = parameterize_disk(face, what);
  if (conformal) *conformal = d.conformal;
  return std::vector<Vec2>(d.uv.begin(), d.uv.begin() + long(d.region_vertices));
}

AtlasLocator::AtlasLocator(const Correspondence& c, int grid) : m_c(&c), m_grid(grid) {
  m_cells.resize(std::size_t(grid) * std::size_t(grid));
  for (std::uint32_t ti = 0; ti < c.mesh.triangles.size(); ++ti) {
    if (c.triangle_patch[ti] < 0) continue;
    double lo[2] = {1e9, 1e9}, hi[2] = {-1e9, -1e9};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 2; ++a) {
        lo[a] = std::min(lo[a], c.atlas_uv[c.mesh.triangles[ti][std::size_t(k)]][std::size_t(a)]);
        hi[a] = std::max(hi[a], c.atlas_uv[c.mesh.triangles[ti][std::size_t(k)]][std::size_t(a)]);
      }
    const auto cell = [&](double x) { return std::clamp(int(std::floor(x * grid)), 0, grid - 1); };
    for (int y = cell(lo[1] - 1e-6); y <= cell(hi[1] + 1e-6); ++y)
      for (int x = cell(lo[0] - 1e-6); x <= cell(hi[0] + 1e-6); ++x)
        m_cells[std::size_t(y) * std::size_t(grid) + std::size_t(x)].push_back(ti);
  }
}

bool AtlasLocator::locate(const Vec2& uv, std::uint32_t& triangle, std::array<double, 3>& bary,
                          double tolerance) const {
  if (!(uv[0] >= 0 && uv[0] <= 1 && uv[1] >= 0 && uv[1] <= 1)) return false;
  const int x = std::min(int(uv[0] * m_grid), m_grid - 1),
            y = std::min(int(uv[1] * m_grid), m_grid - 1);
  double best = -std::numeric_limits<double>::infinity();
  for (std::uint32_t ti : m_cells[std::size_t(y) * std::size_t(m_grid) + std::size_t(x)]) {
    const auto& tri = m_c->mesh.triangles[ti];
    const Vec2 &a = m_c->atlas_uv[tri[0]], &b = m_c->atlas_uv[tri[1]], &d = m_c->atlas_uv[tri[2]];
    const double den = (b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]);
    if (std::abs(den) < 1e-300) continue;
    const double l1 = ((uv[0] - a[0]) * (d[1] - a[1]) - (uv[1] - a[1]) * (d[0] - a[0])) / den;
    const double l2 = ((b[0] - a[0]) * (uv[1] - a[1]) - (b[1] - a[1]) * (uv[0] - a[0])) / den;
    const std::array<double, 3> l{1 - l1 - l2, l1, l2};
    // The worst coordinate scaled to an atlas distance: the nearest triangle wins.
    const double worst = std::min({l[0], l[1], l[2]}) * std::sqrt(std::abs(den));
    if (worst > best) {
      best = worst;
      triangle = ti;
      bary = l;
    }
  }
  if (best < -tolerance) return false;
  for (double& l : bary) l = std::max(l, 0.0);
  const double s = bary[0] + bary[1] + bary[2];
  for (double& l : bary) l /= s;
  return true;
}

Vec3 AtlasLocator::position(std::uint32_t ti, const std::array<double, 3>& bary) const {
  const auto& tri = m_c->mesh.triangles[ti];
  return bary[0] * m_c->mesh.positions[tri[0]] + bary[1] * m_c->mesh.positions[tri[1]] +
         bary[2] * m_c->mesh.positions[tri[2]];
}

}  // namespace furrow::mesh
