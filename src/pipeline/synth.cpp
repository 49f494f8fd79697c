#include "furrow/pipeline/synth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <thread>

#include "furrow/error.hpp"
#include "furrow/name_table.hpp"

namespace furrow::pipeline::synth {
namespace {

using mesh::Vec2;
using mesh::Vec3;
using mesh::operator+;
using mesh::operator-;
using mesh::operator*;

// The mesh covers the atlas square with a margin (neck, sides, hairline beyond the template).
constexpr double kU0 = -0.15, kU1 = 1.15, kV0 = -0.12, kV1 = 1.10;
constexpr double kSpan = 24.0;  // cm per atlas unit at width = height = 1

double gauss(double dx, double dy, double sx, double sy) {
  return std::exp(-0.5 * (dx * dx / (sx * sx) + dy * dy / (sy * sy)));
}
double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Hash-based value noise (deterministic for a seed), smooth between lattice points.
double lattice(std::uint32_t seed, int i, int j) {
  std::uint32_t h =
      seed * 0x9E3779B1u ^ std::uint32_t(i) * 0x85EBCA77u ^ std::uint32_t(j) * 0xC2B2AE3Du;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  h *= 0x297A2D39u;
  h ^= h >> 15;
  return double(h) / 4294967295.0 * 2 - 1;
}
double value_noise(std::uint32_t seed, double x, double y) {
  const int i = int(std::floor(x)), j = int(std::floor(y));
  const double fx = x - i, fy = y - j;
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double a = lattice(seed, i, j), b = lattice(seed, i + 1, j), c = lattice(seed, i, j + 1),
               d = lattice(seed, i + 1, j + 1);
  return (1 - sy) * ((1 - sx) * a + sx * b) + sy * ((1 - sx) * c + sx * d);
}

// The template's 68 landmarks in atlas coordinates, and features derived from them.
struct Layout {
  std::array<Vec2, 68> lm;
  Vec2 eye[2], brow[2], mouth, mouth_corner[2], nose_top, nose_tip, nose_base, wing[2], chin;
  double eye_half_width = 0, mouth_half_width = 0;
};

Layout layout_of(const mesh::FaceTemplate& t) {
  Layout l;
  int found = 0;
  for (const auto& v : t.vertices)
    if (v.ibug68 >= 0 && v.ibug68 < 68) l.lm[std::size_t(v.ibug68)] = v.uv, ++found;
  if (found != 68)
    throw InputError("synth: template '" + t.name + "' does not have the 68 iBUG landmarks");
  const auto mean = [&](int a, int b) {
    Vec2 m{0, 0};
    for (int i = a; i <= b; ++i)
      m = {m[0] + l.lm[std::size_t(i)][0], m[1] + l.lm[std::size_t(i)][1]};
    return Vec2{m[0] / (b - a + 1), m[1] / (b - a + 1)};
  };
  l.eye[0] = mean(36, 41);
  l.eye[1] = mean(42, 47);
  l.brow[0] = mean(17, 21);
  l.brow[1] = mean(22, 26);
  l.mouth = mean(48, 59);
  l.mouth_corner[0] = l.lm[48];
  l.mouth_corner[1] = l.lm[54];
  l.nose_top = l.lm[27];
  l.nose_tip = l.lm[30];
  l.nose_base = l.lm[33];
  l.wing[0] = l.lm[31];
  l.wing[1] = l.lm[35];
  l.chin = l.lm[8];
  l.eye_half_width = 0.5 * std::abs(l.lm[39][0] - l.lm[36][0]);
  l.mouth_half_width = 0.5 * std::abs(l.lm[54][0] - l.lm[48][0]);
  return l;
}

// Distance from p to the segment a-b, and where along it (0..1).
double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b, double* along) {
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  if (along) *along = t;
  const double ex = p[0] - (a[0] + t * dx), ey = p[1] - (a[1] + t * dy);
  return std::sqrt(ex * ex + ey * ey);
}

// A groove along a polyline in cm coordinates: depth at its centre line, Gaussian across
// (sigma cm), fading out over its last fifth at both ends.
double groove(const Vec2& p, const std::vector<Vec2>& line, double depth, double sigma) {
  double best = 1e9, t_best = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    double t = 0;
    const double d = segment_distance(p, line[i], line[i + 1], &t);
    if (d < best) best = d, t_best = (double(i) + t) / double(line.size() - 1);
  }
  const double fade = smoothstep(0.0, 0.2, t_best) * smoothstep(0.0, 0.2, 1.0 - t_best);
  return -depth * fade * std::exp(-0.5 * best * best / (sigma * sigma));
}

