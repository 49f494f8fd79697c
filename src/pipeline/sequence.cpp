#include "furrow/pipeline/sequence.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "../json_known_keys.hpp"
#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/input_file.hpp"
#include "furrow/map/input_limits.hpp"

namespace furrow::pipeline {
namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n\"");
  if (a == std::string::npos) return {};
  const auto b = s.find_last_not_of(" \t\r\n\"");
  return s.substr(a, b - a + 1);
}

bool parse_int(const std::string& s, int* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (errno || *end || v < -1000000000L || v > 1000000000L) return false;
  *out = int(v);
  return true;
}

// A decimal number (strtod would take "0x1" and "1p3" too, which no curve exporter writes).
bool parse_float(const std::string& s, float* out) {
  if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (*end || !std::isfinite(v)) return false;
  *out = float(v);
  return true;
}

std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

int index_of(const std::vector<std::string>& names, const std::string& n) {
  const auto it = std::find(names.begin(), names.end(), n);
  return it == names.end() ? -1 : int(it - names.begin());
}

nlohmann::json read_json(const std::string& path, const char* what) {
  const std::string why = map::open_input_file_why(path);
  std::ifstream in(path);
  if (!why.empty() || !in)
    throw InputError(std::string("pipeline::") + what + "(): cannot open '" + path + "'" +
                     (why.empty() ? "" : ": " + why));
  try {
    return furrow::detail::parse_json_keys_once(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("pipeline::") + what + "(): '" + path + "' is not JSON (" +
                     e.what() + ")");
  }
}

// Weights over a dense [frame][...] array: the shared core of smoothing and resampling.
template <class F>
Sequence map_frames(const Sequence& s, std::vector<int> frames, double fps, const F& sample) {
  Sequence out;
  out.names = s.names;
  out.fps = fps;
  out.regions = s.regions;
  out.warnings = s.warnings;
  out.source = s.source;
  out.frames = std::move(frames);
  for (std::size_t i = 0; i < out.frames.size(); ++i) {
    std::vector<float> w(s.names.size());
    std::vector<std::vector<float>> rw(s.regions.size(), std::vector<float>(s.names.size()));
    sample(i, w, rw);
    out.weights.push_back(std::move(w));
    if (!s.regions.empty()) out.region_weights.push_back(std::move(rw));
  }
  return out;
}

// Unknown keys are refused, as in job files (json_known_keys.hpp).
void known_keys(const nlohmann::json& o, const std::string& where, const std::string& at,
                const std::set<std::string>& allowed) {
  if (const auto u = furrow::detail::unknown_key(o, allowed))
    throw InputError(where + ": " + at + "\"" + u->key + "\" is not a known key (" + u->known +
                     ")");
}

}  // namespace

