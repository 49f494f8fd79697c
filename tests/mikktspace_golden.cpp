// The golden test of furrow's MikkTSpace tangents (ctest mesh.mikktspace_reference): the same
// corners go to the reference implementation (npm `mikktspace`, a WebAssembly build of it, run
// under Node by web/test/mikktspace_reference.mjs) and to mesh::mikktspace_tangents, and every
// corner's tangent must agree within k_max_degrees, with the same bitangent sign.
//
//   furrow_mikktspace_golden SOURCE_DIR WORK_DIR [SHARED_DATA_DIR]
//
// The meshes: a wavy grid with warped UVs, a grid whose UVs mirror at its middle (a mirrored
// seam), one with degenerate triangles (no UV area, no position area, a collapsed corner), a UV
// sphere (a seam and poles), and the real faces of ../shared/data where present (ICT-FaceKit's
// neutral, the Lee Perry-Smith head). The inputs are rounded to float first, as the reference
// reads them, so both sides see the same numbers.
//
// Exit 0: all agree; 1: a mesh disagrees (its worst corners are printed); 77: skipped (no Node,
// said as one), which ctest reports as a skip; 2: the reference could not be run.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "furrow/mesh/mesh.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/mikktspace.hpp"
#include "mesh_fixtures.hpp"

using namespace furrow;
using mesh::Mesh;
using mesh::Vec2;
using mesh::Vec3;
using mesh::operator+;
using mesh::operator*;

namespace {

// The reference works in float and furrow in double: measured, they agree to 5e-6 degrees on
// the grids and the sphere and to 3e-4 on the faces and the sliver; a sliver at float's
// resolution (1e-16 across) is where they would part.
constexpr double k_max_degrees = 0.01;

void give_vertex_normals(Mesh& m) {
  m.normals = mesh::vertex_normals(m);
  m.triangle_normals = m.triangles;
}

// An n x n grid over [0, 1]^2, lifted by a wave, its UVs warped (not a scaled copy of x, y).
Mesh wavy_grid(int n) {
  Mesh m = test::plane_grid(n);  // over [-1, 1]^2, its UVs (x + 1) / 2, (y + 1) / 2
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const double x = m.uvs[v][0], y = m.uvs[v][1];
    m.positions[v] = {x, y, 0.15 * std::sin(6 * x) * std::cos(5 * y)};
    m.uvs[v] = {x + 0.1 * x * y, y + 0.08 * std::sin(3 * x)};
  }
  give_vertex_normals(m);
  return m;
}

// The wavy grid with u mirrored about the middle column, as a face's left half mirrors its
// right in a symmetric unwrap: the middle column's vertices keep one UV and one normal, so the
// reference welds them and must split their corners by orientation.
Mesh mirrored_grid(int n) {
  Mesh m = wavy_grid(n);
  for (auto& uv : m.uvs) uv[0] = 0.5 - std::abs(uv[0] - 0.5);
  return m;
}

// The wavy grid with degenerate triangles: one whose three UVs are one point, one whose UVs lie
// on a line, one whose corners sit at one position (each of its vertices moved onto another,
// with their own UVs), and a sliver.
Mesh degenerate_grid(int n) {
  Mesh m = wavy_grid(n);
  const auto tri = [&](std::size_t t) { return m.triangles[t]; };
  // No UV area: three new UVs at one point for triangle 10.
  {
    const Vec2 p = m.uvs[tri(10)[0]];
    const auto base = std::uint32_t(m.uvs.size());
    for (int k = 0; k < 3; ++k) m.uvs.push_back(p);
    m.triangle_uvs[10] = {base, base + 1, base + 2};
  }
  // UVs on a line for triangle 41.
  {
    const Vec2 a = m.uvs[tri(41)[0]], b = m.uvs[tri(41)[1]];
    const auto base = std::uint32_t(m.uvs.size());
    m.uvs.push_back(a);
    m.uvs.push_back(b);
    m.uvs.push_back({2 * b[0] - a[0], 2 * b[1] - a[1]});
    m.triangle_uvs[41] = {base, base + 1, base + 2};
  }
  // No position area: triangle 77's second corner on its first vertex (its own index and UV).
  {
    const auto v = std::uint32_t(m.positions.size());
    m.positions.push_back(m.positions[tri(77)[0]]);
    m.triangles[77][1] = v;
  }
  // A sliver: triangle 120's third vertex moved almost onto its first edge.
  {
    const Vec3 a = m.positions[tri(120)[0]], b = m.positions[tri(120)[1]];
    m.positions[tri(120)[2]] = 0.5 * (a + b) + Vec3{0, 0, 1e-4};
  }
  give_vertex_normals(m);
  return m;
}

