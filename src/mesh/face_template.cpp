#include "furrow/mesh/face_template.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>

#include "../json_known_keys.hpp"
#include "../json_whole_number.hpp"
#include "furrow/error.hpp"
#include "furrow/map/input_file.hpp"

namespace furrow::mesh {

namespace detail {
extern const char* const g_face68_json;
}

namespace {

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

std::string patch_name(const FaceTemplate& t, std::size_t p) {
  std::string s = "patch " + std::to_string(p) + " (";
  for (std::size_t k = 0; k < t.patches[p].vertices.size(); ++k)
    s += (k ? " " : "") + t.vertices[std::size_t(t.patches[p].vertices[k])].name;
  return s + ")";
}

}  // namespace

int FaceTemplate::vertex_index(const std::string& n) const {
  for (std::size_t i = 0; i < vertices.size(); ++i)
    if (vertices[i].name == n) return int(i);
  return -1;
}

std::vector<std::string> FaceTemplate::regions() const {
  std::vector<std::string> out;
  for (const auto& p : patches)
    if (std::find(out.begin(), out.end(), p.region) == out.end()) out.push_back(p.region);
  return out;
}

int FaceTemplate::region_id(const std::string& label) const {
  const auto r = regions();
  const auto it = std::find(r.begin(), r.end(), label);
  return it == r.end() ? -1 : int(it - r.begin());
}

std::string region_without_side(const std::string& label) {
  const std::size_t n = label.size();
  if (n > 2 && label[n - 2] == '_' && (label[n - 1] == 'l' || label[n - 1] == 'r'))
    return label.substr(0, n - 2);
  return label;
}

std::string region_list(const FaceTemplate& t) {
  std::string out;
  bool sided = false;
  for (const auto& r : t.regions()) {
    out += (out.empty() ? "" : ", ") + r;
    sided = sided || region_without_side(r) != r;
  }
  return sided ? out + " (a name without _l or _r names both sides)" : out;
}

std::vector<int> FaceTemplate::regions_named(const std::string& label) const {
  const auto r = regions();
  std::vector<int> out;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r[i] == label) return {int(i)};
  for (const char* side : {"_l", "_r"}) {
    const auto it = std::find(r.begin(), r.end(), label + side);
    if (it != r.end()) out.push_back(int(it - r.begin()));
  }
  return out;
}

std::vector<std::array<int, 2>> FaceTemplate::edges() const {
  std::vector<std::array<int, 2>> out;
  std::set<std::array<int, 2>> seen;
  for (const auto& p : patches)
    for (std::size_t k = 0; k < p.vertices.size(); ++k) {
      int a = p.vertices[k], b = p.vertices[(k + 1) % p.vertices.size()];
      const std::array<int, 2> e{std::min(a, b), std::max(a, b)};
      if (seen.insert(e).second) out.push_back(e);
    }
  return out;
}

std::vector<std::array<int, 2>> FaceTemplate::edge_patches() const {
  const auto es = edges();
  std::map<std::array<int, 2>, std::size_t> index;
  for (std::size_t i = 0; i < es.size(); ++i) index[es[i]] = i;
  std::vector<std::array<int, 2>> out(es.size(), {-1, -1});
  for (std::size_t p = 0; p < patches.size(); ++p) {
    const auto& v = patches[p].vertices;
    for (std::size_t k = 0; k < v.size(); ++k) {
      const int a = v[k], b = v[(k + 1) % v.size()];
      // Walking a < b, a counter-clockwise patch lies on the left.
      auto& slot = out[index[{std::min(a, b), std::max(a, b)}]];
      (a < b ? slot[0] : slot[1]) = int(p);
    }
  }
  return out;
}

