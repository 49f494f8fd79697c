#include "furrow/pipeline/preview.hpp"

#include <algorithm>
#include <cmath>

#include "furrow/error.hpp"
#include "glyphs_5x7.hpp"

namespace furrow::pipeline {
namespace {

constexpr float kBackground = 0.12f;

std::array<float, 3> inferno(double t) {
  // Matplotlib's "inferno" at eight stops, linearly interpolated between them.
  static const float stops[8][3] = {{0.001f, 0.000f, 0.014f}, {0.155f, 0.044f, 0.325f},
                                    {0.397f, 0.083f, 0.433f}, {0.634f, 0.165f, 0.390f},
                                    {0.847f, 0.298f, 0.246f}, {0.968f, 0.510f, 0.069f},
                                    {0.979f, 0.772f, 0.200f}, {0.988f, 0.998f, 0.645f}};
  t = std::clamp(t, 0.0, 1.0) * 7.0;
  const int i = std::min(6, int(t));
  const double f = t - i;
  return {float((1 - f) * stops[i][0] + f * stops[i + 1][0]),
          float((1 - f) * stops[i][1] + f * stops[i + 1][1]),
          float((1 - f) * stops[i][2] + f * stops[i + 1][2])};
}

// The mean of `image` over the source box of pixel (x, y) of its w x h drawing (or its nearest
// texel).
float sample_box(const map::Map& image, int x, int y, int w, int h, int c) {
  const double sx = double(image.width()) / w, sy = double(image.height()) / h;
  const int x0 = int(x * sx), x1 = std::max(x0 + 1, int((x + 1) * sx));
  const int y0 = int(y * sy), y1 = std::max(y0 + 1, int((y + 1) * sy));
  double sum = 0;
  int n = 0;
  const int ch = image.channels() >= 3 ? c : 0;
  for (int yy = y0; yy < std::min(y1, image.height()); ++yy)
    for (int xx = x0; xx < std::min(x1, image.width()); ++xx) sum += image.get(xx, yy, ch), ++n;
  return n ? float(sum / n) : kBackground;
}

}  // namespace

map::Map shade_normals(const map::Map& n, const mesh::Vec3& light) {
  if (n.channels() < 3)
    throw InputError("pipeline::shade_normals(): a normal map has 3 or 4 channels, not " +
                     std::to_string(n.channels()));
  const mesh::Vec3 l = mesh::normalized(light);
  map::Map out(n.width(), n.height(), 3);
  for (int y = 0; y < n.height(); ++y)
    for (int x = 0; x < n.width(); ++x) {
      const bool on = n.channels() < 4 || n.get(x, y, 3) > 0.5f;
      float v = kBackground;
      if (on) {
        const double d = n.get(x, y, 0) * l[0] + n.get(x, y, 1) * l[1] + n.get(x, y, 2) * l[2];
        v = float(std::pow(std::clamp(0.08 + 0.92 * std::max(0.0, d), 0.0, 1.0), 1 / 2.2));
      }
      for (int c = 0; c < 3; ++c) out.set(x, y, c, v);
    }
  return out;
}

namespace {
// The rotation angle in degrees of texel i of a quaternion map (2 acos |w|) or of a log map
// (2 |l|); NaN where the texel is not finite.
double rotation_degrees(const map::Map& m, std::size_t i) {
  constexpr double k_deg = 180 / 3.14159265358979;
  if (m.channels() == 3) {
    const double x = m.get(3 * i), y = m.get(3 * i + 1), z = m.get(3 * i + 2);
    return 2 * std::sqrt(x * x + y * y + z * z) * k_deg;
  }
  const double w = std::min(1.0, std::abs(double(m.get(4 * i + 3))));
  return std::isfinite(w) ? 2 * std::acos(w) * k_deg : NAN;
}
}  // namespace

map::Map angle_heat(const map::Map& q, float max_degrees) {
  if (q.channels() != 4 && q.channels() != 3)
    throw InputError("pipeline::angle_heat(): the map has " + std::to_string(q.channels()) +
                     " channels; expected a quaternion map (4) or a log map (3)");
  if (!(max_degrees > 0)) throw InputError("pipeline::angle_heat(): max_degrees must be > 0");
  map::Map out(q.width(), q.height(), 3);
  for (std::size_t i = 0; i < q.texel_count(); ++i) {
    const double deg = rotation_degrees(q, i);
    const auto rgb = inferno(std::isfinite(deg) ? deg / max_degrees : 0.0);
    for (int c = 0; c < 3; ++c) out.set(3 * i + std::size_t(c), rgb[std::size_t(c)]);
  }
  return out;
}

float angle_percentile(const std::vector<const map::Map*>& quaternions, double percentile,
                       std::size_t stride) {
  std::vector<float> a;
  for (const map::Map* q : quaternions) {
    if (!q || (q->channels() != 4 && q->channels() != 3)) continue;
    for (std::size_t i = 0; i < q->texel_count(); i += std::max<std::size_t>(1, stride)) {
      const double deg = rotation_degrees(*q, i);
      if (std::isfinite(deg)) a.push_back(float(deg));
    }
  }
  if (a.empty()) return 0.0f;
  const std::size_t k =
      std::min(a.size() - 1, std::size_t(std::clamp(percentile, 0.0, 100.0) / 100 * a.size()));
  std::nth_element(a.begin(), a.begin() + std::ptrdiff_t(k), a.end());
  return a[k];
}

map::Map value_heat(const map::Map& v, float top) {
  if (!(top > 0)) throw InputError("pipeline::value_heat(): top must be > 0");
  map::Map out(v.width(), v.height(), 3);
  for (std::size_t i = 0; i < v.texel_count(); ++i) {
    const double x = v.get(i * std::size_t(v.channels()));
    const auto rgb = inferno(std::isfinite(x) ? x / top : 0.0);
    for (int c = 0; c < 3; ++c) out.set(i * 3 + std::size_t(c), rgb[std::size_t(c)]);
  }
  return out;
}

map::Map heat_legend(int width, int height) {
  map::Map out(std::max(1, width), std::max(1, height), 3);
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      const auto rgb = inferno((x + 0.5) / out.width());
      for (int c = 0; c < 3; ++c) out.set(x, y, c, rgb[std::size_t(c)]);
    }
  return out;
}