// A UV sphere: a seam where u wraps (its own UVs at u = 1); at each pole one position per
// segment, as a UV unwrap splits it, so that half the pole triangles are degenerate.
Mesh uv_sphere(int rings, int segments) {
  Mesh m;
  const double pi = 3.14159265358979323846;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const double theta = pi * r / rings, phi = 2 * pi * s / segments;
      // The poles exactly on the axis, so that the triangles with two corners there are
      // degenerate (sin(pi) is 1.2e-16, a sliver that float and double see differently).
      const double ring = r == 0 || r == rings ? 0.0 : std::sin(theta);
      if (s < segments)
        m.positions.push_back(
            {ring * std::cos(phi), ring * std::sin(phi), r == rings ? -1.0 : std::cos(theta)});
      m.uvs.push_back({double(s) / segments, 1 - double(r) / rings});
    }
  const auto p = [&](int r, int s) { return std::uint32_t(r * segments + s % segments); };
  const auto uv = [&](int r, int s) { return std::uint32_t(r * (segments + 1) + s); };
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      m.triangles.push_back({p(r, s), p(r + 1, s), p(r + 1, s + 1)});
      m.triangle_uvs.push_back({uv(r, s), uv(r + 1, s), uv(r + 1, s + 1)});
      m.triangles.push_back({p(r, s), p(r + 1, s + 1), p(r, s + 1)});
      m.triangle_uvs.push_back({uv(r, s), uv(r + 1, s + 1), uv(r, s + 1)});
    }
  // The exact normals (unit positions), one per vertex.
  m.normals = m.positions;
  m.triangle_normals = m.triangles;
  return m;
}

// x rounded to float. Through a volatile: Debian 12's GCC 12.2 at -O3 drops the round trip
// double(float(x)) when its SLP vectorizer packs such a loop over std::array<double, 3> (seen
// here: 7/12 came back unrounded; -fno-tree-slp-vectorize, -O2 or clang keep it).
double as_float(double x) {
  volatile float f = float(x);
  return double(f);
}

// Every value as the float the reference reads: positions, UVs and normals rounded in place.
void round_to_float(Mesh& m) {
  for (auto& p : m.positions)
    for (double& x : p) x = as_float(x);
  for (auto& p : m.normals) {
    p = mesh::normalized(p);
    for (double& x : p) x = as_float(x);
  }
  for (auto& p : m.uvs)
    for (double& x : p) x = as_float(x);
}

void write_floats(const std::filesystem::path& path, const std::vector<float>& v) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::vector<float> read_floats(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return {};
  std::vector<float> v(std::size_t(in.tellg()) / sizeof(float));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
  return v;
}

