#include "furrow/pipeline/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "furrow/error.hpp"

namespace furrow::pipeline {
namespace {

bool angle_at(const map::Map& a, const map::Map& b, std::size_t i, double* degrees) {
  double na = 0, nb = 0, d = 0;
  for (int c = 0; c < 3; ++c) {
    const double x = a.get(i * std::size_t(a.channels()) + std::size_t(c));
    const double y = b.get(i * std::size_t(b.channels()) + std::size_t(c));
    na += x * x, nb += y * y, d += x * y;
  }
  if (!(na > 0) || !(nb > 0) || !std::isfinite(na) || !std::isfinite(nb)) return false;
  // atan2 of |a x b| and a.b keeps small angles exact, where acos of a rounded dot does not.
  double cx = 0;
  {
    const double ax = a.get(i * std::size_t(a.channels())),
                 ay = a.get(i * std::size_t(a.channels()) + 1),
                 az = a.get(i * std::size_t(a.channels()) + 2);
    const double bx = b.get(i * std::size_t(b.channels())),
                 by = b.get(i * std::size_t(b.channels()) + 1),
                 bz = b.get(i * std::size_t(b.channels()) + 2);
    const double x = ay * bz - az * by, y = az * bx - ax * bz, z = ax * by - ay * bx;
    cx = std::sqrt(x * x + y * y + z * z);
  }
  *degrees = std::atan2(cx, d) * 180.0 / 3.14159265358979323846;
  return true;
}

void check(const map::Map& a, const map::Map& b) {
  if (a.width() != b.width() || a.height() != b.height() || a.channels() < 3 || b.channels() < 3)
    throw InputError("pipeline::angle_error(): normal maps of " + std::to_string(a.width()) +
                     " x " + std::to_string(a.height()) + " and " + std::to_string(b.width()) +
                     " x " + std::to_string(b.height()) +
                     ", expected one size and 3 or more channels");
}

}  // namespace

AngleStats angle_error(const map::Map& a, const map::Map& b, const map::Map& area,
                       const map::Map* mask) {
  check(a, b);
  if (area.width() != a.width() || area.height() != a.height() ||
      (mask && (mask->width() != a.width() || mask->height() != a.height())))
    throw InputError("pipeline::angle_error(): the area and mask maps must have the normals' size");
  std::vector<std::pair<double, double>> v;  // angle, weight
  AngleStats s;
  double sum = 0;
  for (std::size_t i = 0; i < a.texel_count(); ++i) {
    if (mask && !(mask->get(i * std::size_t(mask->channels())) > 0.5f)) continue;
    const double w = area.get(i * std::size_t(area.channels()));
    double deg = 0;
    if (!(w > 0) || !angle_at(a, b, i, &deg)) continue;
    v.push_back({deg, w});
    sum += deg * w;
    s.area += w;
  }
  s.texels = v.size();
  if (v.empty() || !(s.area > 0)) return s;
  s.mean = sum / s.area;
  std::sort(v.begin(), v.end());
  double acc = 0;
  for (const auto& [deg, w] : v) {
    acc += w;
    if (acc >= 0.95 * s.area) {
      s.p95 = deg;
      break;
    }
  }
  return s;
}

map::Map angle_map(const map::Map& a, const map::Map& b) {
  check(a, b);
  map::Map out(a.width(), a.height(), 1);
  for (std::size_t i = 0; i < a.texel_count(); ++i) {
    double deg = 0;
    out.set(i, angle_at(a, b, i, &deg) ? float(deg) : 0.0f);
  }
  return out;
}

}  // namespace furrow::pipeline