class Generator {
 public:
  Generator(const Person& p, Expression e, const mesh::FaceTemplate& t)
      : m_p(p), m_e(e), m_l(layout_of(t)) {
    // Template landmarks and features in this person's cm coordinates.
    for (std::size_t i = 0; i < 68; ++i) m_lm[i] = cm(m_l.lm[i]);
    m_eye[0] = cm(m_l.eye[0]), m_eye[1] = cm(m_l.eye[1]);
    m_brow[0] = cm(m_l.brow[0]), m_brow[1] = cm(m_l.brow[1]);
    m_mouth = cm(m_l.mouth);
    m_eye_hw = m_l.eye_half_width * kSpan * p.width;
    m_mouth_hw = m_l.mouth_half_width * kSpan * p.width;
  }

  // Atlas (u, v) -> this person's (s, y) in cm.
  Vec2 cm(const Vec2& uv) const {
    return {(uv[0] - 0.5) * kSpan * m_p.width, (uv[1] - 0.5) * kSpan * m_p.height};
  }
  Vec2 to_uv(double s, double y) const {
    return {s / (kSpan * m_p.width) + 0.5, y / (kSpan * m_p.height) + 0.5};
  }

  // The head without details: radius around the vertical axis, features at the landmarks.
  double radius(double s, double y) const {
    const double th = s / 10.0;
    const double a = 8.6 * m_p.width, b = 10.0;
    double r = 1.0 / std::sqrt(std::pow(std::sin(th) / a, 2) + std::pow(std::cos(th) / b, 2));
    const double y_brow = 0.5 * (m_brow[0][1] + m_brow[1][1]);
    if (y > y_brow + 1) r -= 0.01 * std::pow(y - y_brow - 1, 2);  // the forehead slopes back
    const double y_m = m_mouth[1];
    if (y < y_m) r -= 0.05 * std::pow(y_m - y, 2) * (0.35 + std::pow(std::sin(th), 2));  // jaw
    for (int k = 0; k < 2; ++k) {
      const Vec2& e = m_eye[k];
      r -= 0.9 * gauss(s - e[0], y - e[1], 1.5 * m_eye_hw, 1.0);    // socket
      r += 0.45 * gauss(s - e[0], y - e[1], 0.9 * m_eye_hw, 0.45);  // eyeball under the lids
      r += 0.5 * gauss(s - m_brow[k][0], y - m_brow[k][1] + 0.2, 2.2, 0.7);  // brow ridge
      const Vec2 cheek{1.15 * e[0], e[1] - 2.3};
      r += 0.7 * m_p.cheeks * gauss(s - cheek[0], y - cheek[1], 1.8, 1.3);
      const Vec2 w = cm(m_l.wing[k]);
      r += 0.45 * m_p.nose * gauss(s - w[0], y - w[1], 0.45, 0.4);  // nose wings
    }
    // Nose: a ridge from the bridge to the tip, then down to the base.
    const Vec2 top = cm(m_l.nose_top), tip = cm(m_l.nose_tip), base = cm(m_l.nose_base);
    const double t = std::clamp((top[1] - y) / std::max(top[1] - tip[1], 1e-6), 0.0, 1.0);
    double ridge = (0.4 + 1.9 * t) * m_p.nose;
    if (y < tip[1])
      ridge *= std::exp(-0.5 * std::pow((tip[1] - y) / (0.55 * (tip[1] - base[1]) + 0.2), 2));
    if (y > top[1]) ridge *= std::exp(-0.5 * std::pow((y - top[1]) / 0.6, 2));
    r += ridge * gauss(s - tip[0], 0, 0.55 + 0.35 * t, 1);
    // Lips, the line between them, the chin.
    r += 0.45 * gauss(s - m_mouth[0], y - m_mouth[1], 0.85 * m_mouth_hw, 0.75);
    const double lip_line = 0.5 * (m_lm[62][1] + m_lm[66][1]);
    r -= 0.12 * gauss(0, y - lip_line, 1, 0.08) *
         (1 - smoothstep(0.8 * m_mouth_hw, m_mouth_hw, std::abs(s - m_mouth[0])));
    const Vec2 chin = cm(m_l.chin);
    r += 0.6 * gauss(s - chin[0], y - chin[1] - 1.2, 1.6, 1.1);
    return r;
  }