void validate(const FaceTemplate& t, const std::string& what) {
  const auto fail = [&](const std::string& why) {
    return InputError("mesh::validate(): template " + what + ": " + why);
  };
  if (t.vertices.empty() || t.patches.empty()) throw fail("has no vertices or no patches");
  std::set<std::string> names;
  std::set<int> ibug;
  for (const auto& v : t.vertices) {
    if (v.name.empty()) throw fail("a vertex has no name");
    if (!names.insert(v.name).second) throw fail("vertex name '" + v.name + "' is used twice");
    if (v.ibug68 >= 68)
      throw fail("vertex '" + v.name + "' has ibug68 " + std::to_string(v.ibug68) +
                 ", expected 0..67");
    if (v.ibug68 >= 0 && !ibug.insert(v.ibug68).second)
      throw fail("ibug68 point " + std::to_string(v.ibug68) + " is given to two vertices");
    if (!(v.uv[0] >= 0 && v.uv[0] <= 1 && v.uv[1] >= 0 && v.uv[1] <= 1))
      throw fail("vertex '" + v.name + "' has atlas uv outside [0,1]^2");
  }
  for (const auto& v : t.vertices) {
    if (!v.is_derived()) continue;
    double sum = 0;
    for (const auto& [n, w] : v.derived) {
      const int i = t.vertex_index(n);
      if (i < 0) throw fail("derived vertex '" + v.name + "' uses unknown vertex '" + n + "'");
      if (t.vertices[std::size_t(i)].is_derived())
        throw fail("derived vertex '" + v.name + "' uses derived vertex '" + n +
                   "', expected placed vertices only");
      sum += w;
    }
    if (std::abs(sum - 1) > 1e-6)
      throw fail("derived vertex '" + v.name + "' has weights summing to " + std::to_string(sum) +
                 ", expected 1");
  }
  std::set<std::array<int, 2>> directed;
  for (std::size_t p = 0; p < t.patches.size(); ++p) {
    const auto& v = t.patches[p].vertices;
    if (v.size() != 3 && v.size() != 4)
      throw fail(patch_name(t, p) + " has " + std::to_string(v.size()) +
                 " vertices, expected 3 or 4");
    for (int i : v)
      if (i < 0 || std::size_t(i) >= t.vertices.size())
        throw fail("patch " + std::to_string(p) + " uses a vertex that does not exist");
    if (std::set<int>(v.begin(), v.end()).size() != v.size())
      throw fail(patch_name(t, p) + " repeats a vertex");
    if (t.patches[p].region.empty()) throw fail(patch_name(t, p) + " has no region label");
    for (std::size_t k = 0; k < v.size(); ++k) {
      const Vec2& a = t.vertices[std::size_t(v[k])].uv;
      const Vec2& b = t.vertices[std::size_t(v[(k + 1) % v.size()])].uv;
      const Vec2& c = t.vertices[std::size_t(v[(k + 2) % v.size()])].uv;
      if (cross2(a, b, c) <= 0)
        throw fail(patch_name(t, p) +
                   " is not a convex counter-clockwise polygon in the atlas (corner at " +
                   t.vertices[std::size_t(v[(k + 1) % v.size()])].name + ")");
      if (!directed.insert({v[k], v[(k + 1) % v.size()]}).second)
        throw fail("edge " + t.vertices[std::size_t(v[k])].name + "-" +
                   t.vertices[std::size_t(v[(k + 1) % v.size()])].name +
                   " is used twice in one direction (overlapping or flipped patches)");
    }
  }
  // One connected chart: patches connected through shared edges.
  const auto ep = t.edge_patches();
  std::vector<int> parent(t.patches.size());
  std::iota(parent.begin(), parent.end(), 0);
  const std::function<int(int)> find = [&](int x) {
    return parent[std::size_t(x)] == x ? x : parent[std::size_t(x)] = find(parent[std::size_t(x)]);
  };
  for (const auto& e : ep)
    if (e[0] >= 0 && e[1] >= 0) parent[std::size_t(find(e[0]))] = find(e[1]);
  for (std::size_t p = 0; p < t.patches.size(); ++p)
    if (find(int(p)) != find(0))
      throw fail(patch_name(t, p) + " is not connected to the rest of the chart");
}

