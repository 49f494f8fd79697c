#include <doctest/doctest.h>

#include <cmath>

#include <algorithm>
#include <cstring>
#include <fstream>

#include "furrow/error.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "mesh_fixtures.hpp"
#include "test_support.hpp"

using namespace furrow;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("OBJ round trip keeps positions, per-corner UVs and normals") {
  test::ScratchDir dir;
  mesh::Mesh m = test::plane_grid(3);
  m.normals = {{0, 0, 1}};
  m.triangle_normals.assign(m.triangles.size(), mesh::Tri{0, 0, 0});
  mesh::write_obj(dir.file("plane.obj"), m, "a test plane");
  const mesh::Mesh r = mesh::read_mesh(dir.file("plane.obj"));
  REQUIRE(r.positions.size() == m.positions.size());
  REQUIRE(r.triangles == m.triangles);
  REQUIRE(r.has_uvs());
  REQUIRE(r.has_normals());
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    for (int c = 0; c < 3; ++c)
      CHECK(r.positions[i][std::size_t(c)] == doctest::Approx(m.positions[i][std::size_t(c)]));
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const auto& a = r.uvs[r.triangle_uvs[t][std::size_t(c)]];
      const auto& b = m.uvs[m.triangle_uvs[t][std::size_t(c)]];
      CHECK(a[0] == doctest::Approx(b[0]));
      CHECK(a[1] == doctest::Approx(b[1]));
    }
}

TEST_CASE("OBJ quads and polygons are triangulated, UV seams kept, source polygons recorded") {
  test::ScratchDir dir;
  // A quad and a pentagon sharing an edge; the shared vertices 2 and 3 have two UVs each (a seam).
  write_text(dir.file("poly.obj"),
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2.5 0.5 0\nv 2 1 0\n"
             "vt 0 0\nvt .5 0\nvt .5 .5\nvt 0 .5\nvt .6 0\nvt .6 .5\nvt 1 0\nvt 1 .25\nvt 1 .5\n"
             "f 1/1 2/2 3/3 4/4\nf 2/5 5/7 6/8 7/9 3/6\n");
  const mesh::Mesh m = mesh::read_mesh(dir.file("poly.obj"));
  CHECK(m.triangles.size() == 2 + 3);
  CHECK(m.triangle_polygon == std::vector<std::uint32_t>{0, 0, 1, 1, 1});
  CHECK(mesh::vertex_uvs_without_seams(m).empty());  // the seam is there
}

TEST_CASE(
    "a quad strip: each quad split along its shorter diagonal, and the split survives a round "
    "trip") {
  test::ScratchDir dir;
  // Four quads in a row, bent so that every quad's diagonals differ in length.
  std::string obj;
  for (int i = 0; i <= 4; ++i)
    obj += "v " + std::to_string(i) + " 0 0\nv " + std::to_string(i + 0.3) + " 1 " +
           std::to_string(0.1 * i) + "\n";
  for (int i = 0; i < 4; ++i) {
    const int a = 2 * i + 1, b = 2 * i + 3, c = 2 * i + 4, d = 2 * i + 2;
    obj += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + " " +
           std::to_string(d) + "\n";
  }
  write_text(dir.file("strip.obj"), obj);
  const mesh::Mesh m = mesh::read_mesh(dir.file("strip.obj"));
  REQUIRE(m.triangles.size() == 8);
  for (std::size_t q = 0; q < 4; ++q) {
    // The diagonal shared by the quad's two triangles is the shorter one.
    const auto& t0 = m.triangles[2 * q];
    const auto& t1 = m.triangles[2 * q + 1];
    std::vector<std::uint32_t> shared;
    for (auto v : t0)
      if (std::find(t1.begin(), t1.end(), v) != t1.end()) shared.push_back(v);
    REQUIRE(shared.size() == 2);
    const std::uint32_t a = std::uint32_t(2 * q), b = a + 2, c = a + 3, d = a + 1;
    const double ac = mesh::length(mesh::operator-(m.positions[a], m.positions[c]));
    const double bd = mesh::length(mesh::operator-(m.positions[b], m.positions[d]));
    CHECK(mesh::length(mesh::operator-(m.positions[shared[0]], m.positions[shared[1]])) ==
          doctest::Approx(std::min(ac, bd)));
  }
  mesh::write_obj(dir.file("again.obj"), m);
  CHECK(mesh::read_mesh(dir.file("again.obj")).triangles == m.triangles);
}