  // The expression's large-scale motion of the skin (cm, object space).
  Vec3 motion(double s, double y) const {
    Vec3 m{0, 0, 0};
    const double y_brow = 0.5 * (m_brow[0][1] + m_brow[1][1]);
    switch (m_e) {
      case Expression::neutral:
        break;
      case Expression::brows_up: {
        const double f =
            gauss(s, y - (y_brow + 1.2 * m_p.height), 6.0 * m_p.width, 2.2 * m_p.height);
        m = {0, 0.45 * f, 0.04 * f};
        break;
      }
      case Expression::frown:
        for (int k = 0; k < 2; ++k) {
          const double f = gauss(s - m_brow[k][0] * 0.6, y - y_brow, 2.2, 1.2);
          m = m + Vec3{-0.22 * f * (k == 0 ? -1 : 1), -0.3 * f, 0.05 * f};
        }
        break;
      case Expression::smile:
        for (int k = 0; k < 2; ++k) {
          const Vec2& c = m_lm[k == 0 ? 48 : 54];
          const double f = gauss(s - c[0], y - c[1], 1.6, 1.3);
          const Vec2 cheek{1.1 * m_eye[k][0], m_eye[k][1] - 2.6};
          const double g = gauss(s - cheek[0], y - cheek[1], 2.0, 1.5);
          m = m + Vec3{0.55 * f * (k == 0 ? -1 : 1), 0.45 * f + 0.3 * g, -0.15 * f + 0.1 * g};
        }
        break;
    }
    return m;
  }

  // Expression wrinkles (cm, along the normal; negative: grooves), laid out in atlas terms.
  double wrinkles(double s, double y) const {
    // Laid out in template terms: every offset scales with the person's face (W across, H up),
    // so that a wrinkle sits at the same template coordinates on every person; only the widths
    // and depths are physical.
    const double W = m_p.width, H = m_p.height;
    const auto at = [&](const Vec2& origin, double dx, double dy) {
      return Vec2{origin[0] + dx * W, origin[1] + dy * H};
    };
    const Vec2 p{s, y};
    double d = 0;
    const Vec2 brow_mid{0, 0.5 * (m_brow[0][1] + m_brow[1][1])};
    const double brow_w = std::abs(m_lm[26][0] - m_lm[17][0]) * 0.5;
    switch (m_e) {
      case Expression::neutral:
        break;
      case Expression::brows_up:
        for (int i = 0; i < 5; ++i) {
          std::vector<Vec2> line;
          for (int k = 0; k <= 8; ++k) {
            const double x = -0.9 + 1.8 * k / 8.0;  // across the brows
            line.push_back(at({x * brow_w, brow_mid[1]}, 0,
                              1.1 + 0.75 * i + 0.12 * std::cos(x * 1.6) + 0.05 * (i % 2)));
          }
          d += groove(p, line, 0.06, 0.16);
        }
        break;
      case Expression::frown:
        for (int k = -1; k <= 1; k += 2)
          d += groove(p,
                      {at(brow_mid, 0.3 * k, -0.6), at(brow_mid, 0.36 * k, 0.4),
                       at(brow_mid, 0.3 * k, 1.3)},
                      0.06, 0.13);
        d += groove(p, {at(brow_mid, -0.6, -1.0), at(brow_mid, 0.6, -1.0)}, 0.04, 0.12);
        break;
      case Expression::smile:
        for (int k = 0; k < 2; ++k) {
          const Vec2& c = m_lm[k == 0 ? 36 : 45];  // outer eye corners
          const double out = k == 0 ? -1 : 1;
          for (double a : {-0.45, 0.0, 0.45}) {
            const Vec2 dir{out * std::cos(a), std::sin(a)};
            d += groove(p, {at(c, 0.25 * dir[0], 0.25 * dir[1]), at(c, 1.6 * dir[0], 1.6 * dir[1])},
                        0.045, 0.11);
          }
          // Nasolabial fold: from above the nose wing, round the mouth corner.
          const Vec2 w = cm(m_l.wing[std::size_t(k)]), mc = m_lm[k == 0 ? 48 : 54];
          d += groove(p,
                      {at(w, out * 0.2, 0.5), at(w, out * 0.6, -0.5), at(mc, out * 0.5, 0.1),
                       at(mc, out * 0.6, -1.0)},
                      0.12, 0.25);
        }
        break;
    }
    return d;
  }

