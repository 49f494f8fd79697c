#include "sequence_source.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <regex>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/mesh/blend_fit.hpp"
#include "furrow/mesh/mesh_io.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

void SequenceSource::add_options(po::options_description& o) {
  o.add_options()                                                                        //
      ("keyframes", po::value(&keyframes), "a keyframe file (JSON; docs/sequences.md)")  //
      ("curves", po::value(&curves),
       "weight curves (CSV with a header of names, e.g. a Live Link Face export)")  //
      ("name-map", po::value(&name_map),
       "with --curves: column name -> expression(s) (JSON; docs/sequences.md)")  //
      ("curve-fps", po::value(&curve_fps)->default_value(curve_fps, shown(curve_fps)),
       "with --curves: the curves' frame rate")  //
      ("capture", po::value(&capture),
       "a coarse capture of the target, one mesh per frame: PATTERN with #### or %04d for the "
       "frame number; weights are fitted per frame and region")  //
      ("frames", po::value(&frames),
       "the frames to make: 1-100, 1-100x2, 1,5,9-12 (default: all)")  //
      ("smooth", po::value(&smooth)->default_value(smooth, shown(smooth)),
       "temporal smoothing of the weights: Gaussian sigma in frames (0: none)")  //
      ("fps", po::value(&fps)->default_value(fps, shown(fps)),
       "resample the weights to this frame rate (0: keep the source's)");
}

std::string frame_path(const std::string& pattern, int frame) {
  std::smatch m;
  static const std::regex hashes("#+"), printf_style("%0?([0-9]*)d");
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
  throw UsageError("--capture \"" + pattern +
                   "\" has no frame number in it; expected e.g. capture/frame.####.obj");
}

std::vector<int> frames_on_disk(const std::string& pattern) {
  const std::filesystem::path p(pattern);
  const std::string name = p.filename().string();
  std::smatch m;
  static const std::regex number("#+|%0?[0-9]*d");
  if (!std::regex_search(name, m, number))
    throw UsageError("--capture \"" + pattern +
                     "\" has no frame number in its file name; expected e.g. frame.####.obj");
  const std::string prefix = m.prefix().str(), suffix = m.suffix().str();
  const auto dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  std::vector<int> frames;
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
    frames.push_back(std::stoi(digits));
  }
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

namespace {

// A frame range given on the command line: a bad one is a usage error (exit 2).
std::vector<int> parse_frames(const std::string& text, const std::string& command) {
  try {
    return pipeline::parse_frame_range(text, command + " --frames");
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
}

}  // namespace

SequenceSource::Loaded SequenceSource::load(const pipeline::TransferSetup& setup,
                                            const std::string& command) const {
  const int given = int(!keyframes.empty()) + int(!curves.empty()) + int(!capture.empty());
  if (given != 1)
    throw UsageError(command + ": give exactly one of --keyframes, --curves and --capture");
  if (!name_map.empty() && curves.empty())
    throw UsageError(command + ": --name-map goes with --curves");
  if (smooth < 0 || fps < 0) throw UsageError(command + ": --smooth and --fps must be >= 0");
  Loaded l;
  auto& s = l.sequence;
  if (!keyframes.empty()) {
    s = pipeline::read_keyframes(keyframes, setup.names);
  } else if (!curves.empty()) {
    pipeline::NameMap map;
    pipeline::CurveOptions co;
    co.fps = curve_fps;
    if (!name_map.empty()) {
      map = pipeline::read_name_map(name_map);
      co.name_map = &map;
    }
    s = pipeline::read_weight_curves(curves, setup.names, co);
  } else {
    if (fps > 0)
      throw UsageError(command +
                       ": --fps resamples weights, and a capture's meshes cannot be resampled; "
                       "give the capture at the frame rate wanted");
    const std::vector<int> wanted =
        frames.empty() ? frames_on_disk(capture) : parse_frames(frames, command);
    if (wanted.empty()) throw InputError(command + ": no capture frames match \"" + capture + "\"");
    const mesh::FaceTemplate& t = *setup.face_template;
    const auto groups = vertex_regions(setup.target_atlas, t);
    s.names = setup.names;
    s.regions = t.regions();
    s.source = "capture " + capture;
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      const std::string path = frame_path(capture, wanted[i]);
      if (!std::filesystem::exists(path))
        throw InputError(command + ": capture frame " + std::to_string(wanted[i]) + ": '" + path +
                         "' does not exist");
      const mesh::Mesh frame = mesh::read_mesh(path);
      const auto fit = mesh::fit_blend(setup.target.positions, setup.shapes, frame.positions,
                                       groups, int(s.regions.size()), "'" + path + "'");
      s.frames.push_back(wanted[i]);
      std::vector<float> w(fit.weights.begin(), fit.weights.end());
      s.weights.push_back(std::move(w));
      std::vector<std::vector<float>> rw;
      for (const auto& g : fit.group_weights) rw.emplace_back(g.begin(), g.end());
      s.region_weights.push_back(std::move(rw));
      pipeline::CaptureFrame cf;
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
      if (isatty(fileno(stdout))) {
        std::fprintf(stderr, "\r%s: fitted capture frame %zu/%zu", command.c_str(), i + 1,
                     wanted.size());
        std::fflush(stderr);
      }
    }
    double rms = 0;
    for (double r : l.capture_rms) rms = std::max(rms, r);
    std::fprintf(stderr, "%s%s: fitted %zu capture frame(s); largest residual %.4g mesh units\n",
                 isatty(fileno(stdout)) ? "\n" : "", command.c_str(), wanted.size(), rms);
  }
  if (smooth > 0) s = pipeline::smooth(s, smooth);
  if (fps > 0) s = pipeline::resample(s, fps);
  if (!frames.empty() && capture.empty())
    s = pipeline::select_frames(s, parse_frames(frames, command));
  if (s.size() == 0) throw InputError(command + ": the sequence has no frames");
  return l;
}

}  // namespace furrow::tools