FaceTemplate parse_face_template(const std::string& text, const std::string& what) {
  nlohmann::json j;
  try {
    j = furrow::detail::parse_json_keys_once(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("mesh::parse_face_template(): " + what + " is not valid JSON: " + e.what());
  }
  FaceTemplate t;
  try {
    if (j.value("format", "") != "furrow-face-template")
      throw InputError("mesh::parse_face_template(): " + what + " has format '" +
                       j.value("format", "") + "', expected \"furrow-face-template\"");
    if (furrow::detail::whole_number_or<int>(j, "version", 0) != 1)
      throw InputError("mesh::parse_face_template(): " + what + " has version " +
                       j.value("version", nlohmann::json()).dump() + ", expected 1");
    t.name = j.value("name", "");
    t.description = j.value("description", "");
    for (const auto& jv : j.at("vertices")) {
      TemplateVertex v;
      v.name = jv.at("name").get<std::string>();
      v.uv = {jv.at("uv").at(0).get<double>(), jv.at("uv").at(1).get<double>()};
      v.ibug68 = furrow::detail::whole_number_or<int>(jv, "ibug68", -1);
      if (jv.contains("derived"))
        for (const auto& [k, w] : jv.at("derived").items()) v.derived[k] = w.get<double>();
      t.vertices.push_back(v);
    }
    for (const auto& jp : j.at("patches")) {
      TemplatePatch p;
      for (const auto& n : jp.at("vertices")) {
        const int i = t.vertex_index(n.get<std::string>());
        if (i < 0)
          throw InputError("mesh::parse_face_template(): " + what + ": a patch names vertex '" +
                           n.get<std::string>() + "', which the template does not define");
        p.vertices.push_back(i);
      }
      p.region = jp.at("region").get<std::string>();
      p.masked = jp.value("masked", false);
      t.patches.push_back(p);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError("mesh::parse_face_template(): " + what +
                     " does not follow the template format: " + e.what());
  }
  validate(t, what);
  return t;
}

FaceTemplate read_face_template(const std::string& path) {
  map::require_input_file("mesh::read_face_template()", path);
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_face_template(ss.str(), "'" + path + "'");
}

std::string face_template_to_json(const FaceTemplate& t) {
  nlohmann::ordered_json j;
  j["format"] = "furrow-face-template";
  j["version"] = 1;
  j["name"] = t.name;
  j["description"] = t.description;
  j["vertices"] = nlohmann::ordered_json::array();
  for (const auto& v : t.vertices) {
    nlohmann::ordered_json jv;
    jv["name"] = v.name;
    if (v.ibug68 >= 0) jv["ibug68"] = v.ibug68;
    jv["uv"] = {std::round(v.uv[0] * 1e6) / 1e6, std::round(v.uv[1] * 1e6) / 1e6};
    if (v.is_derived()) {
      nlohmann::ordered_json d;
      for (const auto& [n, w] : v.derived) d[n] = w;
      jv["derived"] = d;
    }
    j["vertices"].push_back(jv);
  }
  j["patches"] = nlohmann::ordered_json::array();
  for (const auto& p : t.patches) {
    nlohmann::ordered_json jp;
    jp["vertices"] = nlohmann::ordered_json::array();
    for (int i : p.vertices) jp["vertices"].push_back(t.vertices[std::size_t(i)].name);
    jp["region"] = p.region;
    jp["masked"] = p.masked;
    j["patches"].push_back(jp);
  }
  return j.dump(1) + "\n";
}

const std::string& default_face_template_json() {
  static const std::string text = detail::g_face68_json;
  return text;
}

const FaceTemplate& default_face_template() {
  static const FaceTemplate t =
      parse_face_template(default_face_template_json(), "face68 (built in)");
  return t;
}

PatchLocator::PatchLocator(const FaceTemplate& t) : m_template(&t) {}

PatchPoint PatchLocator::locate(const Vec2& uv) const {
  // Few patches (about a hundred): a linear scan is quicker than any index at this size.
  const FaceTemplate& t = *m_template;
  PatchPoint best;
  double best_outside = 1e300;
  for (std::size_t p = 0; p < t.patches.size(); ++p) {
    const auto& vs = t.patches[p].vertices;
    const std::size_t n = vs.size();
    double outside = 0;  // how far outside the polygon (0: inside)
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2& a = t.vertices[std::size_t(vs[k])].uv;
      const Vec2& b = t.vertices[std::size_t(vs[(k + 1) % n])].uv;
      const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
      outside = std::max(outside, -cross2(a, b, uv) / len);
    }
    if (outside < best_outside) {
      best_outside = outside;
      best.patch = int(p);
    }
    if (outside == 0) break;
  }
  if (best.patch < 0 || best_outside > 1e-9) return PatchPoint{};
  // Mean value coordinates (Floater 2003): barycentric for a triangle, smooth inside a quad.
  const auto& vs = t.patches[std::size_t(best.patch)].vertices;
  const std::size_t n = vs.size();
  std::array<double, 4> w{0, 0, 0, 0};
  std::array<double, 4> r{}, tan_half{};
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = t.vertices[std::size_t(vs[k])].uv;
    r[k] = std::hypot(a[0] - uv[0], a[1] - uv[1]);
    if (r[k] < 1e-14) {
      best.weights = {0, 0, 0, 0};
      best.weights[k] = 1;
      return best;
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2& a = t.vertices[std::size_t(vs[k])].uv;
    const Vec2& b = t.vertices[std::size_t(vs[(k + 1) % n])].uv;
    const double c = cross2(uv, a, b),
                 d = (a[0] - uv[0]) * (b[0] - uv[0]) + (a[1] - uv[1]) * (b[1] - uv[1]);
    tan_half[k] = (r[k] * r[(k + 1) % n] - d) / (std::abs(c) < 1e-300 ? 1e-300 : c);
    if (std::abs(c) < 1e-14 * r[k] * r[(k + 1) % n]) {
      // On edge k: linear between its two ends.
      const double s = r[k] / (r[k] + r[(k + 1) % n]);
      best.weights = {0, 0, 0, 0};
      best.weights[k] = 1 - s;
      best.weights[(k + 1) % n] = s;
      return best;
    }
  }
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    w[k] = (tan_half[(k + n - 1) % n] + tan_half[k]) / r[k];
    sum += w[k];
  }
  for (std::size_t k = 0; k < n; ++k) best.weights[k] = w[k] / sum;
  return best;
}

}  // namespace furrow::mesh
