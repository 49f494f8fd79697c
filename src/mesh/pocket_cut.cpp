#include "pocket_cut.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace furrow::mesh {

namespace {

// An opening of the face by its landmarks in the iBUG 68-point scheme: the loop around it, which
// runs from one corner (`first`) over the upper side to the other corner (`corner_b`) and back
// over the lower side; the two points whose distance is its width; a point above it. Only the
// mouth: lid bands that take in the fold under a lid stay within the check's bounds, and
// cutting behind the lids of Lee Perry-Smith's open eyes moved their corners and folded the
// brow patch next to them.
struct Opening {
  const char* name;
  int first, last, corner_b, width_a, width_b, above;
};
constexpr Opening k_openings[] = {{"mouth", 60, 67, 64, 48, 54, 33}};

// Distances in the opening's widths. A border of the mesh this near the opening's landmarks
// makes it open (the reach within which `furrow landmarks` moves them onto a border).
constexpr double k_open_reach = 0.25;
// The region's surface this near them is looked at, and a pocket's triangle this near them
// starts it.
constexpr double k_look_reach = 0.5, k_start_reach = 0.1;
// A triangle is enclosed when every ray from it within k_cone_degrees of its normal meets the
// mesh: the walls of a closed mouth, of a socket or of the inside of a closed head look at other
// surface wherever they look, while skin, even in a fold, sees out in some direction.
constexpr double k_cone_degrees = 40;
// Behind the opening: seen along its loop's normal, within this margin of its polygon (in
// widths), so that a closed mouth's slit of a polygon still has room around it.
constexpr double k_behind_margin = 0.1;

// How far outside the opening a point lies, seen along its loop's normal (Newell's): 0 inside
// the loop's polygon.
class LoopView {
 public:
  LoopView(const std::vector<SurfacePoint>& landmarks, const std::vector<int>& loop) {
    Vec3 n{0, 0, 0}, c{0, 0, 0};
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const Vec3& a = landmarks[std::size_t(loop[k])].position;
      const Vec3& b = landmarks[std::size_t(loop[(k + 1) % loop.size()])].position;
      n = n + cross(a, b);
      c = c + (1.0 / double(loop.size())) * a;
    }
    n = normalized(n);
    const Vec3 any = std::abs(n[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    m_u = normalized(cross(n, any)), m_v = cross(n, m_u), m_c = c;
    for (int i : loop) m_polygon.push_back(flat(landmarks[std::size_t(i)].position));
  }
  double distance_outside(const Vec3& p) const {
    const Vec2 q = flat(p);
    bool inside = false;
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0, j = m_polygon.size() - 1; k < m_polygon.size(); j = k++) {
      const Vec2 &a = m_polygon[k], &b = m_polygon[j];
      if ((a[1] > q[1]) != (b[1] > q[1]) &&
          q[0] < (b[0] - a[0]) * (q[1] - a[1]) / (b[1] - a[1]) + a[0])
        inside = !inside;
      const double ex = b[0] - a[0], ey = b[1] - a[1], l = ex * ex + ey * ey;
      const double f =
          l > 0 ? std::clamp(((q[0] - a[0]) * ex + (q[1] - a[1]) * ey) / l, 0.0, 1.0) : 0;
      d = std::min(d, std::hypot(q[0] - a[0] - f * ex, q[1] - a[1] - f * ey));
    }
    return inside ? 0 : d;
  }

 private:
  Vec2 flat(const Vec3& p) const { return {dot(p - m_c, m_u), dot(p - m_c, m_v)}; }
  Vec3 m_u, m_v, m_c;
  std::vector<Vec2> m_polygon;
};

// The triangles around each vertex, compressed (CSR).
struct VertexTriangles {
  std::vector<std::uint32_t> start, triangles;
  explicit VertexTriangles(const Mesh& m) : start(m.positions.size() + 1, 0) {
    for (const Tri& x : m.triangles)
      for (auto v : x) ++start[v + 1];
    for (std::size_t v = 0; v < m.positions.size(); ++v) start[v + 1] += start[v];
    triangles.resize(start.back());
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t ti = 0; ti < m.triangles.size(); ++ti)
      for (auto v : m.triangles[ti]) triangles[fill[v]++] = ti;
  }
  template <typename F>
  void around(std::uint32_t v, F&& f) const {
    for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) f(triangles[k]);
  }
};

bool holds(const Tri& x, std::uint32_t v) {
  return x[0] == v || x[1] == v || x[2] == v;
}

Vec3 centroid(const Mesh& m, std::uint32_t ti) {
  const Tri& x = m.triangles[ti];
  return (1.0 / 3) * (m.positions[x[0]] + m.positions[x[1]] + m.positions[x[2]]);
}

