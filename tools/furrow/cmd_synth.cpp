#include <chrono>
#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/map/output_folder.hpp"
#include "furrow/mesh/landmarks.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/pipeline/preview.hpp"
#include "furrow/pipeline/synth.hpp"
#include "results.hpp"

namespace furrow::tools {
namespace po = boost::program_options;
namespace fs = std::filesystem;

// furrow synth: the ground-truth faces (include/furrow/pipeline/synth.hpp) as files.
int cmd_synth(const Args& args) {
  po::options_description options("furrow synth");
  std::string out_dir;
  int size = default_map_size;
  bool previews = false;
  options.add_options()                                                                        //
      ("output,o", po::value(&out_dir)->required(), "folder to write the faces to")            //
      ("size", po::value(&size)->default_value(size, shown(size)), "size of the normal maps")  //
      ("previews", po::bool_switch(&previews), "also shaded PNGs of the true normal maps");
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow synth -o DIR [--size N]",
                  "furrow synth -o faces --size 1024"))
    return 0;
  if (size < 64 || size > 16384) throw UsageError("--size must be 64..16384");
  const auto start = std::chrono::steady_clock::now();
  map::make_output_folder(out_dir, "furrow synth");
  const mesh::FaceTemplate& t = mesh::default_face_template();
  std::vector<pipeline::synth::Expression> all{pipeline::synth::Expression::neutral};
  for (auto e : pipeline::synth::expressions()) all.push_back(e);
  map::ExrWriteOptions w;
  w.precision = map::Precision::f16;
  for (const auto& person : {pipeline::synth::example_person(), pipeline::synth::target_person()}) {
    for (auto e : all) {
      const std::string stem = (fs::path(out_dir) / (person.name + "_" + to_string(e))).string();
      const auto face = pipeline::synth::make_face(person, e, t);
      mesh::write_obj(stem + ".obj", face.mesh,
                      "furrow synth: " + person.name + ", " + to_string(e) + " (cm)");
      auto lm = face.landmarks;
      lm.mesh = fs::path(stem + ".obj").filename().string();
      mesh::write_landmarks(stem + ".landmarks.json", lm, t);
      // The person's scan: true normals with its own details; the target's truth without them
      // (furrow is given the target as a mesh only).
      const bool own = person.name == "example";
      const map::Map n = pipeline::synth::true_normals(person, e, size, own);
      map::write_exr(stem + ".normal.exr", n, w);
      if (previews)
        map::write_png(stem + ".shaded.png", pipeline::shade_normals(n), 8, map::Encoding::value);
      std::fprintf(stderr, "%s.{obj,landmarks.json,normal.exr}: %zu vertices, %zu triangles\n",
                   stem.c_str(), face.mesh.positions.size(), face.mesh.triangles.size());
    }
  }
  std::fprintf(stderr, "furrow synth: wrote the faces to %s in %.1f s\n", out_dir.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  results().path(out_dir);
  return 0;
}

}  // namespace furrow::tools
