// Writes the fuzz targets' seed corpora (tools/fuzz.sh runs it): small valid inputs of every
// binary kind, made with furrow's own writers where it has them, so that the fuzzers start from
// files furrow accepts. The text seeds are committed in tests/fuzz/seeds; the real files of
// ../shared/data are added by tools/fuzz.sh.
//
// usage: make_fuzz_seeds OUT_FOLDER   (writes OUT_FOLDER/<target>/...)
// libjpeg's header needs FILE and size_t declared first.
#include <cstdio>
#include <cstdlib>

#include <jpeglib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/mesh/correspondence.hpp"
#include "furrow/mesh/face_template.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/surface_point.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "furrow/pipeline/detail_file.hpp"
#include "mesh_fixtures.hpp"

namespace fs = std::filesystem;
using namespace furrow;

namespace {

map::Map gradient(int w, int h, int channels) {
  map::Map m(w, h, channels);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < channels; ++c)
        m.f32()[(std::size_t(y) * w + x) * channels + c] =
            0.5f + 0.4f * std::sin(0.7f * x + 1.3f * y + c);
  return m;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

void write_jpeg(const fs::path& path, int w, int h, int components) {
  jpeg_compress_struct c{};
  jpeg_error_mgr err{};
  c.err = jpeg_std_error(&err);
  jpeg_create_compress(&c);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  jpeg_stdio_dest(&c, f);
  c.image_width = JDIMENSION(w);
  c.image_height = JDIMENSION(h);
  c.input_components = components;
  c.in_color_space = components == 1 ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_set_defaults(&c);
  jpeg_start_compress(&c, TRUE);
  std::string row(std::size_t(w * components), '\0');
  for (int y = 0; y < h; ++y) {
    for (std::size_t i = 0; i < row.size(); ++i) row[i] = char((i * 7 + std::size_t(y) * 13) & 255);
    JSAMPROW r = reinterpret_cast<JSAMPROW>(row.data());
    jpeg_write_scanlines(&c, &r, 1);
  }
  jpeg_finish_compress(&c);
  jpeg_destroy_compress(&c);
  std::fclose(f);
}

// A binary little-endian PLY of the mesh (the committed seeds have an ASCII one).
std::string binary_ply(const mesh::Mesh& m) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(m.positions.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
      std::to_string(m.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : m.positions)
    for (double c : p) {
      const float f = float(c);
      s.append(reinterpret_cast<const char*>(&f), 4);
    }
  for (const auto& t : m.triangles) {
    s += char(3);
    for (auto v : t) {
      const std::int32_t i = std::int32_t(v);
      s.append(reinterpret_cast<const char*>(&i), 4);
    }
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_fuzz_seeds OUT_FOLDER\n";
    return 2;
  }
  const fs::path out = argv[1];
  for (const char* t :
       {"obj", "ply", "glb", "exr", "image", "detail_file", "tuning_profile", "correspondence"})
    fs::create_directories(out / t);
  try {
    const mesh::Mesh grid = test::plane_grid(3);
    mesh::write_obj((out / "obj" / "grid.obj").string(), grid);
    write_bytes(out / "ply" / "grid_binary.ply", binary_ply(grid));
    write_bytes(out / "glb" / "triangle.glb", test::tiny_glb());

    // Every codec, scanline and tiled, so that each decoder is reached.
    for (map::ExrCompression c :
         {map::ExrCompression::none, map::ExrCompression::rle, map::ExrCompression::zips,
          map::ExrCompression::zip, map::ExrCompression::piz, map::ExrCompression::pxr24,
          map::ExrCompression::b44, map::ExrCompression::b44a, map::ExrCompression::dwaa,
          map::ExrCompression::dwab}) {
      map::ExrWriteOptions o;
      o.compression = c;
      o.precision = map::Precision::f16;
      map::write_exr((out / "exr" / (std::string("rgba_half_") + to_string(c) + ".exr")).string(),
                     gradient(16, 12, 4), o);
      o.precision = map::Precision::f32;
      o.tiled = true;
      o.tile_width = o.tile_height = 8;
      map::write_exr(
          (out / "exr" / (std::string("rgb_float_tiled_") + to_string(c) + ".exr")).string(),
          gradient(12, 10, 3), o);
    }
    map::write_exr((out / "exr" / "layers.exr").string(),
                   {{"a", gradient(8, 8, 1)}, {"b", gradient(8, 8, 3)}});

    map::write_png((out / "image" / "grey8.png").string(), gradient(9, 7, 1), 8);
    map::write_png((out / "image" / "rgb16.png").string(), gradient(8, 8, 3), 16);
    map::write_png((out / "image" / "rgba8.png").string(), gradient(5, 6, 4), 8);
    write_jpeg(out / "image" / "rgb.jpg", 16, 16, 3);
    write_jpeg(out / "image" / "grey.jpg", 8, 8, 1);

    pipeline::DetailMaps d;
    d.sigmas = {1, 4};
    for (int s = 0; s < 2; ++s) {
      map::Map q(8, 8, 4), f(8, 8, 4);
      for (std::size_t i = 0; i < 64; ++i) {
        q.f32()[4 * i + 0] = 0.01f * float(i % 5);
        q.f32()[4 * i + 3] = std::sqrt(1 - q.f32()[4 * i] * q.f32()[4 * i]);
        f.f32()[4 * i + 2] = 1;
        f.f32()[4 * i + 3] = 1;
      }
      d.details.push_back(q);
      d.frames.push_back(f);
    }
    pipeline::write_detail_maps((out / "detail_file" / "two_scales.exr").string(), d,
                                pipeline::ExtractOptions{});

    // The fuzz_correspondence target's plane in the tests' grid template, landmarks on its
    // template corners.
    {
      const mesh::Mesh plane = test::plane_grid(6);
      const mesh::FaceTemplate t = test::grid_template();
      const mesh::SurfaceLocator locator(plane);
      std::vector<mesh::SurfacePoint> landmarks;
      for (const auto& v : t.vertices)
        landmarks.push_back(locator.closest({2 * v.uv[0] - 1, 2 * v.uv[1] - 1, 0}));
      const auto c = mesh::correspond(plane, t, landmarks, "plane");
      mesh::write_correspondence((out / "correspondence" / "plane.json").string(), c, t, "plane");
    }

    ops::TuningProfile profile;
    profile.key = {"Portable Computing Language", "cpu-haswell-AMD EPYC", "3.1", "AuthenticAMD",
                   "CPU"};
    profile.schedule.tile_size = 1024;
    profile.numerics = ops::Numerics{};
    profile.record = {"2026-12-18T12:00:00Z", "0.1.0", 1024, 120.5, 98.25};
    ops::write_profile((out / "tuning_profile" / "profiles.json").string(), profile);
  } catch (const std::exception& e) {
    std::cerr << "make_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