std::vector<int> parse_frame_range(const std::string& text, const std::string& what) {
  const auto bad = [&](const std::string& why) {
    return InputError(what + ": frame range \"" + text + "\" " + why +
                      "; expected e.g. 1-100, 1-100x2 or 1,5,9-12");
  };
  // Counted before any is listed: "1-2000000000" would have taken 8 GB.
  const std::uint64_t limit = map::input_limits().frames;
  std::vector<int> frames;
  std::uint64_t listed = 0;
  std::stringstream in(text);
  std::string part;
  bool any = false;
  if (!trim(text).empty() && trim(text).back() == ',') throw bad("has an empty part");
  while (std::getline(in, part, ',')) {
    part = trim(part);
    any = true;
    if (part.empty()) throw bad("has an empty part");
    int step = 1;
    const auto x = part.find('x');
    std::string span = part;
    if (x != std::string::npos) {
      if (!parse_int(part.substr(x + 1), &step) || step < 1)
        throw bad("has step \"" + part.substr(x + 1) + "\", not a whole number >= 1");
      span = part.substr(0, x);
    }
    const auto dash = span.find('-', 1);  // a leading '-' is a sign
    int first = 0, last = 0;
    if (dash == std::string::npos) {
      span = trim(span);
      if (!parse_int(span, &first)) throw bad("has \"" + span + "\", not a frame number");
      last = first;
    } else if (!parse_int(trim(span.substr(0, dash)), &first) ||
               !parse_int(trim(span.substr(dash + 1)), &last)) {
      throw bad("has \"" + span + "\", not FIRST-LAST");
    }
    if (last < first) throw bad("has " + span + ", which runs backwards");
    listed += std::uint64_t((std::int64_t(last) - first) / step + 1);
    if (listed > limit)
      throw bad("selects more than " + std::to_string(limit) +
                " frames, the input limit (raise it with --limits frames=N)");
    for (std::int64_t f = first; f <= last; f += step) frames.push_back(int(f));
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  if (!any || frames.empty()) throw bad("selects no frame");
  return frames;
}

std::map<std::string, std::map<std::string, float>> Sequence::region_map(std::size_t i) const {
  std::map<std::string, std::map<std::string, float>> out;
  if (i >= region_weights.size()) return out;
  for (std::size_t r = 0; r < regions.size(); ++r)
    for (std::size_t e = 0; e < names.size(); ++e)
      out[regions[r]][names[e]] = region_weights[i][r][e];
  return out;
}

Sequence read_keyframes(const std::string& path, const std::vector<std::string>& names) {
  const auto j = read_json(path, "read_keyframes");
  const std::string where = "pipeline::read_keyframes(): '" + path + "'";
  if (!j.is_object() || !j.contains("keyframes") || !j["keyframes"].is_array())
    throw InputError(where +
                     " has no \"keyframes\" list; expected {\"keyframes\": [{\"frame\": "
                     "1, \"weights\": {...}}, ...]}");
  known_keys(j, where, "", {"comment", "fps", "interpolation", "keyframes"});
  Sequence s;
  s.names = names;
  s.source = "keyframes " + path;
  if (j.contains("fps")) {
    if (!j["fps"].is_number() || !(j["fps"].get<double>() > 0))
      throw InputError(where + ": \"fps\" is " + j["fps"].dump() + ", expected a number > 0");
    s.fps = j["fps"].get<double>();
  }
  bool smooth_steps = false;
  if (j.contains("interpolation")) {
    const auto v = j["interpolation"].is_string() ? j["interpolation"].get<std::string>() : "";
    if (v != "linear" && v != "smooth")
      throw InputError(where + ": \"interpolation\" is " + j["interpolation"].dump() +
                       ", expected \"linear\" or \"smooth\"");
    smooth_steps = v == "smooth";
  }
  struct Key {
    int frame;
    std::vector<float> w;
    std::map<std::string, std::vector<float>> regions;  // given per region
  };
  std::vector<Key> keys;
  std::set<std::string> region_names;
  std::map<std::string, std::string> named_at;  // per region: the keyframe that first names it
  const auto weights_of = [&](const nlohmann::json& o, const std::string& at) {
    std::vector<float> w(names.size(), 0.0f);
    if (!o.is_object()) throw InputError(where + ": " + at + " is not an object of weights");
    for (const auto& [n, v] : o.items()) {
      const int e = index_of(names, n);
      if (e < 0)
        throw InputError(where + ": " + at + " names '" + n +
                         "', which is not an expression of the example set (" + joined(names) +
                         ")");
      if (!v.is_number() || !is_valid_weight(v.get<double>()))
        throw InputError(where + ": " + at + " gives '" + n + "' the weight " + v.dump() + ", " +
                         kWeightExpected);
      w[std::size_t(e)] = v.get<float>();
    }
    return w;
  };
  for (std::size_t k = 0; k < j["keyframes"].size(); ++k) {
    const auto& kj = j["keyframes"][k];
    const std::string at = "keyframe " + std::to_string(k + 1);
    if (!kj.is_object() || !kj.contains("frame") || !kj["frame"].is_number())
      throw InputError(where + ": " + at + " has no \"frame\" number");
    known_keys(kj, where, at + " ", {"comment", "frame", "regions", "weights"});
    const double frame = kj["frame"].get<double>();  // 6 or 6e0: JSON does not tell them apart
    if (frame != std::floor(frame))
      throw InputError(where + ": " + at + " is frame " + kj["frame"].dump() +
                       ", expected a whole frame number");
    if (!(frame >= -1e9 && frame <= 1e9))
      throw InputError(where + ": " + at + " is frame " + kj["frame"].dump() +
                       ", expected a frame number from -1000000000 to 1000000000");
    Key key{int(frame), {}, {}};
    key.w = weights_of(kj.value("weights", nlohmann::json::object()),
                       at + " (frame " + std::to_string(key.frame) + ") \"weights\"");
    if (kj.contains("regions")) {
      if (!kj["regions"].is_object())
        throw InputError(where + ": " + at + " \"regions\" is not an object");
      for (const auto& [r, o] : kj["regions"].items()) {
        // Names not given in a region keep the keyframe's weight there.
        std::vector<float> rw = key.w;
        const auto given = weights_of(o, at + " region '" + r + "'");
        for (const auto& [n, v] : o.items())
          rw[std::size_t(index_of(names, n))] = given[std::size_t(index_of(names, n))];
        key.regions[r] = rw;
        if (region_names.insert(r).second)
          named_at[r] = at + " (frame " + std::to_string(key.frame) + ")";
      }
    }
    if (!keys.empty() && key.frame <= keys.back().frame)
      throw InputError(where + ": " + at + " is frame " + std::to_string(key.frame) +
                       ", expected frames in increasing order (after " +
                       std::to_string(keys.back().frame) + ")");
    keys.push_back(std::move(key));
  }
  if (keys.empty()) throw InputError(where + " has no keyframes; a sequence needs at least one");
  // Every frame between the first keyframe and the last is listed: checked before.
  map::check_limit("pipeline::read_keyframes()", path,
                   "the span from the first keyframe to the last",
                   std::uint64_t(std::int64_t(keys.back().frame) - keys.front().frame + 1),
                   map::input_limits().frames, "frames");
  s.regions.assign(region_names.begin(), region_names.end());
  for (const std::string& r : s.regions) s.region_named_at.push_back(named_at[r]);
  const auto effective = [&](const Key& k, std::size_t r) -> const std::vector<float>& {
    const auto it = k.regions.find(s.regions[r]);
    return it == k.regions.end() ? k.w : it->second;
  };
  std::size_t seg = 0;
  for (int f = keys.front().frame; f <= keys.back().frame; ++f) {
    while (seg + 1 < keys.size() && keys[seg + 1].frame <= f) ++seg;
    const Key& a = keys[seg];
    const Key& b = seg + 1 < keys.size() ? keys[seg + 1] : keys[seg];
    double t = b.frame > a.frame ? double(f - a.frame) / double(b.frame - a.frame) : 0.0;
    if (smooth_steps) t = t * t * (3 - 2 * t);
    const auto lerp = [&](const std::vector<float>& x, const std::vector<float>& y) {
      std::vector<float> out(x.size());
      for (std::size_t e = 0; e < x.size(); ++e) out[e] = float((1 - t) * x[e] + t * y[e]);
      return out;
    };
    s.frames.push_back(f);
    s.weights.push_back(lerp(a.w, b.w));
    if (!s.regions.empty()) {
      std::vector<std::vector<float>> rw;
      for (std::size_t r = 0; r < s.regions.size(); ++r)
        rw.push_back(lerp(effective(a, r), effective(b, r)));
      s.region_weights.push_back(std::move(rw));
    }
  }
  return s;
}

NameMap read_name_map(const std::string& path) {
  const auto j = read_json(path, "read_name_map");
  const std::string where = "pipeline::read_name_map(): '" + path + "'";
  if (!j.is_object())
    throw InputError(where + " is not an object; expected {\"Column\": \"expression\", ...}");
  NameMap map;
  for (const auto& item : j.items()) {
    // Named copies, not a structured binding: the lambda below captures them, which C++17 does
    // not allow for bindings (clang refuses it).
    const std::string column = item.key();
    const nlohmann::json& v = item.value();
    auto& targets = map[column];
    const auto one = [&](const nlohmann::json& t) {
      if (t.is_string()) {
        targets.emplace_back(t.get<std::string>(), 1.0f);
      } else if (t.is_object() && t.contains("expression") && t["expression"].is_string()) {
        known_keys(t, where, "column '" + column + "' ", {"expression", "scale"});
        float scale = 1;
        if (t.contains("scale")) {
          if (!t["scale"].is_number())
            throw InputError(where + ": column '" + column + "' has scale " + t["scale"].dump() +
                             ", expected a number");
          scale = t["scale"].get<float>();
        }
        targets.emplace_back(t["expression"].get<std::string>(), scale);
      } else {
        throw InputError(where + ": column '" + column + "' maps to " + t.dump() +
                         "; expected an expression name, {\"expression\": NAME, \"scale\": S} "
                         "or a list of these");
      }
    };
    if (v.is_array()) {
      for (const auto& t : v) one(t);
    } else {
      one(v);
    }
  }
  return map;
}

Sequence read_weight_curves(const std::string& path, const std::vector<std::string>& names,
                            const CurveOptions& o) {
  const std::string where = "pipeline::read_weight_curves(): '" + path + "'";
  if (!(o.fps > 0)) throw InputError(where + ": fps must be > 0");
  map::require_input_file("pipeline::read_weight_curves()", path);
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(where + " cannot be opened");
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  // UTF-16 (a spreadsheet's "Unicode text") or a binary file: said so, not shown as columns of
  // NUL bytes.
  if (text.rfind("\xFF\xFE", 0) == 0 || text.rfind("\xFE\xFF", 0) == 0 ||
      text.find('\0') != std::string::npos)
    throw InputError(where + " is UTF-16 or binary, not text; expected a CSV in UTF-8 or ASCII");
  // Line ends of every kind: LF, CRLF and the old Mac's lone CR.
  std::string lines;
  lines.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r') {
      lines += '\n';
      if (i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      lines += text[i];
    }
  }
  std::istringstream in(lines);
  const auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(trim(c));
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
  };
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line = line.substr(3);  // BOM
    if (trim(line).empty()) continue;
    header = split(line);
  }
  if (header.empty()) throw InputError(where + " is empty; expected a header of column names");
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c].empty()) header[c] = "(unnamed column " + std::to_string(c + 1) + ")";
  // A column named twice would add its two curves into one expression without a word (columns
  // that a name map sends to one expression add up, by design; one name twice is a mistake).
  std::map<std::string, std::size_t> first_of;
  for (std::size_t c = 0; c < header.size(); ++c)
    if (const auto [it, fresh] = first_of.emplace(header[c], c); !fresh)
      throw InputError(where + ": the header names column '" + header[c] + "' twice (columns " +
                       std::to_string(it->second + 1) + " and " + std::to_string(c + 1) +
                       "); expected each column once");
  // Column -> (expression, scale) pairs.
  std::vector<std::vector<std::pair<int, float>>> drives(header.size());
  std::vector<std::string> unknown;
  std::vector<bool> skipped(header.size(), false);
  bool any = false;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string& col = header[c];
    const std::string lc = lower(col);
    if (lc == "timecode" || lc == "blendshapecount" || lc == "frame" || lc == "time") {
      skipped[c] = true;
      continue;
    }
    if (o.name_map) {
      const auto it = o.name_map->find(col);
      if (it != o.name_map->end()) {
        // A name map may cover more expressions than this example set has (one ARKit map for
        // any subset of ICT's shapes): those columns drive nothing here, and say so below.
        for (const auto& [n, scale] : it->second) {
          const int e = index_of(names, n);
          if (e >= 0) drives[c].emplace_back(e, scale);
        }
      }
    } else {
      for (std::size_t e = 0; e < names.size(); ++e)
        if (lower(names[e]) == lc) drives[c].emplace_back(int(e), 1.0f);
    }
    if (drives[c].empty()) {
      unknown.push_back(col);
      skipped[c] = true;
    } else {
      any = true;
    }
  }
  if (!any)
    throw InputError(where + ": no column maps to an expression of the example set (" +
                     joined(names) + "); columns: " + joined(header) +
                     (o.name_map ? "" : "; give a name map (--name-map)"));
  Sequence s;
  s.names = names;
  s.fps = o.fps;
  s.source = "weight curves " + path;
  if (!unknown.empty())
    s.warnings.push_back("'" + path + "': " + std::to_string(unknown.size()) +
                         " column(s) drive no expression and are ignored: " + joined(unknown));
  int blank_line = 0;  // the first blank line after a row, if any
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) {
      if (!s.frames.empty() && blank_line == 0) blank_line = line_no;
      continue;
    }
    // A row is a frame: a blank line between rows would shift every later row by a frame.
    // Blank lines after the last row are the editors' and change nothing.
    if (blank_line)
      throw InputError(where + " line " + std::to_string(blank_line) +
                       " is blank, between rows; expected a row per frame (remove it, or give "
                       "that frame's weights)");
    const auto cells = split(line);
    if (cells.size() != header.size())
      throw InputError(where + " line " + std::to_string(line_no) + " has " +
                       std::to_string(cells.size()) + " cells, expected " +
                       std::to_string(header.size()) + " (as the header)");
    std::vector<float> w(names.size(), 0.0f);
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (skipped[c]) continue;
      float v = 0;
      if (!parse_float(cells[c], &v) || !std::isfinite(v))
        throw InputError(where + " line " + std::to_string(line_no) + " column '" + header[c] +
                         "' is \"" + cells[c] + "\", expected a (finite) number");
      for (const auto& [e, scale] : drives[c]) w[std::size_t(e)] += scale * v;
    }
    for (std::size_t e = 0; e < w.size(); ++e)
      if (!is_valid_weight(w[e]))
        throw InputError(where + " line " + std::to_string(line_no) + " gives '" + names[e] +
                         "' the weight " + number_text(w[e]) + " (its columns times their " +
                         "name map scales), " + kWeightExpected);
    map::check_limit("pipeline::read_weight_curves()", path, "its rows",
                     std::uint64_t(s.frames.size()) + 1, map::input_limits().frames, "frames");
    s.frames.push_back(o.first_frame + int(s.frames.size()));
    s.weights.push_back(std::move(w));
  }
  if (s.frames.empty())
    throw InputError(where + " has a header but no frames (no rows after line " +
                     std::to_string(line_no) + ")");
  return s;
}