  // The person's own details: pores and aging lines.
  double own_details(double s, double y) const {
    double d = m_p.pores * (0.7 * value_noise(m_p.seed, s / 0.09, y / 0.09) +
                            0.3 * value_noise(m_p.seed + 7, s / 0.04, y / 0.04));
    for (const auto& l : m_p.aging) {
      const Vec2 c = cm({l.u, l.v});
      const double half = 0.5 * l.length * kSpan * m_p.width;
      const Vec2 dir{std::cos(l.angle), std::sin(l.angle)};
      d += groove({s, y},
                  {{c[0] - half * dir[0], c[1] - half * dir[1]},
                   {c[0], c[1] + 0.05},
                   {c[0] + half * dir[0], c[1] + half * dir[1]}},
                  l.depth, 0.045);
    }
    return d;
  }

  Vec3 base(double s, double y) const {
    const double r = radius(s, y), th = s / 10.0;
    return Vec3{r * std::sin(th), y, r * std::cos(th)} + motion(s, y);
  }

  // The surface point, its true normal, and the area element, at (s, y).
  void sample(double s, double y, bool own, Vec3* position, Vec3* normal, double* area) const {
    constexpr double h = 0.004;
    const Vec3 xs = (1 / (2 * h)) * (base(s + h, y) - base(s - h, y));
    const Vec3 xy = (1 / (2 * h)) * (base(s, y + h) - base(s, y - h));
    const Vec3 n0 = mesh::normalized(mesh::cross(xs, xy));
    const auto disp = [&](double a, double b) {
      return wrinkles(a, b) + (own ? own_details(a, b) : 0.0);
    };
    const double d = disp(s, y);
    const double ds = (disp(s + h, y) - disp(s - h, y)) / (2 * h);
    const double dy = (disp(s, y + h) - disp(s, y - h)) / (2 * h);
    const Vec3 ts = xs + ds * n0, ty = xy + dy * n0;
    const Vec3 c = mesh::cross(ts, ty);
    if (position) *position = base(s, y) + d * n0;
    if (normal) *normal = mesh::normalized(c);
    if (area) *area = mesh::length(c);
  }

  // Own UV (0..1 over the mesh's domain) <-> (s, y).
  Vec2 own_to_cm(double uo, double vo) const {
    return cm({kU0 + uo * (kU1 - kU0), kV0 + vo * (kV1 - kV0)});
  }

  const Person& person() const { return m_p; }
  const std::array<Vec2, 68>& landmarks_cm() const { return m_lm; }
  const Layout& layout() const { return m_l; }

 private:
  const Person& m_p;
  Expression m_e;
  Layout m_l;
  std::array<Vec2, 68> m_lm;
  Vec2 m_eye[2], m_brow[2], m_mouth;
  double m_eye_hw = 0, m_mouth_hw = 0;
};

// Rows of a size x size map, split over the host's threads.
void for_rows(int size, const std::function<void(int)>& row) {
  const int n = std::max(1, int(std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int i = 0; i < n; ++i)
    pool.emplace_back([&, i] {
      for (int y = i; y < size; y += n) row(y);
    });
  for (auto& t : pool) t.join();
}

}  // namespace

const char* to_string(Expression e) {
  static constexpr auto k_names =
      name_table<Expression>("expression", {{Expression::neutral, "neutral"},
                                            {Expression::brows_up, "brows_up"},
                                            {Expression::frown, "frown"},
                                            {Expression::smile, "smile"}});
  return k_names.name(e);
}

