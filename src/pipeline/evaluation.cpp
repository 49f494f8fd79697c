#include "furrow/pipeline/evaluation.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"

namespace furrow::pipeline {

EvaluationMasks evaluation_masks(const map::Map& support_own, const map::Map& wrinkles,
                                 const map::Map& leak) {
  const int w = support_own.width(), h = support_own.height();
  if (support_own.channels() < 4 || wrinkles.width() != w || wrinkles.height() != h ||
      (!leak.empty() && (leak.width() != w || leak.height() != h)))
    throw InternalError("pipeline::evaluation_masks(): the support and the regions disagree");
  EvaluationMasks m{map::Map(w, h, 1), map::Map(w, h, 1), map::Map(w, h, 1)};
  for (std::size_t k = 0; k < m.face.texel_count(); ++k) {
    const bool on = support_own.get(k * 4 + 3) > 0.999f;
    m.face.set(k, on ? 1.0f : 0.0f);
    m.wrinkles.set(k, on && wrinkles.get(k) > 0.5f ? 1.0f : 0.0f);
    m.leak.set(k, on && !leak.empty() && leak.get(k) > 0.5f ? 1.0f : 0.0f);
  }
  return m;
}

EvaluationRow measure(const std::string& expression, const std::string& method,
                      const map::Map& output, const map::Map& truth, const map::Map& area,
                      const EvaluationMasks& masks) {
  EvaluationRow r;
  r.expression = expression;
  r.method = method;
  r.face = angle_error(output, truth, area, &masks.face);
  r.wrinkles = angle_error(output, truth, area, &masks.wrinkles);
  r.leak = angle_error(output, truth, area, &masks.leak);
  return r;
}

void write_results_jsonl(const std::string& path, const std::vector<EvaluationRow>& rows) {
  map::AtomicFile file(path);
  {
    std::ofstream out(file.temp_path());
    for (const auto& r : rows) {
      nlohmann::ordered_json j;
      if (!r.examples.empty()) j["examples"] = r.examples;
      j["expression"] = r.expression;
      j["method"] = r.method;
      j["face_mean"] = r.face.mean;
      j["face_p95"] = r.face.p95;
      j["wrinkles_mean"] = r.wrinkles.mean;
      j["wrinkles_p95"] = r.wrinkles.p95;
      j["leak_mean"] = r.leak.mean;
      out << j.dump() << "\n";
    }
    if (!out) throw OutputError("pipeline::write_results_jsonl(): cannot write '" + path + "'");
  }
  file.commit();
}

namespace {
bool name_sets(const std::vector<EvaluationRow>& rows) {
  for (const auto& r : rows)
    if (!r.examples.empty()) return true;
  return false;
}
}  // namespace

std::string results_markdown(const std::vector<EvaluationRow>& rows, bool leak) {
  const bool sets = name_sets(rows);
  std::string s = sets ? "| examples " : "";
  s += "| expression | method | face mean | face 95th | wrinkles mean | wrinkles 95th |";
  s += leak ? " leak mean |\n" : "\n";
  s += std::string(sets ? "| --- " : "") + "| --- | --- | --- | --- | --- | --- |" +
       (leak ? " --- |\n" : "\n");
  char buf[256];
  for (const auto& r : rows) {
    if (sets) s += "| " + r.examples + " ";
    std::snprintf(buf, sizeof buf, "| %s | %s | %.2f | %.2f | %.2f | %.2f |", r.expression.c_str(),
                  r.method.c_str(), r.face.mean, r.face.p95, r.wrinkles.mean, r.wrinkles.p95);
    s += buf;
    if (leak) {
      std::snprintf(buf, sizeof buf, " %.2f |", r.leak.mean);
      s += buf;
    }
    s += "\n";
  }
  return s;
}

std::string results_text(const std::vector<EvaluationRow>& rows, bool leak) {
  char buf[256];
  const bool sets = name_sets(rows);
  std::snprintf(buf, sizeof buf, "%s%-10s %-18s %10s %10s %10s %10s%s\n", sets ? "examples " : "",
                "expression", "method", "face", "face95", "wrinkles", "wrinkle95",
                leak ? "       leak" : "");
  std::string s = buf;
  for (const auto& r : rows) {
    if (sets) {
      std::snprintf(buf, sizeof buf, "%-8s ", r.examples.c_str());
      s += buf;
    }
    std::snprintf(buf, sizeof buf, "%-10s %-18s %10.2f %10.2f %10.2f %10.2f", r.expression.c_str(),
                  r.method.c_str(), r.face.mean, r.face.p95, r.wrinkles.mean, r.wrinkles.p95);
    s += buf;
    if (leak) {
      std::snprintf(buf, sizeof buf, " %10.2f", r.leak.mean);
      s += buf;
    }
    s += "\n";
  }
  return s;
}

}  // namespace furrow::pipeline