int smoothing_radius(double sigma) {
  return int(std::ceil(3 * sigma));
}

Sequence smooth(const Sequence& s, double sigma) {
  if (!(sigma >= 0 && sigma <= k_max_smooth_frames))
    throw InputError("smoothing sigma " + number_text(sigma) + " frames, expected 0 (none) to " +
                     number_text(k_max_smooth_frames));
  if (!(sigma > 0) || s.size() < 2) return s;
  const int radius = smoothing_radius(sigma);
  std::vector<double> kernel(std::size_t(2 * radius + 1));
  // (d / sigma)^2, not d^2 / sigma^2: a sigma of 1e-300 gives weights 1 and 0, not 0 / 0.
  for (int d = -radius; d <= radius; ++d)
    kernel[std::size_t(d + radius)] = std::exp(-0.5 * (d / sigma) * (d / sigma));
  const int n = int(s.size());
  return map_frames(s, s.frames, s.fps,
                    [&](std::size_t i, std::vector<float>& w, std::vector<std::vector<float>>& rw) {
                      std::vector<double> acc(w.size(), 0.0);
                      std::vector<std::vector<double>> racc(rw.size(),
                                                            std::vector<double>(w.size(), 0.0));
                      double total = 0;
                      for (int d = -radius; d <= radius; ++d) {
                        const int j = std::clamp(int(i) + d, 0, n - 1);  // ends held
                        const double k = kernel[std::size_t(d + radius)];
                        total += k;
                        for (std::size_t e = 0; e < w.size(); ++e) {
                          acc[e] += k * s.weights[std::size_t(j)][e];
                          for (std::size_t r = 0; r < rw.size(); ++r)
                            racc[r][e] += k * s.region_weights[std::size_t(j)][r][e];
                        }
                      }
                      for (std::size_t e = 0; e < w.size(); ++e) {
                        w[e] = float(acc[e] / total);
                        for (std::size_t r = 0; r < rw.size(); ++r)
                          rw[r][e] = float(racc[r][e] / total);
                      }
                    });
}

