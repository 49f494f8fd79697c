#include "furrow/pipeline/trace_picture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>

#include "glyphs_5x7.hpp"

namespace furrow::pipeline {

namespace {

constexpr int k_label_width = 150;  // the track names' column
constexpr int k_row = 14, k_axis = 22, k_margin = 8;
constexpr float k_background = 0.08f;

// Host stages first, then the host's threads and workers, then the devices' queues.
int track_rank(const std::string& track) {
  if (track == "host main") return 0;
  if (track.rfind("host thread", 0) == 0) return 1;
  if (track.rfind("host worker", 0) == 0) return 2;
  return 3;
}

std::array<float, 3> colour(const graph::TraceEvent& e, int depth) {
  if (e.status == "failed") return {0.85f, 0.2f, 0.2f};
  const std::string& t = e.track;
  if (t.find("compute") != std::string::npos) return {0.9f, 0.55f, 0.2f};
  if (t.find("upload") != std::string::npos || t.find("download") != std::string::npos)
    return {0.3f, 0.6f, 0.9f};
  if (t.rfind("host worker", 0) == 0) return {0.35f, 0.7f, 0.4f};
  // Host spans: lighter as they nest deeper.
  const float f = std::min(1.0f, 0.12f * float(depth));
  return {0.45f + f * 0.3f, 0.45f + f * 0.3f, 0.7f + f * 0.2f};
}

void fill(map::Map& out, int x0, int y0, int x1, int y1, const std::array<float, 3>& c) {
  for (int y = std::max(0, y0); y < std::min(out.height(), y1); ++y)
    for (int x = std::max(0, x0); x < std::min(out.width(), x1); ++x)
      for (int k = 0; k < 3; ++k) out.set(x, y, k, c[std::size_t(k)]);
}

}  // namespace

map::Map trace_picture(const std::vector<graph::TraceEvent>& events, int width) {
  width = std::max(width, 400);
  // Tracks in rank, then first-use order; per event its nesting depth on its track.
  std::vector<std::string> tracks;
  for (const auto& e : events)
    if (std::find(tracks.begin(), tracks.end(), e.track) == tracks.end()) tracks.push_back(e.track);
  std::stable_sort(tracks.begin(), tracks.end(), [](const std::string& a, const std::string& b) {
    return track_rank(a) < track_rank(b);
  });
  // Per track, by start (the longer first where two start together): an event's depth is the
  // number of earlier ones still open when it starts.
  std::vector<int> depth(events.size(), 0);
  std::map<std::string, int> levels;
  std::vector<std::size_t> by_start(events.size());
  for (std::size_t i = 0; i < by_start.size(); ++i) by_start[i] = i;
  std::stable_sort(by_start.begin(), by_start.end(), [&](std::size_t a, std::size_t b) {
    if (events[a].start_us != events[b].start_us) return events[a].start_us < events[b].start_us;
    return events[a].end_us > events[b].end_us;
  });
  std::map<std::string, std::vector<double>> open;  // per track: the open events' ends
  for (std::size_t i : by_start) {
    auto& ends = open[events[i].track];
    while (!ends.empty() && ends.back() <= events[i].start_us) ends.pop_back();
    depth[i] = int(ends.size());
    ends.push_back(events[i].end_us);
    levels[events[i].track] = std::max(levels[events[i].track], depth[i] + 1);
  }
  std::map<std::string, int> top;  // each track's first row's y
  int height = k_axis;
  for (const auto& t : tracks) top[t] = height, height += levels[t] * k_row + 4;
  height = std::max(height + k_margin, k_axis + k_row + k_margin);
  map::Map out(width, height, 3);
  for (std::size_t i = 0; i < out.value_count(); ++i) out.set(i, k_background);
  if (events.empty()) {
    glyphs::draw_text(out, k_margin, k_axis, "NO EVENTS IN THE TRACE", 1);
    return out;
  }
  double t0 = events[0].start_us, t1 = events[0].end_us;
  for (const auto& e : events) t0 = std::min(t0, e.start_us), t1 = std::max(t1, e.end_us);
  const double span = std::max(t1 - t0, 1.0);
  const int x_left = k_label_width, x_right = width - k_margin;
  const auto x_of = [&](double us) {
    return x_left + int(std::lround((us - t0) / span * double(x_right - x_left)));
  };
  // Ticks at 1, 2 or 5 times a power of ten seconds, at most ten of them.
  const double seconds = span / 1e6;
  double step = std::pow(10.0, std::floor(std::log10(seconds)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (seconds / (step * m) <= 10) {
      step *= m;
      break;
    }
  for (double s = 0; s <= seconds + 1e-9; s += step) {
    const int x = x_of(t0 + s * 1e6);
    fill(out, x, k_axis - 6, x + 1, height - k_margin, {0.2f, 0.2f, 0.2f});
    char label[32];
    std::snprintf(label, sizeof label, step < 1 ? "%.1f S" : "%.0f S", s);
    glyphs::draw_text(out, x + 2, 4, label, 1, 0.7f);
  }
  for (const auto& t : tracks) {
    glyphs::draw_text(out, k_margin, top[t] + 3, t.substr(0, (k_label_width - 12) / 6), 1, 0.8f);
    fill(out, x_left, top[t] + levels[t] * k_row + 1, x_right, top[t] + levels[t] * k_row + 2,
         {0.16f, 0.16f, 0.16f});
  }
  // Outer spans first, so that the ones nested in them draw over them.
  std::vector<std::size_t> order(events.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return depth[a] < depth[b]; });
  for (std::size_t i : order) {
    const auto& e = events[i];
    const int y0 = top[e.track] + depth[i] * k_row, x0 = x_of(e.start_us);
    const int x1 = std::max(x0 + 1, x_of(e.end_us));
    fill(out, x0, y0 + 1, x1, y0 + k_row - 1, colour(e, depth[i]));
    if (x1 - x0 > 3)
      fill(out, x0, y0 + 1, x0 + 1, y0 + k_row - 1,
           {k_background, k_background, k_background});  // bars side by side stay apart
    const std::size_t fits = std::size_t(std::max(0, (x1 - x0 - 4) / 6));
    if (fits >= 3) glyphs::draw_text(out, x0 + 2, y0 + 3, e.name.substr(0, fits), 1, 0.05f);
  }
  return out;
}

}  // namespace furrow::pipeline
