// Quaternion and vector math of the CPU references, written to mirror kernels/quaternion.cl
// formula for formula, so that device and reference agree to float rounding.
//
// Quaternions are (x, y, z, w), w the scalar part, as OpenCL float4 and Eigen's coeffs().
// All rotations are unit quaternions; q and -q are the same rotation.
#pragma once

#include <cmath>

namespace furrow::ops {

struct Vec3 {
  float x = 0, y = 0, z = 0;
};
struct Quat {
  float x = 0, y = 0, z = 0, w = 1;  // default: the identity
};

inline Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator*(float s, Vec3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
inline float dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3 a) {
  return std::sqrt(dot(a, a));
}
inline Vec3 normalize(Vec3 a) {
  const float l = length(a);
  return l > 0 ? (1.0f / l) * a : Vec3{};
}

inline Quat conj(Quat q) {
  return {-q.x, -q.y, -q.z, q.w};
}
inline float dot(Quat a, Quat b) {
  return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}
inline Quat normalize(Quat q) {
  const float l = std::sqrt(dot(q, q));
  return l > 0 ? Quat{q.x / l, q.y / l, q.z / l, q.w / l} : Quat{};
}

// The Hamilton product a (x) b: rotating by b, then by a.
inline Quat mul(Quat a, Quat b) {
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

// q v conj(q), for a unit q (the Rodrigues form: v + 2 w (u x v) + 2 u x (u x v)).
inline Vec3 rotate(Quat q, Vec3 v) {
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = 2.0f * cross(u, v);
  return v + q.w * t + cross(u, t);
}

// The shortest-arc rotation taking unit `from` to unit `to` (docs/method.md 2):
// normalize([from x to, 1 + from . to]); for opposite vectors (1 + from . to < 1e-6) a half
// turn about normalize(from x e_k), e_k the basis axis least aligned with `from`, so that
// device and reference agree.
inline Quat shortest_arc(Vec3 from, Vec3 to) {
  const float d = 1.0f + dot(from, to);
  if (d < 1e-6f) {
    const float ax = std::fabs(from.x), ay = std::fabs(from.y), az = std::fabs(from.z);
    const Vec3 e =
        (ax <= ay && ax <= az) ? Vec3{1, 0, 0} : (ay <= az ? Vec3{0, 1, 0} : Vec3{0, 0, 1});
    const Vec3 axis = normalize(cross(from, e));
    return {axis.x, axis.y, axis.z, 0.0f};
  }
  const Vec3 c = cross(from, to);
  return normalize(Quat{c.x, c.y, c.z, d});
}

// The sign of q chosen so that w >= 0: the same rotation, the half angle in [0, pi/2].
inline Quat canonical(Quat q) {
  return q.w < 0 ? Quat{-q.x, -q.y, -q.z, -q.w} : q;
}

// log q = (half angle) * axis for a unit q, taken on the canonical sign so that q and -q have
// the same logarithm.
inline Vec3 log(Quat q) {
  q = canonical(q);
  const Vec3 v{q.x, q.y, q.z};
  const float s = length(v);
  if (s < 1e-12f) return Vec3{};
  const float half_angle = std::atan2(s, q.w);
  return (half_angle / s) * v;
}

// The inverse of log: exp(u) = (sin|u| u/|u|, cos|u|).
inline Quat exp(Vec3 u) {
  const float a = length(u);
  if (a < 1e-12f) return Quat{u.x, u.y, u.z, 1.0f};
  const float k = std::sin(a) / a;
  return {k * u.x, k * u.y, k * u.z, std::cos(a)};
}

// q^g = exp(g log q): gain g on a rotation's angle.
inline Quat power(Quat q, float g) {
  return exp(g * log(q));
}

// The rotation angle of q in radians, in [0, pi].
inline float angle(Quat q) {
  q = canonical(q);
  return 2.0f * std::atan2(std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z), q.w);
}

}  // namespace furrow::ops
