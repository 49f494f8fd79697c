#include "command.hpp"
#include "furrow/map/content_check.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/ops/height_to_normals.hpp"
#include "results.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_normals(const Args& args) {
  po::options_description options("furrow normals");
  std::string in, out, storage = "half";
  float strength = 8.0f;
  options.add_options()                                                                      //
      ("input", po::value(&in)->required(), "displacement map (EXR, PNG, JPEG; channel 0)")  //
      ("output,o", po::value(&out)->required(), "normal map to write (EXR)")                 //
      ("strength,s", po::value(&strength)->default_value(strength, shown(strength)),
       "height units per texel, e.g. 8 for an 8-bit map in [0, 1]")  //
      ("file-precision", po::value(&storage)->default_value(storage, shown(storage)),
       "EXR channels: half or float");
  po::positional_options_description pos;
  pos.add("input", 1);
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow normals INPUT -o OUTPUT.exr [--strength S]",
                  "furrow normals displacement.jpg -o normals.exr --strength 8"))
    return 0;
  require_output_extension(out, ".exr", "OpenEXR");
  const map::Map height = map::read_image(in);
  map::require_height_map(height, in);
  map::ExrWriteOptions w;
  w.precision = map::parse_precision(storage);
  w.attributes = {{"furrow.version", FURROW_VERSION},
                  {"furrow.command", "normals"},
                  {"furrow.source", in},
                  {"furrow.strength", number_text(strength)},
                  {"furrow.space", "tangent plane (x right, y down the rows, z out)"}};
  map::write_exr(out, ops::height_to_normals(height, strength), w);
  results().path(out);
  return 0;
}

}  // namespace furrow::tools
