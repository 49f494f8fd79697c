#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/map/content_check.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/pipeline/detail_file.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/preview.hpp"
#include "results.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

// furrow preview: a normal map -> shaded PNG; a detail file -> one heat map per scale.
int cmd_preview(const Args& args) {
  po::options_description options("furrow preview");
  std::string input, output;
  float max_degrees = 0;
  options.add_options()  //
      ("input", po::value(&input)->required(),
       "a normal map (EXR, PNG) or a detail file (furrow extract)")  //
      ("output,o", po::value(&output)->required(),
       "PNG to write (a detail file: OUTPUT with _s1, _s2, ... before .png)")  //
      ("max-degrees", po::value(&max_degrees)->default_value(0, shown(0)),
       "detail heat maps: the angle drawn at the top of the ramp (0: the 99th percentile)");
  po::positional_options_description pos;
  pos.add("input", 1);
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow preview INPUT -o OUT.png [--max-degrees D]",
                  "furrow preview out/normal.exr -o shaded.png"))
    return 0;
  require_output_extension(output, ".png", "PNG");
  if (!(max_degrees >= 0))
    throw UsageError("--max-degrees " + shown(max_degrees) +
                     ": expected 0 (the 99th percentile) or an angle above 0");
  const bool exr = map::detect_format(input) == map::FileFormat::exr;
  const auto layers = exr ? map::list_exr_layers(input) : std::vector<std::string>{};
  if (pipeline::is_detail_file(layers)) {
    const auto d = pipeline::read_detail_maps(input);
    float top = max_degrees;
    std::vector<const map::Map*> all;
    for (const auto& q : d.details) all.push_back(&q);
    if (!(top > 0)) top = std::max(0.1f, pipeline::angle_percentile(all, 99.0));
    const std::filesystem::path out(output);
    for (std::size_t s = 0; s < d.details.size(); ++s) {
      const auto path =
          (out.parent_path() / (out.stem().string() + "_s" + std::to_string(s + 1) + ".png"))
              .string();
      map::write_png(path, pipeline::angle_heat(d.details[s], top), 8, map::Encoding::value);
      std::fprintf(stderr, "%s: scale %zu (sigma %g texels), 0 to %.2f deg\n", path.c_str(), s + 1,
                   double(d.sigmas[s]), double(top));
      results().path(path);
    }
    return 0;
  }
  const map::Map n = map::read_image(input, exr ? map::Encoding::value : map::Encoding::normal);
  if (n.channels() < 3)
    throw InputError("'" + input + "' has " + std::to_string(n.channels()) +
                     " channel(s); expected a normal map (3 or 4) or a detail file");
  map::require_unit_normals(n, input);  // a picture shaded as normals would pass for one
  map::write_png(output, pipeline::shade_normals(n), 8, map::Encoding::value);
  std::fprintf(stderr, "%s: %s shaded under a light from the upper left front\n", output.c_str(),
               input.c_str());
  results().path(output);
  return 0;
}

}  // namespace furrow::tools