map::Map contact_sheet(const std::vector<std::vector<SheetCell>>& rows, int cell,
                       const std::string& title, int text_scale) {
  if (cell < 8)
    throw InputError("pipeline::contact_sheet(): cell size " + std::to_string(cell) +
                     ", expected at least 8 pixels");
  const int gap = 8, line = 7 * text_scale + 4;
  const auto fitted = [&](const map::Map& m) {
    // Fitted into the cell with its aspect kept (a legend is a strip).
    const double f = double(cell) / std::max(m.width(), m.height());
    return std::pair<int, int>{std::max(1, int(m.width() * f)), std::max(1, int(m.height() * f))};
  };
  const auto lines_of = [](const std::string& label) {
    std::vector<std::string> out;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= label.size(); ++i)
      if (i == label.size() || label[i] == '\n') {
        out.push_back(label.substr(start, i - start));
        start = i + 1;
      }
    return out;
  };
  std::size_t columns = 0;
  std::vector<int> label_h(rows.size(), 0), image_h(rows.size(), 0);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    columns = std::max(columns, rows[r].size());
    for (const auto& c : rows[r]) {
      label_h[r] = std::max(label_h[r], int(lines_of(c.label).size()) * line + 2);
      if (c.image && !c.image->empty()) image_h[r] = std::max(image_h[r], fitted(*c.image).second);
    }
  }
  const int title_h = title.empty() ? 0 : line + gap;
  const int width = gap + int(columns) * (cell + gap);
  int height = title_h + gap;
  for (std::size_t r = 0; r < rows.size(); ++r) height += label_h[r] + image_h[r] + gap;
  map::Map out(std::max(width, 1), std::max(height, 1), 3);
  for (std::size_t i = 0; i < out.value_count(); ++i) out.set(i, kBackground * 0.6f);
  if (!title.empty()) glyphs::draw_text(out, gap, gap, title, text_scale);
  int y0 = title_h + gap;
  // Labels longer than the cell are cut, not spilled into the next one.
  const std::size_t fit = std::size_t(std::max(1, (cell + text_scale) / (6 * text_scale)));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      const SheetCell& sc = rows[r][c];
      const int x0 = gap + int(c) * (cell + gap);
      const auto lines = lines_of(sc.label);
      for (std::size_t l = 0; l < lines.size(); ++l)
        glyphs::draw_text(out, x0, y0 + int(l) * line, lines[l].substr(0, fit), text_scale);
      if (!sc.image || sc.image->empty()) continue;
      const auto [w, h] = fitted(*sc.image);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int k = 0; k < 3; ++k)
            out.set(x0 + x, y0 + label_h[r] + y, k, sample_box(*sc.image, x, y, w, h, k));
    }
    y0 += label_h[r] + image_h[r] + gap;
  }
  return out;
}

}  // namespace furrow::pipeline