double triangle_area(const Mesh& m, std::uint32_t ti) {
  const Tri& x = m.triangles[ti];
  return 0.5 * length(cross(m.positions[x[1]] - m.positions[x[0]],
                            m.positions[x[2]] - m.positions[x[0]]));
}

// Whether every ray of the cone around triangle ti's normal meets `near` within `reach`.
bool enclosed(const Mesh& m, std::uint32_t ti, const SurfaceLocator& near, double reach) {
  const Tri& x = m.triangles[ti];
  const Vec3 e = m.positions[x[1]] - m.positions[x[0]];
  const Vec3 n = normalized(cross(e, m.positions[x[2]] - m.positions[x[0]]));
  if (length(n) == 0) return false;
  const Vec3 u = normalized(e), w = cross(n, u);
  const Vec3 from = centroid(m, ti) + 1e-6 * reach * n;  // off its own plane
  const double tilt = k_cone_degrees * M_PI / 180;
  if (!near.segment_hits(from, reach * n)) return false;
  for (int k = 0; k < 6; ++k) {
    const double a = k * M_PI / 3;
    const Vec3 d = std::cos(tilt) * n + std::sin(tilt) * (std::cos(a) * u + std::sin(a) * w);
    if (!near.segment_hits(from, reach * d)) return false;
  }
  return true;
}

}  // namespace