Sequence resample(const Sequence& s, double fps) {
  if (!(fps > 0))
    throw InputError("pipeline::resample(): fps " + number_text(fps) + ", expected > 0");
  if (s.size() == 0 || std::abs(fps - s.fps) < 1e-9) {
    Sequence out = s;
    out.fps = fps;
    return out;
  }
  // Time of each source frame from its number (a frame range may have left gaps).
  const double t0 = s.frames.front() / s.fps, t1 = s.frames.back() / s.fps;
  const double span = std::floor((t1 - t0) * fps + 1e-6) + 1;
  if (!(span <= double(map::input_limits().frames)))
    throw InputError("pipeline::resample(): " + number_text(s.fps) + " fps to " + number_text(fps) +
                     " gives " + number_text(span) + " frames, more than the input limit of " +
                     std::to_string(map::input_limits().frames) +
                     " (raise it with --limits frames=N)");
  const int count = int(span);
  std::vector<int> frames;
  for (int i = 0; i < count; ++i) frames.push_back(s.frames.front() + i);
  std::size_t seg = 0;
  return map_frames(
      s, frames, fps,
      [&](std::size_t i, std::vector<float>& w, std::vector<std::vector<float>>& rw) {
        const double t = t0 + double(i) / fps;
        while (seg + 1 < s.size() && s.frames[seg + 1] / s.fps <= t) ++seg;
        const std::size_t a = seg, b = std::min(seg + 1, s.size() - 1);
        const double ta = s.frames[a] / s.fps, tb = s.frames[b] / s.fps;
        const double u = tb > ta ? std::clamp((t - ta) / (tb - ta), 0.0, 1.0) : 0.0;
        for (std::size_t e = 0; e < w.size(); ++e) {
          w[e] = float((1 - u) * s.weights[a][e] + u * s.weights[b][e]);
          for (std::size_t r = 0; r < rw.size(); ++r)
            rw[r][e] = float((1 - u) * s.region_weights[a][r][e] + u * s.region_weights[b][r][e]);
        }
      });
}

