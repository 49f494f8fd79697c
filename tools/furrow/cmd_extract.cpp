#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/pipeline/detail_file.hpp"
#include "furrow/pipeline/extract.hpp"
#include "furrow/pipeline/extract_files.hpp"
#include "named_args.hpp"
#include "progress.hpp"
#include "results.hpp"
#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_extract(const Args& args) {
  po::options_description options("furrow extract");
  std::string neutral, mask, out_dir = ".", sigmas, form = "frame", file_precision = "half",
                             compression = "rle";
  int zip_level = 1;
  std::vector<std::string> expressions;
  float threshold = 0.5f;
  int band_rows = 0, bands_in_flight = 2;
  DeviceOptions dev;
  options.add_options()  //
      ("neutral-map", po::value(&neutral)->required(),
       "the neutral's normal map (EXR, PNG, JPEG)")  //
      ("expression-map,m", po::value(&expressions)->required(),
       "NAME=FILE, an expression's normal map (repeat for several)")                              //
      ("mask", po::value(&mask), "support mask, 1 channel, > 0.5 on the surface")                 //
      ("output,o", po::value(&out_dir)->default_value(out_dir, shown(out_dir)), "output folder")  //
      ("sigmas", po::value(&sigmas),
       "blur sigmas in texels, e.g. 4,16,64 (default: 4, 16, 64 at 4096, scaled with the size)")  //
      ("form", po::value(&form)->default_value(form, shown(form)),
       "cancel form: object or frame")  //
      ("threshold", po::value(&threshold)->default_value(threshold, shown(threshold)),
       "confidence below which a scale carries no detail")  //
      ("band-rows", po::value(&band_rows),
       "rows per band of work (default: about tile-size^2 texels, a multiple of 64)")  //
      ("bands-in-flight",
       po::value(&bands_in_flight)->default_value(bands_in_flight, shown(bands_in_flight)),
       "bands processed at once; host memory grows with it")  //
      ("file-precision",
       po::value(&file_precision)->default_value(file_precision, shown(file_precision)),
       "the detail files' channels: half (within the stated bound of float, README \"Detail "
       "files\") or float")  //
      ("compression", po::value(&compression)->default_value(compression, shown(compression)),
       "the detail files' codec, lossless: rle (fastest to write and read for its size, README "
       "\"Detail files\"), zip (smallest), zips, piz, none (pxr24 too for half)")  //
      ("zip-level", po::value(&zip_level)->default_value(zip_level, shown(zip_level)),
       "zlib's level for zip and zips, 1 (fastest) to 9 (smallest)");
  dev.add_to(options);
  po::variables_map vm;
  if (!parse_args(args, options, {}, vm,
                  "furrow extract --neutral-map FILE -m NAME=FILE... [options]",
                  "furrow extract --neutral-map neutral.exr -m smile=smile.exr -m brows=brows.exr "
                  "--mask support.png -o details/"))
    return 0;

  pipeline::ExtractOptions opt;
  opt.sigmas = sigmas.empty() ? std::vector<float>{} : parse_numbers(sigmas, "--sigmas");
  opt.form = ops::parse_cancel_form(form);
  // A confidence c_s is in 0..1: a threshold above 1 would leave every scale without detail.
  if (!(threshold >= 0 && threshold <= 1))
    throw UsageError("--threshold " + shown(threshold) +
                     ": expected a confidence from 0 to 1 (below it a scale carries no detail)");
  opt.confidence_threshold = threshold;
  opt.file_precision = map::parse_precision(file_precision);
  opt.file_compression = map::parse_exr_compression(compression);
  if (zip_level < 1 || zip_level > 9)
    throw UsageError("--zip-level " + std::to_string(zip_level) + ": expected 1 to 9");
  opt.file_zip_level = zip_level;
  pipeline::check_detail_codec(opt);  // a lossy codec is refused before any work
  std::vector<std::pair<std::string, std::string>> named;
  for (const auto& e : expressions) {
    named.push_back(parse_named(e, "--expression-map"));
    // One detail file a name: a second would replace the first's.
    for (std::size_t i = 0; i + 1 < named.size(); ++i)
      if (named[i].first == named.back().first)
        throw UsageError("--expression-map names '" + named.back().first + "' twice");
  }
  if (band_rows < 0)
    throw UsageError("--band-rows " + std::to_string(band_rows) + ": expected 0 (auto) or more");
  if (bands_in_flight < 1)
    throw UsageError("--bands-in-flight " + std::to_string(bands_in_flight) +
                     ": expected 1 or more");

  dev.open();
  opt.numerics = dev.numerics();
  opt.schedule = dev.schedule();
  pipeline::ExtractFiles job;
  job.neutral = neutral;
  job.expressions = named;
  job.mask = mask;
  job.out_dir = out_dir;
  job.band_rows = band_rows;
  job.bands_in_flight = bands_in_flight;
  job.attributes = {{"furrow.command", "extract"}};
  const auto progress = stderr_progress("extract");
  job.progress = [&](int done, int total) {
    progress(std::size_t(done), std::size_t(total), "band " + std::to_string(done));
  };
  stderr_log("extract")(neutral + " and " + std::to_string(named.size()) + " expression(s) on " +
                        dev.runtime().info().name);
  const auto report = pipeline::extract_files(ops::Target(dev.executor()), job, opt);
  // NaN or infinite normals are a damaged map; zero-length ones are where a map without a mask
  // has no surface (a bake's), worth a word only on the mask given.
  const auto log = stderr_log("extract");
  for (const auto& [file, bad] : report.bad_normals) {
    if (bad.non_finite)
      log("warning: " + file + ": " + std::to_string(bad.non_finite) +
          " NaN or infinite normals, treated as masked (no detail there)");
    if (bad.zero && !mask.empty())
      log("warning: " + file + ": " + std::to_string(bad.zero) +
          " zero-length normals on the mask, treated as masked (no detail there)");
  }
  for (const auto& out : report.outputs) results().path(out);
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
