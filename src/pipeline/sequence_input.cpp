#include "furrow/pipeline/sequence_input.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>

#include "furrow/error.hpp"
#include "furrow/mesh/blend_fit.hpp"
#include "furrow/mesh/mesh_io.hpp"

namespace furrow::pipeline {

int SequenceInput::given() const {
  return int(!keyframes.empty()) + int(!curves.empty()) + int(!capture.empty());
}

std::string frame_path(const std::string& pattern, int frame) {
  std::smatch m;
  static const std::regex hashes("#+"), printf_style("%0?([0-9]*)d"), any("#+|%0?[0-9]*d");
  const auto placeholders = std::distance(std::sregex_iterator(pattern.begin(), pattern.end(), any),
                                          std::sregex_iterator());
  if (placeholders > 1)
    throw InputError("capture \"" + pattern + "\" has " + std::to_string(placeholders) +
                     " frame numbers in it; expected one (#### or %04d), e.g. "
                     "capture/frame.####.obj");
  if (std::regex_search(pattern, m, hashes)) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%0*d", int(m.length(0)), frame);
    return m.prefix().str() + buf + m.suffix().str();
  }
  if (std::regex_search(pattern, m, printf_style)) {
    char buf[32];
    const int width = m[1].length() ? std::stoi(m[1].str()) : 0;
    std::snprintf(buf, sizeof buf, "%0*d", width, frame);
    return m.prefix().str() + buf + m.suffix().str();
  }
  throw InputError("capture \"" + pattern +
                   "\" has no frame number in it; expected e.g. capture/frame.####.obj");
}