std::vector<std::pair<std::string, std::size_t>> cut_pockets(const Mesh& face,
                                                             const FaceTemplate& t,
                                                             std::vector<SurfacePoint>& landmarks,
                                                             std::vector<std::uint8_t>& kept) {
  std::vector<std::pair<std::string, std::size_t>> cuts;
  const auto index = [&](int ibug) {
    for (std::size_t i = 0; i < t.vertices.size(); ++i)
      if (t.vertices[i].ibug68 == ibug) return int(i);
    return -1;
  };
  const VertexTriangles around(face);
  // Rays reach across the whole mesh: from inside a closed head they meet its other side.
  double reach = 0;
  for (const Vec3& p : face.positions) reach = std::max(reach, length(p - face.positions[0]));
  reach *= 2;
  std::unique_ptr<SurfaceLocator> locator;  // built for the first pocket
  for (const Opening& o : k_openings) {
    std::vector<int> loop;
    for (int ibug = o.first; ibug <= o.last; ++ibug) loop.push_back(index(ibug));
    const int wa = index(o.width_a), wb = index(o.width_b);
    if (wa < 0 || wb < 0 || index(o.above) < 0 || std::count(loop.begin(), loop.end(), -1))
      continue;
    const double width =
        length(landmarks[std::size_t(wa)].position - landmarks[std::size_t(wb)].position);
    if (!(width > 0)) continue;
    const auto nearest = [&](const Vec3& p) {
      double d = std::numeric_limits<double>::infinity();
      for (int i : loop) d = std::min(d, length(p - landmarks[std::size_t(i)].position));
      return d / width;
    };
    // Open: a border of the mesh near the opening's points.
    bool open = false;
    for (std::uint32_t v = 0; v < face.positions.size() && !open; ++v) {
      if (nearest(face.positions[v]) >= k_open_reach) continue;
      around.around(v, [&](std::uint32_t ti) {
        for (auto w : face.triangles[ti]) {
          int n = 0;
          around.around(v, [&](std::uint32_t tj) { n += holds(face.triangles[tj], w); });
          open = open || (w != v && n == 1);
        }
      });
    }
    if (open) continue;
    // Which of the region's triangles near the opening, and behind it (seen along the normal of
    // its landmarks' loop, within a margin of it), are enclosed: what lies behind the skin
    // around the opening (a lid's fold at the eye's corner) stays.
    const LoopView view(landmarks, loop);
    std::vector<std::uint32_t> looked;
    for (std::uint32_t ti = 0; ti < face.triangles.size(); ++ti)
      if (kept[ti] && nearest(centroid(face, ti)) < k_look_reach &&
          view.distance_outside(centroid(face, ti)) < k_behind_margin * width)
        looked.push_back(ti);
    if (!locator) locator = std::make_unique<SurfaceLocator>(face);
    std::vector<std::uint8_t> shut(face.triangles.size(), 0);
    for (std::uint32_t ti : looked) shut[ti] = enclosed(face, ti, *locator, reach);
    // The pocket: the enclosed triangles connected (by edges) to one next to the opening's
    // landmarks.
    std::vector<std::uint8_t> pocket(face.triangles.size(), 0);
    std::vector<std::uint32_t> stack;
    for (std::uint32_t ti : looked)
      if (shut[ti] && nearest(centroid(face, ti)) < k_start_reach)
        pocket[ti] = 1, stack.push_back(ti);
    while (!stack.empty()) {
      const std::uint32_t ti = stack.back();
      stack.pop_back();
      const Tri& x = face.triangles[ti];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t b = x[std::size_t((k + 1) % 3)];
        around.around(x[std::size_t(k)], [&](std::uint32_t nb) {
          if (shut[nb] && !pocket[nb] && holds(face.triangles[nb], b))
            pocket[nb] = 1, stack.push_back(nb);
        });
      }
    }
    std::size_t n = 0;
    double area = 0;
    for (std::uint32_t ti : looked)
      if (pocket[ti]) ++n, area += triangle_area(face, ti);
    if (n == 0) continue;
    // The pocket's edge: kept triangles' edges that a pocket triangle shares, each with its
    // kept triangle. Its vertices nearest the opening's two corners part it into the upper arc
    // (nearer the point above the opening) and the lower one, and the opening's landmarks move
    // onto their own arc, as they would onto an open mouth's border.
    struct Edge {
      std::uint32_t a, b, triangle;
    };
    std::vector<Edge> edge;
    for (std::uint32_t ti : looked) {
      if (pocket[ti]) continue;
      const Tri& x = face.triangles[ti];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = x[std::size_t(k)], b = x[std::size_t((k + 1) % 3)];
        bool shared = false;
        around.around(a, [&](std::uint32_t tj) {
          shared = shared || (pocket[tj] && holds(face.triangles[tj], b));
        });
        if (shared) edge.push_back({a, b, ti});
      }
    }
    if (edge.empty()) continue;
    // Walk the edge from the corner's nearest vertex: a kept triangle's edge runs b -> a on the
    // pocket's side, so following a -> b keeps the pocket on one hand.
    const auto nearest_vertex = [&](const Vec3& p) {
      std::uint32_t best = edge[0].a;
      for (const Edge& e : edge)
        if (length(face.positions[e.a] - p) < length(face.positions[best] - p)) best = e.a;
      return best;
    };
    const std::uint32_t c0 = nearest_vertex(landmarks[std::size_t(loop.front())].position);
    const std::uint32_t c1 =
        nearest_vertex(landmarks[std::size_t(loop[std::size_t(o.corner_b - o.first)])].position);
    std::vector<std::vector<std::size_t>> arcs(2);  // edges from c0 to c1, then back to c0
    {
      std::uint32_t v = c0;
      int arc = 0;
      for (std::size_t steps = 0; steps <= edge.size(); ++steps) {
        std::size_t next = edge.size();
        for (std::size_t k = 0; k < edge.size() && next == edge.size(); ++k)
          if (edge[k].a == v) next = k;
        if (next == edge.size()) break;
        arcs[std::size_t(arc)].push_back(next);
        v = edge[next].b;
        if (v == c1) arc = 1;
        if (v == c0) break;
      }
      if (v != c0 || arcs[0].empty() || arcs[1].empty()) continue;  // not one loop: leave it
    }
    const Vec3 above = landmarks[std::size_t(index(o.above))].position;
    const auto mean_distance = [&](const std::vector<std::size_t>& arc) {
      double d = 0;
      for (auto k : arc) d += length(face.positions[edge[k].a] - above);
      return d / double(arc.size());
    };
    const std::size_t upper = mean_distance(arcs[0]) < mean_distance(arcs[1]) ? 0 : 1;
    std::vector<SurfacePoint> moved = landmarks;
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const int ibug = o.first + int(k);
      const bool is_corner = ibug == o.first || ibug == o.corner_b;
      const bool is_upper = ibug < o.corner_b;
      SurfacePoint& p = moved[std::size_t(loop[k])];
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t a = 0; a < 2; ++a) {
        if (!is_corner && (a == upper) != is_upper) continue;
        for (auto e : arcs[a]) {
          const Vec3 q = closest_on_segment(landmarks[std::size_t(loop[k])].position,
                                            face.positions[edge[e].a], face.positions[edge[e].b]);
          const double d = length(q - landmarks[std::size_t(loop[k])].position);
          if (d < best) {
            best = d, p.triangle = edge[e].triangle, p.position = q;
            p.bary = barycentric(face, p.triangle, q);
          }
        }
      }
    }
    landmarks = std::move(moved);
    for (std::uint32_t ti : looked)
      if (pocket[ti]) kept[ti] = 0;
    cuts.push_back({o.name, n});
  }
  return cuts;
}

}  // namespace furrow::mesh