Sequence select_frames(const Sequence& s, const std::vector<int>& frames) {
  Sequence out = s;
  out.frames.clear();
  out.weights.clear();
  out.region_weights.clear();
  for (int f : frames) {
    const auto it = std::lower_bound(s.frames.begin(), s.frames.end(), f);
    if (it == s.frames.end() || *it != f)
      throw InputError(
          "pipeline::select_frames(): frame " + std::to_string(f) + " is not in the sequence (" +
          s.source + ": frames " +
          (s.frames.empty() ? std::string("none")
           : s.frames.front() == s.frames.back()
               ? std::to_string(s.frames.front())
               : std::to_string(s.frames.front()) + "-" + std::to_string(s.frames.back())) +
          ")");
    const std::size_t i = std::size_t(it - s.frames.begin());
    out.frames.push_back(f);
    out.weights.push_back(s.weights[i]);
    if (!s.region_weights.empty()) out.region_weights.push_back(s.region_weights[i]);
  }
  return out;
}

void write_weights_csv(const std::string& path, const Sequence& s) {
  map::AtomicFile file(path);
  {
    std::ofstream out(file.temp_path());
    out << "frame";
    for (const auto& n : s.names) out << ',' << n;
    for (const auto& r : s.regions)
      for (const auto& n : s.names) out << ',' << r << ':' << n;
    out << '\n';
    char buf[32];
    for (std::size_t i = 0; i < s.size(); ++i) {
      out << s.frames[i];
      for (float w : s.weights[i]) {
        std::snprintf(buf, sizeof buf, ",%.6g", double(w));
        out << buf;
      }
      if (i < s.region_weights.size())
        for (const auto& rw : s.region_weights[i])
          for (float w : rw) {
            std::snprintf(buf, sizeof buf, ",%.6g", double(w));
            out << buf;
          }
      out << '\n';
    }
    out.flush();
    if (!out) throw OutputError("pipeline::write_weights_csv(): cannot write '" + path + "'");
  }
  file.commit();
}

}  // namespace furrow::pipeline