TEST_CASE("OBJ polygons of 256 corners and more are read whole, the faces after them too") {
  test::ScratchDir dir;
  // A 300-gon on a circle, then a triangle.
  const int n = 300;
  std::string obj;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    obj += "v " + std::to_string(std::cos(a)) + " " + std::to_string(std::sin(a)) + " 0\n";
  }
  obj += "v 3 0 0\nv 4 0 0\nv 3 1 0\nf";
  for (int i = 1; i <= n; ++i) obj += " " + std::to_string(i);
  obj += "\nf " + std::to_string(n + 1) + " " + std::to_string(n + 2) + " " +
         std::to_string(n + 3) + "\n";
  write_text(dir.file("big.obj"), obj);
  const mesh::Mesh m = mesh::read_mesh(dir.file("big.obj"));
  REQUIRE(m.triangles.size() == std::size_t(n - 2 + 1));
  for (std::size_t t = 0; t + 1 < m.triangles.size(); ++t) CHECK(m.triangle_polygon[t] == 0);
  CHECK(m.triangle_polygon.back() == 1);
  CHECK(m.triangles.back() ==
        mesh::Tri{std::uint32_t(n), std::uint32_t(n + 1), std::uint32_t(n + 2)});
  // The polygon's triangles cover the disc: their areas add up to the 300-gon's.
  double area = 0;
  for (std::size_t t = 0; t + 1 < m.triangles.size(); ++t) {
    const auto& a = m.positions[m.triangles[t][0]];
    const auto& b = m.positions[m.triangles[t][1]];
    const auto& c = m.positions[m.triangles[t][2]];
    area += 0.5 * std::abs((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
  }
  CHECK(area == doctest::Approx(0.5 * n * std::sin(2 * M_PI / n)).epsilon(1e-4));
}

TEST_CASE("an OBJ coordinate that is not a finite number is refused, naming the line") {
  test::ScratchDir dir;
  for (const char* bad : {"nan", "inf", "1e999", "1,5", "x", ""}) {
    CAPTURE(bad);
    write_text(dir.file("bad.obj"), std::string("v 0 0 0\nv 1 0 0\nv 0 ") + bad + " 0\nf 1 2 3\n");
    try {
      mesh::read_mesh(dir.file("bad.obj"));
      FAIL("read");
    } catch (const InputError& e) {
      const std::string m = e.what();
      CHECK(m.find("bad.obj' line 3: coordinate ") != std::string::npos);
      CHECK(m.find("expected a finite number") != std::string::npos);
    }
  }
  // Exponents, signs, tabs and a fourth (weight) value are numbers as they should be.
  write_text(dir.file("ok.obj"), "v 0 0 0\nv\t-1.5e-3 +0 0 1\nv 0 1E2 0\r\nf 1 2 3\n");
  CHECK(mesh::read_mesh(dir.file("ok.obj")).positions.size() == 3);
}

TEST_CASE("a malformed OBJ names the file and the line") {
  test::ScratchDir dir;
  write_text(dir.file("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  const std::string e = error_of([&] { mesh::read_mesh(dir.file("bad.obj")); });
  CHECK(e.find("bad.obj") != std::string::npos);
  CHECK(e.find("line 4") != std::string::npos);
  CHECK(error_of([&] { mesh::read_mesh(dir.file("missing.obj")); }).find("does not exist") !=
        std::string::npos);
  CHECK(error_of([&] { mesh::read_mesh(dir.file("mesh.stl")); }).find(".stl") != std::string::npos);
  write_text(dir.file("empty.obj"), "# nothing\n");
  CHECK(error_of([&] { mesh::read_mesh(dir.file("empty.obj")); }).find("no faces") !=
        std::string::npos);
}

TEST_CASE(
    "PLY read through CGAL and OFF through furrow's reader, quads triangulated, malformed files "
    "give the byte offset or the line") {
  test::ScratchDir dir;
  write_text(dir.file("q.off"), "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const mesh::Mesh off = mesh::read_mesh(dir.file("q.off"));
  CHECK(off.positions.size() == 4);
  CHECK(off.triangles.size() == 2);
  write_text(dir.file("t.ply"),
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float "
             "y\nproperty float z\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 "
             "1 0\n3 0 1 2\n");
  const mesh::Mesh ply = mesh::read_mesh(dir.file("t.ply"));
  CHECK(ply.positions.size() == 3);
  CHECK(ply.triangles.size() == 1);
  write_text(dir.file("bad.off"), "OFF\n4 1 0\n0 0 0\n1 0 zero\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  CHECK(error_of([&] { mesh::read_mesh(dir.file("bad.off")); }) ==
        "mesh::read_off(): '" + dir.file("bad.off") +
            "' line 4: vertex 1 coordinate 3 is \"zero\", expected a finite number");
  write_text(dir.file("range.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  CHECK(error_of([&] { mesh::read_mesh(dir.file("range.off")); }) ==
        "mesh::read_off(): '" + dir.file("range.off") +
            "' line 6: face 0 uses vertex \"7\", expected a whole number below 3");
  // Colours, normals and comments as OFF writers put them; the counts on the keyword's line.
  write_text(dir.file("c.off"),
             "COFF 3 1 0\n# colours\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 "
             "255\n3 0 1 2 0.5 0.5 0.5\n");
  CHECK(mesh::read_mesh(dir.file("c.off")).triangles.size() == 1);
  // What made CGAL's OFF scanner read past its buffer (tests/fuzz, fuzz_off) and a count the
  // file cannot hold.
  write_text(dir.file("fuzz.off"), "COFF\n# a co 0  c 0 2nt\n3 1   0 11  0\n3 1 2\n");
  CHECK(error_of([&] { mesh::read_mesh(dir.file("fuzz.off")); }).find("is not the counts") !=
        std::string::npos);
  write_text(dir.file("huge.off"), "OFF\n100000000 1 0\n0 0 0\n");
  CHECK(error_of([&] {
          mesh::read_mesh(dir.file("huge.off"));
        }).find("declares 100000000 vertices and 1 faces, more than its") != std::string::npos);
}

TEST_CASE("a PLY header is checked before CGAL reads it: order, counts against the file's bytes") {
  test::ScratchDir dir;
  const std::string head = "ply\nformat ascii 1.0\n";
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const std::string faces = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string rows = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const auto refused = [&](const std::string& name, const std::string& text, const char* part) {
    write_text(dir.file(name), text);
    const std::string e = error_of([&] { mesh::read_mesh(dir.file(name)); });
    CHECK_MESSAGE(e.find(name + "': ") != std::string::npos, e);
    CHECK_MESSAGE(e.find(part) != std::string::npos, e);
  };
  // CGAL crashed on a property before any element (a 4-line file).
  refused("early.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n",
          "line 3: a property before any element");
  // 10^12 vertices declared in a tiny file: refused before anything is reserved.
  refused("huge.ply", head + "element vertex 1000000000000\n" + xyz + faces + rows,
          "expected at most 4294967295");
  refused("many.ply", head + "element vertex 100000000\n" + xyz + faces + rows,
          "element vertex declares 100000000 rows, which need at least 600000000 bytes");
  refused("limit.ply", head + "element vertex 4000000000\n" + xyz + faces + rows,
          "element vertex's count is 4000000000, above the limit of 134217728 (raise it with "
          "--limits mesh_elements=N");
  // CGAL's reader takes positions as float or double only.
  refused("short.ply",
          head + "element vertex 3\nproperty int16 x\nproperty float y\nproperty float z\n" +
              faces + rows,
          "line 3: element vertex's property x is of type \"int16\", expected float or double");
  refused("vertices.ply",
          head + "element vertices 3\nproperty float x\nproperty uint y\nproperty float z\n" +
              faces + rows,
          "line 3: element vertices's property y is of type \"uint\", expected float or double");
  refused(
      "list.ply",
      head + "element vertex 3\nproperty float x\nproperty float y\nproperty list uchar float z\n" +
          faces + rows,
      "line 3: element vertex's property z is of type \"list\", expected float or double");
  refused("noz.ply", head + "element vertex 3\nproperty float x\nproperty float y\n" + faces + rows,
          "line 3: element vertex has no property z, expected float or double x, y and z");
  refused("count.ply", head + "element vertex -3\n" + xyz + faces + rows, "expected a number");
  refused("type.ply", head + "element vertex 3\nproperty quad x\n" + faces + rows,
          "property type \"quad\"");
  refused("open.ply", head + "element vertex 3\n" + xyz, "no end_header");
  // A binary file's rows at their exact size.
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + xyz +
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  bin.append(reinterpret_cast<const char*>(p), sizeof p);
  const unsigned char n = 3;
  const std::int32_t f[3] = {0, 1, 2};
  bin.append(reinterpret_cast<const char*>(&n), 1);
  bin.append(reinterpret_cast<const char*>(f), sizeof f);
  write_text(dir.file("ok.ply"), bin);
  CHECK(mesh::read_mesh(dir.file("ok.ply")).triangles.size() == 1);
  write_text(dir.file("short.ply"), bin.substr(0, bin.size() - 20));
  CHECK(error_of([&] { mesh::read_mesh(dir.file("short.ply")); }).find("short.ply") !=
        std::string::npos);
  // A list's length in the body is held to the bytes left: an int32 length of 540 million in a
  // small file had CGAL's reader make room for 2.2 GB (fuzz_ply). Binary, both byte orders, and
  // ASCII; a length that is not a whole number.
  std::string long_list = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + xyz +
                          "element face 1\nproperty list int int vertex_indices\nend_header\n";
  long_list.append(reinterpret_cast<const char*>(p), sizeof p);
  const std::int32_t huge = 540000000;
  long_list.append(reinterpret_cast<const char*>(&huge), sizeof huge);
  long_list.append(reinterpret_cast<const char*>(f), sizeof f);
  refused("long_list.ply", long_list,
          "element face row 0 property vertex_indices: a list of 540000000");
  std::string big = "ply\nformat binary_big_endian 1.0\nelement vertex 0\n" + xyz +
                    "element face 1\nproperty list int int vertex_indices\nend_header\n";
  big.append("\x20\x00\x00\x00", 4);  // 536870912 big-endian
  refused("big_endian.ply", big, "a list of 536870912");
  refused("ascii_list.ply",
          head + "element vertex 3\n" + xyz +
              "element face 1\nproperty list int int vertex_indices\nend_header\n" +
              "0 0 0\n1 0 0\n0 1 0\n99999999 0 1 2\n",
          "a list of 99999999");
  refused("half_list.ply",
          head + "element vertex 3\n" + xyz + faces + "0 0 0\n1 0 0\n0 1 0\n2.5 0 1 2\n",
          "a list of 2.5");
  refused("cut.ply",
          head + "element vertex 3\n" + xyz +
              "element face 2\nproperty list uchar int vertex_indices\nend_header\n" + rows,
          "element face row 1 property vertex_indices: the file ends");
  // CGAL takes line 2 as the format whatever it says: a comment there naming binary had it read
  // as binary, with an int32 length of 540 million, a file walked here as ASCII (fuzz_ply).
  std::string comment_first = "ply\ncomment binary_little_endian 1.0\nelement vertex 0\n" + xyz +
                              "element face 1\nproperty list int int vertex_indices\nend_header\n";
  comment_first.append(reinterpret_cast<const char*>(&huge), sizeof huge);
  refused("comment_first.ply", comment_first,
          "line 2: \"comment binary_little_endian 1.0\", "
          "expected the format line");
  refused("two_formats.ply", head + "format binary_little_endian 1.0\n" + xyz,
          "line 3: a second format line");
  refused("no_version.ply", "ply\nformat ascii\nelement vertex 0\n" + xyz + "end_header\n",
          "format ascii has no version");
  // ASCII values CGAL's `>>` would split or wrap, so that it reads other lengths than the walk.
  refused("split.ply",
          head + "element vertex 3\n" + xyz + faces + "0 0 0\n1 0 0\n0 1 1-540024880\n3 0 1 2\n",
          "element vertex row 2 property z: \"1-540024880\", expected one float value");
  refused("wrapped.ply",
          head + "element vertex 3\n" + xyz + faces + "0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n",
          "a list's length 300, expected a uchar (at most 255)");
  refused("index.ply",
          head + "element vertex 3\n" + xyz + faces + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2x\n",
          "element face row 0 property vertex_indices: \"2x\", expected one int value (a whole "
          "number from -2147483648 to 2147483647)");
  write_text(dir.file("exponent.ply"),
             head + "element vertex 3\n" + xyz + faces + "0 0 0\n1e0 0 0\n0 +1.0 .0\n3 0 1 2\n");
  CHECK(mesh::read_mesh(dir.file("exponent.ply")).triangles.size() == 1);
  write_text(dir.file("ascii_ok.ply"), head + "element vertex 3\n" + xyz + faces + rows);
  CHECK(mesh::read_mesh(dir.file("ascii_ok.ply")).triangles.size() == 1);
}

TEST_CASE("PLY per-vertex texture coordinates are read, the vertices split at a seam one again") {
  // Two quads side by side; the middle edge is a UV seam, so an exporter gives its two vertices
  // twice, with the left and the right chart's UVs (vertices 2, 3 and 4, 5).
  test::ScratchDir dir;
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nproperty float s\nproperty float t\nelement face 2\n"
      "property list uchar int vertex_indices\nend_header\n"
      "0 0 0 0 0\n0 1 0 0 1\n1 0 0 0.4 0\n1 1 0 0.4 1\n"
      "1 0 0 0.6 0\n1 1 0 0.6 1\n2 0 0 1 0\n2 1 0 1 1\n"
      "4 0 2 3 1\n4 4 6 7 5\n";
  write_text(dir.file("seam.ply"), ply);
  const mesh::Mesh m = mesh::read_mesh(dir.file("seam.ply"));
  CHECK(m.positions.size() == 6);  // the seam's vertices one again
  REQUIRE(m.has_uvs());
  CHECK(m.uvs.size() == 8);
  REQUIRE(m.triangles.size() == 4);
  REQUIRE(m.triangle_uvs.size() == 4);
  // The right quad's corners keep the right chart's UVs, on the shared positions.
  bool seam_shared = false;
  for (std::size_t t = 2; t < 4; ++t)
    for (std::size_t k = 0; k < 3; ++k) {
      const auto& p = m.positions[m.triangles[t][k]];
      const auto& uv = m.uvs[m.triangle_uvs[t][k]];
      if (p[0] == 1) {
        CHECK(uv[0] == doctest::Approx(0.6));
        seam_shared = seam_shared || m.triangles[t][k] < 4;
      }
    }
  CHECK(seam_shared);
  // The same file without its texture coordinates: no UVs, and its vertices as stored.
  const std::string bare =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  write_text(dir.file("bare.ply"), bare);
  CHECK_FALSE(mesh::read_mesh(dir.file("bare.ply")).has_uvs());
}

TEST_CASE("binary glTF: positions with the node transform, normals, UVs flipped to OBJ's v") {
  test::ScratchDir dir;
  std::ofstream(dir.file("t.glb"), std::ios::binary) << test::tiny_glb();
  const mesh::Mesh m = mesh::read_mesh(dir.file("t.glb"));
  REQUIRE(m.positions.size() == 3);
  REQUIRE(m.triangles.size() == 1);
  CHECK(m.positions[1][0] == doctest::Approx(1));
  CHECK(m.positions[1][2] == doctest::Approx(5));  // translated by the node
  REQUIRE(m.has_uvs());
  CHECK(m.uvs[0][1] == doctest::Approx(0));  // glTF v = 1 is OBJ v = 0
  CHECK(m.uvs[2][1] == doctest::Approx(1));
  REQUIRE(m.has_normals());
  CHECK(m.normals[0][2] == doctest::Approx(1));
}

TEST_CASE("glTF nodes: a cycle or a shared child is refused, a chain of any depth is read") {
  test::ScratchDir dir;
  for (const char* nodes :
       {R"([{"mesh":0,"children":[1]},{"children":[0]}])",
        R"([{"children":[1,2]},{"children":[2]},{"mesh":0}])", R"([{"mesh":0,"children":[0]}])"}) {
    CAPTURE(nodes);
    std::ofstream(dir.file("cycle.glb"), std::ios::binary) << test::tiny_glb("", nodes);
    const std::string e = error_of([&] { mesh::read_mesh(dir.file("cycle.glb")); });
    CHECK(e.find("cycle.glb': node ") != std::string::npos);
    CHECK(e.find("is reached twice") != std::string::npos);
  }
  // 20000 nodes, each the child of the one before, the mesh at the end, moved by each: the
  // recursion this replaced overflowed the stack.
  const int depth = 20000;
  std::string nodes = "[";
  for (int i = 0; i < depth; ++i)
    nodes += (i ? "," : "") + std::string(R"({"translation":[0,0,0.001])") +
             (i + 1 < depth ? R"(,"children":[)" + std::to_string(i + 1) + "]}" : R"(,"mesh":0})");
  nodes += "]";
  std::ofstream(dir.file("deep.glb"), std::ios::binary) << test::tiny_glb("", nodes);
  const mesh::Mesh m = mesh::read_mesh(dir.file("deep.glb"));
  REQUIRE(m.triangles.size() == 1);
  CHECK(m.positions[0][2] == doctest::Approx(depth * 0.001).epsilon(1e-9));
}

TEST_CASE("compressed glTF is refused with the extension's name, truncated glTF is refused") {
  test::ScratchDir dir;
  std::ofstream(dir.file("draco.glb"), std::ios::binary) << test::tiny_glb(
      R"(,"extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"])");
  const std::string e = error_of([&] { mesh::read_mesh(dir.file("draco.glb")); });
  CHECK(e.find("KHR_draco_mesh_compression") != std::string::npos);
  const std::string whole = test::tiny_glb();
  std::ofstream(dir.file("cut.glb"), std::ios::binary) << whole.substr(0, whole.size() / 2);
  CHECK(error_of([&] { mesh::read_mesh(dir.file("cut.glb")); }).find("cut.glb") !=
        std::string::npos);
}

TEST_CASE("the shared faces load: ICT-FaceKit, Lee Perry-Smith (OBJ and GLB), Jerry, MediaPipe") {
  const auto data = test::shared_data_or_skip();
  if (data.empty()) return;
  const auto load = [&](const char* rel, std::size_t vertices) {
    const mesh::Mesh m = mesh::read_mesh((data / rel).string());
    CHECK_MESSAGE(m.positions.size() == vertices, rel);
    CHECK(m.triangles.size() > 0);
    return m;
  };
  CHECK(load("ict-facekit/generic_neutral_mesh.obj", 26719).has_uvs());
  load("leeperrysmith/LPSHead_head_quads_mcguire.obj", 8844);
  // 9279 vertices as stored, split at its UV seams; welded, the OBJ's 8844.
  const mesh::Mesh glb = load("leeperrysmith/LeePerrySmith.glb", 8844);
  CHECK(glb.has_uvs());
  CHECK(glb.uvs.size() == 9279);
  CHECK(load("jerry/bs_rest.obj", 19985).has_normals());
  load("mediapipe/canonical_face_model.obj", 468);
}
