#include "furrow/map/content_check.hpp"

#include <cmath>
#include <cstdio>

#include "furrow/error.hpp"

namespace furrow::map {

void NormalCheck::add(const Map& rows, int y0) {
  if (rows.channels() < 3) return;  // the callers name a map of too few channels themselves
  const std::size_t c = std::size_t(rows.channels());
  for (int y = 0; y < rows.height(); ++y)
    for (int x = 0; x < rows.width(); ++x) {
      const std::size_t i = (std::size_t(y) * std::size_t(rows.width()) + std::size_t(x)) * c;
      const double v0 = rows.get(i), v1 = rows.get(i + 1), v2 = rows.get(i + 2);
      if (v0 == 0 && v1 == 0 && v2 == 0) continue;
      ++nonzero;
      const double length = std::sqrt(v0 * v0 + v1 * v1 + v2 * v2);
      // NaN and infinity are off unit too.
      if (std::abs(length - 1.0) <= tolerance) continue;
      if (off_unit++ == 0) {
        this->x = x;
        this->y = y0 + y;
        value[0] = float(v0), value[1] = float(v1), value[2] = float(v2);
      }
    }
}

bool NormalCheck::passes() const {
  return nonzero > 0 && double(off_unit) <= max_fraction * double(nonzero);
}

void NormalCheck::require(const std::string& file) const {
  if (passes()) return;
  if (nonzero == 0)
    throw InputError("'" + file +
                     "': every texel is zero; expected a normal map (unit x y z where the "
                     "surface is)");
  const double length = std::sqrt(double(value[0]) * value[0] + double(value[1]) * value[1] +
                                  double(value[2]) * value[2]);
  char text[512];
  std::snprintf(text, sizeof text,
                "'%s': texel (%d, %d) is (%g, %g, %g), of length %g, and %.1f%% of the %zu "
                "texels that are not zero are more than %g off unit length; expected unit "
                "normals, x y z from -1 to 1 (a normal map stored as colour, 0 to 1, is read as "
                "2c - 1 from PNG or JPEG: give it so, or convert it)",
                file.c_str(), x, y, double(value[0]), double(value[1]), double(value[2]), length,
                100.0 * double(off_unit) / double(nonzero), nonzero, tolerance);
  throw InputError(text);
}

void require_unit_normals(const Map& m, const std::string& file) {
  NormalCheck check;
  check.add(m, 0);
  check.require(file);
}

void require_height_map(const Map& m, const std::string& file) {
  const std::size_t c = std::size_t(m.channels()), n = m.texel_count();
  std::size_t non_finite = 0, first_bad = n;
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(m.get(i * c)) && non_finite++ == 0) first_bad = i;
  if (non_finite > 0) {
    char text[512];
    std::snprintf(text, sizeof text,
                  "'%s': the height at texel (%zu, %zu) is %g, and %zu texel(s) in all are not "
                  "finite; expected a finite height (channel 0) at every texel",
                  file.c_str(), first_bad % std::size_t(m.width()),
                  first_bad / std::size_t(m.width()), double(m.get(first_bad * c)), non_finite);
    throw InputError(text);
  }
  if (m.channels() < 3) return;
  constexpr double k_apart = 0.05;  // beyond a grey file's noise of a few 8-bit steps
  std::size_t coloured = 0, first = n;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = m.get(i * c), g = m.get(i * c + 1), b = m.get(i * c + 2);
    if (std::abs(r - g) <= k_apart && std::abs(r - b) <= k_apart) continue;
    if (coloured++ == 0) first = i;
  }
  if (double(coloured) <= 0.05 * double(n)) return;
  const std::size_t x = first % std::size_t(m.width()), y = first / std::size_t(m.width());
  char text[512];
  std::snprintf(text, sizeof text,
                "'%s': texel (%zu, %zu) is (%g, %g, %g), and %.1f%% of its texels have channels "
                "that differ; expected a displacement map: one channel, or grey (a normal map "
                "or a picture is not one)",
                file.c_str(), x, y, double(m.get(first * c)), double(m.get(first * c + 1)),
                double(m.get(first * c + 2)), 100.0 * double(coloured) / double(n));
  throw InputError(text);
}

}  // namespace furrow::map