const std::vector<Expression>& expressions() {
  static const std::vector<Expression> all{Expression::brows_up, Expression::frown,
                                           Expression::smile};
  return all;
}

Person example_person() {
  Person p;
  p.name = "example";
  p.seed = 11;
  // Aging lines across the forehead and at the outer eye corners (where the brows-up furrows
  // and the smile's crow's feet form): a transfer that does not cancel them leaks them.
  p.aging = {{0.5, 0.80, 0.22, 0.03, 0.025},  {0.46, 0.86, 0.16, -0.05, 0.02},
             {0.18, 0.615, 0.05, -0.5, 0.02}, {0.82, 0.615, 0.05, 0.5, 0.02},
             {0.2, 0.585, 0.045, 0.3, 0.018}, {0.8, 0.585, 0.045, -0.3, 0.018}};
  return p;
}

Person target_person() {
  Person p;
  p.name = "target";
  p.seed = 97;
  p.width = 1.08;
  p.height = 0.95;
  p.nose = 0.8;
  p.cheeks = 1.3;
  p.pores = 0.005;
  p.columns = 520;
  p.rows = 430;
  p.flip_diagonals = true;
  p.aging = {{0.55, 0.74, 0.14, 0.1, 0.02}, {0.3, 0.5, 0.06, 0.2, 0.015}};
  return p;
}

Face make_face(const Person& p, Expression e, const mesh::FaceTemplate& t, bool displaced,
               bool own_details) {
  const Generator g(p, e, t);
  Face f;
  auto& m = f.mesh;
  const int C = p.columns, R = p.rows;
  if (C < 4 || R < 4) throw InputError("synth: a face needs at least 4 x 4 grid points");
  m.positions.resize(std::size_t(C) * std::size_t(R));
  m.uvs.resize(m.positions.size());
  for_rows(R, [&](int j) {
    for (int i = 0; i < C; ++i) {
      const double uo = double(i) / (C - 1), vo = double(j) / (R - 1);
      const Vec2 sy = g.own_to_cm(uo, vo);
      Vec3 pos = g.base(sy[0], sy[1]);
      if (displaced) g.sample(sy[0], sy[1], own_details, &pos, nullptr, nullptr);
      const std::size_t k = std::size_t(j) * std::size_t(C) + std::size_t(i);
      m.positions[k] = pos;
      m.uvs[k] = {uo, vo};
    }
  });
  const auto at = [C](int i, int j) { return std::uint32_t(j * C + i); };
  for (int j = 0; j + 1 < R; ++j)
    for (int i = 0; i + 1 < C; ++i) {
      const auto a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if (p.flip_diagonals) {
        m.triangles.push_back({a, b, d});
        m.triangles.push_back({b, c, d});
      } else {
        m.triangles.push_back({a, b, c});
        m.triangles.push_back({a, c, d});
      }
    }
  m.triangle_uvs = m.triangles;
  // Every template vertex, the 68 and the derived ones: the surface point at its atlas place
  // (the face is laid out like the template's atlas, so nothing is left to projection).
  f.landmarks.template_name = t.name;
  f.landmarks.points.resize(t.vertices.size());
  for (std::size_t v = 0; v < t.vertices.size(); ++v) {
    const Vec2 sy = g.cm(t.vertices[v].uv);
    Vec3 pos = g.base(sy[0], sy[1]);
    if (displaced) g.sample(sy[0], sy[1], own_details, &pos, nullptr, nullptr);
    f.landmarks.points[v].given = true;
    f.landmarks.points[v].point = pos;
  }
  return f;
}

namespace {

template <class Fn>
map::Map own_uv_map(const Person& p, Expression e, int size, int channels, Fn&& fn) {
  if (size < 8 || size > 16384)
    throw InputError("synth: map size " + std::to_string(size) + ", expected 8..16384");
  const mesh::FaceTemplate& t = mesh::default_face_template();
  const Generator g(p, e, t);
  map::Map out(size, size, channels);
  for_rows(size, [&](int y) {
    for (int x = 0; x < size; ++x) {
      const double uo = (x + 0.5) / size, vo = 1.0 - (y + 0.5) / size;
      const Vec2 sy = g.own_to_cm(uo, vo);
      fn(g, sy[0], sy[1], x, y, out);
    }
  });
  return out;
}

}  // namespace