struct Case {
  std::string name;
  Mesh mesh;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: furrow_mikktspace_golden SOURCE_DIR WORK_DIR [SHARED_DATA_DIR]\n";
    return 2;
  }
  const std::filesystem::path source = argv[1], work = argv[2];
  const std::filesystem::path data = argc > 3 ? argv[3] : source / ".." / "shared" / "data";
  const char* node_env = std::getenv("FURROW_NODE");
  const std::string node = node_env && *node_env ? node_env : "node";
  if (std::system((node + " --version > /dev/null 2>&1").c_str()) != 0) {
    std::cout << "mikktspace reference: skipped (no Node.js: `" << node
              << "` does not run; bash tools/install.sh installs it)\n";
    return 77;
  }
  const auto script = source / "web" / "test" / "mikktspace_reference.mjs";
  if (!std::filesystem::exists(source / "web" / "node_modules" / "mikktspace")) {
    std::cerr << "mikktspace reference: " << (source / "web" / "node_modules").string()
              << " has no mikktspace package; bash tools/install.sh installs web/'s packages "
                 "(npm ci --prefix web)\n";
    return 2;
  }

  std::vector<Case> cases;
  cases.push_back({"wavy grid", wavy_grid(24)});
  cases.push_back({"mirrored seam", mirrored_grid(24)});
  cases.push_back({"degenerate triangles", degenerate_grid(24)});
  cases.push_back({"uv sphere", uv_sphere(12, 24)});
  for (const auto& [name, file] :
       {std::pair<std::string, std::string>{"ICT-FaceKit neutral",
                                            "ict-facekit/generic_neutral_mesh.obj"},
        {"Lee Perry-Smith head", "leeperrysmith/LPSHead_head_quads_mcguire.obj"}}) {
    const auto path = data / file;
    if (!std::filesystem::exists(path)) {
      std::cout << "mikktspace reference: " << name << " left out (" << path.string()
                << " absent)\n";
      continue;
    }
    Mesh m = mesh::read_mesh(path.string());
    if (!m.has_uvs()) continue;
    if (!m.has_normals()) give_vertex_normals(m);
    cases.push_back({name, std::move(m)});
  }

  std::filesystem::create_directories(work);
  bool all_agree = true;
  std::printf("%-24s %9s %9s %12s %12s %12s %8s\n", "mesh", "corners", "mirrored", "max deg",
              "p99 deg", "mean deg", "signs");
  for (auto& c : cases) {
    round_to_float(c.mesh);
    const std::size_t corners = 3 * c.mesh.triangles.size();
    std::vector<float> pos, nrm, uv;
    pos.reserve(3 * corners);
    for (std::size_t t = 0; t < c.mesh.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = c.mesh.positions[c.mesh.triangles[t][std::size_t(k)]];
        const Vec3& n = c.mesh.normals[c.mesh.triangle_normals[t][std::size_t(k)]];
        const Vec2& u = c.mesh.uvs[c.mesh.triangle_uvs[t][std::size_t(k)]];
        for (int a = 0; a < 3; ++a) {
          pos.push_back(float(p[std::size_t(a)]));
          nrm.push_back(float(n[std::size_t(a)]));
        }
        uv.push_back(float(u[0]));
        uv.push_back(float(u[1]));
      }
    std::string stem = c.name;
    std::replace(stem.begin(), stem.end(), ' ', '_');
    const auto base = work / stem;
    write_floats(base.string() + ".position.f32", pos);
    write_floats(base.string() + ".normal.f32", nrm);
    write_floats(base.string() + ".uv.f32", uv);
    std::filesystem::remove(base.string() + ".tangent.f32");
    const std::string command = node + " " + script.string() + " " + base.string();
    if (std::system(command.c_str()) != 0) {
      std::cerr << "mikktspace reference: `" << command << "` failed\n";
      return 2;
    }
    const std::vector<float> ref = read_floats(base.string() + ".tangent.f32");
    if (ref.size() != 4 * corners) {
      std::cerr << "mikktspace reference: " << c.name << ": " << ref.size() / 4
                << " tangents from the reference, expected " << corners << "\n";
      return 2;
    }
    const std::vector<mesh::Tangent> ours = mesh::mikktspace_tangents(c.mesh);
    std::vector<double> angles(corners);
    std::size_t sign_mismatches = 0, mirrored = 0;
    for (std::size_t i = 0; i < corners; ++i) {
      const Vec3 a{ours[i][0], ours[i][1], ours[i][2]};
      const Vec3 b = mesh::normalized({ref[4 * i], ref[4 * i + 1], ref[4 * i + 2]});
      angles[i] = std::acos(std::clamp(mesh::dot(mesh::normalized(a), b), -1.0, 1.0)) * 180 /
                  3.14159265358979323846;
      if ((ours[i][3] < 0) != (ref[4 * i + 3] < 0)) ++sign_mismatches;
      if (ref[4 * i + 3] < 0) ++mirrored;
    }
    std::vector<double> sorted = angles;
    std::sort(sorted.begin(), sorted.end());
    double mean = 0;
    for (double a : angles) mean += a / double(corners);
    const double max = sorted.back(), p99 = sorted[std::size_t(0.99 * double(corners - 1))];
    const bool agrees = max <= k_max_degrees && sign_mismatches == 0;
    std::printf("%-24s %9zu %9zu %12.3g %12.3g %12.3g %8zu %s\n", c.name.c_str(), corners, mirrored,
                max, p99, mean, sign_mismatches, agrees ? "ok" : "DIFFERS");
    if (!agrees) {
      all_agree = false;
      std::vector<std::size_t> order(corners);
      for (std::size_t i = 0; i < corners; ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](auto x, auto y) { return angles[x] > angles[y]; });
      for (std::size_t k = 0; k < std::min<std::size_t>(5, corners); ++k) {
        const std::size_t i = order[k];
        std::printf(
            "    corner %zu (triangle %zu): furrow (%.5f %.5f %.5f %+g), reference "
            "(%.5f %.5f %.5f %+g), %.4g deg\n",
            i, i / 3, ours[i][0], ours[i][1], ours[i][2], ours[i][3], ref[4 * i], ref[4 * i + 1],
            ref[4 * i + 2], ref[4 * i + 3], angles[i]);
      }
    }
  }
  std::printf("mikktspace reference: %s (bound %.3g degrees, signs equal)\n",
              all_agree ? "ok" : "FAILED", k_max_degrees);
  return all_agree ? 0 : 1;
}
