#include <chrono>
#include <cstdio>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/mesh/mesh_io.hpp"
#include "furrow/mesh/smooth.hpp"
#include "results.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

// furrow smooth: a detailed face -> its coarse shape (mean curvature flow, borders held).
int cmd_smooth(const Args& args) {
  po::options_description options("furrow smooth");
  std::string input, output;
  double time = 1e-4;
  int iterations = 10;
  options.add_options()                                                                         //
      ("input", po::value(&input)->required(), "the mesh (OBJ, PLY, OFF, GLB)")                 //
      ("output,o", po::value(&output)->required(), "the smoothed mesh (OBJ, the input's UVs)")  //
      ("time", po::value(&time)->default_value(time, shown(time)),
       "flow step per iteration, in squared mesh units (more smooths more)")  //
      ("iterations", po::value(&iterations)->default_value(iterations, shown(iterations)),
       "flow steps");
  po::positional_options_description pos;
  pos.add("input", 1);
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm,
                  "furrow smooth MESH -o OUT.obj [--time T] [--iterations N]",
                  "furrow smooth jerry/bs_smile.obj -o smile.coarse.obj --time 1e-4"))
    return 0;
  require_output_extension(output, ".obj", "OBJ");
  if (!(time > 0) || iterations < 1) throw UsageError("--time must be > 0 and --iterations >= 1");
  const auto start = std::chrono::steady_clock::now();
  mesh::Mesh m = mesh::read_mesh(input);
  m.positions = mesh::smooth_shape(m, time, iterations, "'" + input + "'");
  m.normals.clear();
  m.triangle_normals.clear();
  mesh::write_obj(output, m,
                  "furrow smooth: " + input + " (time " + number_text(time) + ", " +
                      std::to_string(iterations) + " iterations)");
  results().path(output);
  std::fprintf(stderr, "%s: %s smoothed (%zu vertices) in %.1f s\n", output.c_str(), input.c_str(),
               m.positions.size(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return 0;
}

}  // namespace furrow::tools