mesh::Correspondence correspond(const Face& face, const mesh::FaceTemplate& t,
                                const std::string& what) {
  const mesh::SurfaceLocator locator(face.mesh);
  const auto placed = mesh::place_on_surface(face.mesh, locator, t, face.landmarks, what);
  return mesh::correspond(face.mesh, t, placed, what);
}

map::Map true_normals(const Person& p, Expression e, int size, bool own_details) {
  return own_uv_map(p, e, size, 4,
                    [&](const Generator& g, double s, double y, int x, int r, map::Map& out) {
                      Vec3 n;
                      g.sample(s, y, own_details, nullptr, &n, nullptr);
                      for (int c = 0; c < 3; ++c) out.set(x, r, c, float(n[std::size_t(c)]));
                      out.set(x, r, 3, 1.0f);
                    });
}

namespace {

// Texels within `radius_cm` (a square window) of a set texel.
map::Map dilate(const map::Map& m, double texel_cm, double radius_cm) {
  const int r = std::max(0, int(std::ceil(radius_cm / texel_cm)));
  const int W = m.width(), H = m.height();
  map::Map rows(W, H, 1), out(W, H, 1);
  for (int y = 0; y < H; ++y) {
    int last = -1000000;  // the latest set texel at or left of x + r
    for (int x = 0; x < W + r; ++x) {
      if (x < W && m.get(x, y, 0) > 0.5f) last = x;
      const int at = x - r;
      if (at >= 0 && at < W) rows.set(at, y, 0, x - last <= 2 * r ? 1.0f : 0.0f);
    }
  }
  for (int x = 0; x < W; ++x) {
    int last = -1000000;
    for (int y = 0; y < H + r; ++y) {
      if (y < H && rows.get(x, y, 0) > 0.5f) last = y;
      const int at = y - r;
      if (at >= 0 && at < H) out.set(x, at, 0, y - last <= 2 * r ? 1.0f : 0.0f);
    }
  }
  return out;
}

double texel_cm(const Person& p, int size) {
  return std::min((kU1 - kU0) * kSpan * p.width, (kV1 - kV0) * kSpan * p.height) / size;
}

}  // namespace

map::Map wrinkle_region(const Person& p, Expression e, int size) {
  // Within 3 mm of where the expression's wrinkles are at least a tenth of a millimetre deep.
  const map::Map deep = own_uv_map(
      p, e, size, 1, [&](const Generator& g, double s, double y, int x, int r, map::Map& out) {
        out.set(x, r, 0, -g.wrinkles(s, y) > 0.01 ? 1.0f : 0.0f);
      });
  return dilate(deep, texel_cm(p, size), 0.3);
}

map::Map aging_region(const Person& p, int size) {
  Person lines = p;
  lines.pores = 0;
  const map::Map deep =
      own_uv_map(lines, Expression::neutral, size, 1,
                 [&](const Generator& g, double s, double y, int x, int r, map::Map& out) {
                   out.set(x, r, 0, -g.own_details(s, y) > 0.005 ? 1.0f : 0.0f);
                 });
  return dilate(deep, texel_cm(p, size), 0.2);
}

mesh::Vec2 atlas_uv_of_vertex(const Person& p, std::size_t v) {
  const int i = int(v % std::size_t(p.columns)), j = int(v / std::size_t(p.columns));
  return {kU0 + (kU1 - kU0) * i / (p.columns - 1), kV0 + (kV1 - kV0) * j / (p.rows - 1)};
}

mesh::Vec2 cm_per_atlas_unit(const Person& p) {
  return {kSpan * p.width, kSpan * p.height};
}

map::Map texel_area(const Person& p, Expression e, int size) {
  const double du = (kU1 - kU0) * kSpan * p.width / size,
               dv = (kV1 - kV0) * kSpan * p.height / size;
  return own_uv_map(p, e, size, 1,
                    [&](const Generator& g, double s, double y, int x, int r, map::Map& out) {
                      double a = 0;
                      g.sample(s, y, false, nullptr, nullptr, &a);
                      out.set(x, r, 0, float(a * du * dv));
                    });
}

}  // namespace furrow::pipeline::synth