std::vector<int> frames_on_disk(const std::string& pattern) {
  const std::filesystem::path p(pattern);
  const std::string name = p.filename().string();
  std::smatch m;
  static const std::regex number("#+|%0?[0-9]*d");
  if (!std::regex_search(name, m, number))
    throw InputError("capture \"" + pattern +
                     "\" has no frame number in its file name; expected e.g. frame.####.obj");
  const std::string prefix = m.prefix().str(), suffix = m.suffix().str();
  const auto dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  frame_path(pattern, 0);  // one frame number in the pattern
  std::vector<int> frames;
  std::string other_width;  // a file that has the pattern's name with another number width
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    if (f.size() <= prefix.size() + suffix.size() || f.rfind(prefix, 0) != 0 ||
        f.compare(f.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string digits = f.substr(prefix.size(), f.size() - prefix.size() - suffix.size());
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    // Only the names frame_path() gives: f.0001.obj is frame 1 of f.####.obj, not of f.%d.obj,
    // which would read f.1.obj.
    const int frame = std::stoi(digits);
    if (std::filesystem::path(frame_path(pattern, frame)).filename().string() != f) {
      if (other_width.empty()) other_width = f;
      continue;
    }
    frames.push_back(frame);
  }
  if (frames.empty() && !other_width.empty())
    throw InputError("capture \"" + pattern + "\": no file has its names, but '" +
                     (dir / other_width).string() +
                     "' has them with another width of frame number; expected the pattern to "
                     "give the files' width (#### or %04d for 0001, %d for 1)");
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

std::vector<int> vertex_regions(const mesh::Correspondence& c, const mesh::FaceTemplate& t) {
  std::vector<int> region(c.input_vertices, -1);
  for (std::size_t ti = 0; ti < c.mesh.triangles.size(); ++ti) {
    const int p = c.triangle_patch[ti];
    if (p < 0) continue;
    const int r = t.region_id(t.patches[std::size_t(p)].region);
    for (auto wv : c.mesh.triangles[ti]) {
      const auto v = c.input_vertex[wv];
      if (v >= 0 && region[std::size_t(v)] < 0) region[std::size_t(v)] = r;
    }
  }
  return region;
}

void check_sequence_regions(const Sequence& s, const mesh::FaceTemplate& t) {
  for (std::size_t i = 0; i < s.regions.size(); ++i)
    if (t.regions_named(s.regions[i]).empty())
      throw InputError(s.source + ": " +
                       (i < s.region_named_at.size() && !s.region_named_at[i].empty()
                            ? s.region_named_at[i]
                            : std::string("a keyframe")) +
                       " names region '" + s.regions[i] + "', which is not a region of template '" +
                       t.name + "'; its regions: " + mesh::region_list(t));
}

LoadedSequence load_sequence(const SequenceInput& input, const TransferSetup& setup, const Log& log,
                             const Progress& progress, const Cancelled& cancelled) {
  const std::string &keyframes = input.keyframes, &curves = input.curves,
                    &name_map = input.name_map, &capture = input.capture, &frames = input.frames;
  const double curve_fps = input.curve_fps, smooth = input.smooth, fps = input.fps;
  if (input.given() != 1)
    throw InternalError("pipeline::load_sequence(): " + std::to_string(input.given()) +
                        " sources given, expected exactly one");
  if (!name_map.empty() && curves.empty())
    throw InputError("pipeline::load_sequence(): a name map goes with weight curves");
  if (smooth < 0 || fps < 0)
    throw InputError("pipeline::load_sequence(): smoothing and fps must be >= 0");
  // The frames asked for (none: all), read once for the capture's fit and the cut at the end.
  const std::vector<int> asked_frames =
      frames.empty() ? std::vector<int>{} : parse_frame_range(frames, "frames");
  LoadedSequence l;
  auto& s = l.sequence;
  if (!keyframes.empty()) {
    s = read_keyframes(keyframes, setup.names);
    // A setup of names only (pipeline::take_frames, counting a batch's frames) has no template.
    if (setup.face_template) check_sequence_regions(s, *setup.face_template);
  } else if (!curves.empty()) {
    NameMap map;
    CurveOptions co;
    co.fps = curve_fps;
    if (!name_map.empty()) {
      map = read_name_map(name_map);
      co.name_map = &map;
    }
    s = read_weight_curves(curves, setup.names, co);
  } else {
    if (fps > 0)
      throw InputError(
          "pipeline::load_sequence(): fps resamples weights, and a capture's meshes cannot be "
          "resampled; give the capture at the frame rate wanted");
    const std::vector<int> asked = frames.empty() ? frames_on_disk(capture) : asked_frames;
    if (asked.empty())
      throw InputError("pipeline::load_sequence(): no capture frames match \"" + capture + "\"");
    // Smoothing reads each frame's neighbours in the take (the frames on disk): those within
    // its reach are fitted too, and the frames asked for cut after it, as a sequence of weights
    // is cut after its smoothing. A frame's weights then do not depend on the frames made with
    // it (a chunk, a --frames range).
    std::vector<int> wanted = asked;
    if (smooth > 0 && !frames.empty()) {
      const std::vector<int> on_disk = frames_on_disk(capture);
      const int radius = smoothing_radius(smooth);
      std::set<int> reach(asked.begin(), asked.end());  // one not on disk: named below
      for (int f : asked) {
        const auto it = std::lower_bound(on_disk.begin(), on_disk.end(), f);
        if (it == on_disk.end() || *it != f) continue;
        const long at = long(it - on_disk.begin()), n = long(on_disk.size());
        for (long j = std::max(0L, at - radius); j <= std::min(n - 1, at + radius); ++j)
          reach.insert(on_disk[std::size_t(j)]);
      }
      wanted.assign(reach.begin(), reach.end());
    }
    const mesh::FaceTemplate& t = *setup.face_template;
    const auto groups = vertex_regions(setup.target_atlas, t);
    s.names = setup.names;
    s.regions = t.regions();
    s.source = "capture " + capture;
    if (progress) progress(0, wanted.size(), "");
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      if (cancelled && cancelled())
        throw Error(ExitCode::cancelled, "cancelled after fitting " + std::to_string(i) + " of " +
                                             std::to_string(wanted.size()) + " capture frames");
      const std::string path = frame_path(capture, wanted[i]);
      if (!std::filesystem::exists(path))
        throw InputError("pipeline::load_sequence(): capture frame " + std::to_string(wanted[i]) +
                         ": '" + path + "' does not exist");
      const mesh::Mesh frame = mesh::read_mesh(path);
      const auto fit = mesh::fit_blend(setup.target.positions, setup.shapes, frame.positions,
                                       groups, int(s.regions.size()), "'" + path + "'");
      s.frames.push_back(wanted[i]);
      std::vector<float> w(fit.weights.begin(), fit.weights.end());
      s.weights.push_back(std::move(w));
      std::vector<std::vector<float>> rw;
      for (const auto& g : fit.group_weights) rw.emplace_back(g.begin(), g.end());
      s.region_weights.push_back(std::move(rw));
      CaptureFrame cf;
      cf.head = fit.head;
      const auto& R = fit.head.rotation;
      for (const auto& p : frame.positions) {  // the head's motion undone: R^T (p - t)
        const mesh::Vec3 d{p[0] - fit.head.translation[0], p[1] - fit.head.translation[1],
                           p[2] - fit.head.translation[2]};
        cf.unposed.push_back({R[0] * d[0] + R[3] * d[1] + R[6] * d[2],
                              R[1] * d[0] + R[4] * d[1] + R[7] * d[2],
                              R[2] * d[0] + R[5] * d[1] + R[8] * d[2]});
      }
      l.capture[wanted[i]] = std::move(cf);
      l.capture_rms.push_back(fit.rms);
      if (progress) progress(i + 1, wanted.size(), "capture frame " + std::to_string(wanted[i]));
    }
    double rms = 0;
    for (double r : l.capture_rms) rms = std::max(rms, r);
    if (log) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "fitted %zu capture frame(s); largest residual %.4g mesh units", wanted.size(),
                    rms);
      log(buf);
    }
  }
  if (smooth > 0) s = pipeline::smooth(s, smooth);
  if (fps > 0) s = resample(s, fps);
  if (!frames.empty()) {
    if (capture.empty() || s.frames != asked_frames) s = select_frames(s, asked_frames);
    // A capture's frames fitted for the smoothing's reach alone are not made.
    for (auto it = l.capture.begin(); it != l.capture.end();)
      it = std::binary_search(asked_frames.begin(), asked_frames.end(), it->first)
               ? std::next(it)
               : l.capture.erase(it);
  }
  if (s.size() == 0) throw InputError("pipeline::load_sequence(): the sequence has no frames");
  return l;
}

}  // namespace furrow::pipeline
