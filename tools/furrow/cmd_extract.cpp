#include <filesystem>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/map/image_io.hpp"
#include "furrow/pipeline/extract.hpp"
#include "schedule_options.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

namespace {

std::vector<float> parse_sigmas(const std::string& text) {
  std::vector<float> out;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stof(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError("furrow extract: --sigmas \"" + text +
                       "\" is not a comma-separated list of numbers, e.g. 2,8,32");
    }
  }
  return out;
}

// NAME=FILE
std::pair<std::string, std::string> parse_named(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw UsageError("furrow extract: --expression \"" + text + "\" is not NAME=FILE");
  const std::string name = text.substr(0, eq);
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-')
      throw UsageError("furrow extract: expression name \"" + name +
                       "\" may hold only letters, digits, _ and -");
  return {name, text.substr(eq + 1)};
}

}  // namespace

int cmd_extract(const Args& args) {
  po::options_description options("furrow extract");
  std::string neutral, mask, out_dir = ".", sigmas, form = "frame";
  std::vector<std::string> expressions;
  float threshold = 0.5f;
  DeviceOptions dev;
  options.add_options()                                                                          //
      ("neutral", po::value(&neutral)->required(), "the neutral's normal map (EXR, PNG, JPEG)")  //
      ("expression,e", po::value(&expressions)->required(),
       "NAME=FILE, an expression's normal map (repeat for several)")               //
      ("mask", po::value(&mask), "support mask, 1 channel, > 0.5 on the surface")  //
      ("out,o", po::value(&out_dir)->default_value(out_dir), "output folder")      //
      ("sigmas", po::value(&sigmas),
       "blur sigmas in texels, e.g. 2,8,32 (default scales with size)")                //
      ("form", po::value(&form)->default_value(form), "cancel form: object or frame")  //
      ("threshold", po::value(&threshold)->default_value(threshold),
       "confidence below which a scale carries no detail");
  dev.add_to(options);
  po::variables_map vm;
  if (!parse_args(args, options, {}, vm, "furrow extract --neutral FILE -e NAME=FILE... [options]",
                  "furrow extract --neutral neutral.exr -e smile=smile.exr -e brows=brows.exr "
                  "--mask support.png -o details/"))
    return 0;

  pipeline::ExtractOptions opt;
  opt.sigmas = sigmas.empty() ? std::vector<float>{} : parse_sigmas(sigmas);
  opt.form = ops::parse_cancel_form(form);
  opt.confidence_threshold = threshold;
  opt.numerics = dev.numerics();
  opt.schedule = dev.schedule;
  std::vector<std::pair<std::string, std::string>> named;
  for (const auto& e : expressions) named.push_back(parse_named(e));
  if (!std::filesystem::is_directory(out_dir))
    throw UsageError("furrow extract: output folder " + out_dir + " does not exist");

  dev.open();
  auto& rt = dev.runtime();
  ops::Target target(dev.executor());
  const map::Map neutral_map = map::read_image(neutral, map::Encoding::normal);
  map::Map mask_map;
  if (!mask.empty()) mask_map = map::read_image(mask);
  const map::Map* support = mask.empty() ? nullptr : &mask_map;
  if (support &&
      (support->width() != neutral_map.width() || support->height() != neutral_map.height()))
    throw InputError("furrow extract: mask " + mask + " is " + std::to_string(support->width()) +
                     "x" + std::to_string(support->height()) + " but the neutral " + neutral +
                     " is " + std::to_string(neutral_map.width()) + "x" +
                     std::to_string(neutral_map.height()) + "; expected the same size");
  std::cerr << "extract: " << neutral << " (" << neutral_map.width() << "x" << neutral_map.height()
            << ") on " << rt.info().name << "\n";
  const auto n0 = pipeline::build_scales(target, neutral_map, support, opt);
  if (n0.bad_normals)
    std::cerr << "warning: " << neutral << ": " << n0.bad_normals
              << " NaN, infinite or zero-length normals treated as masked\n";
  for (const auto& [name, file] : named) {
    std::cerr << "extract: " << name << " from " << file << "\n";
    const map::Map m = map::read_image(file, map::Encoding::normal);
    if (m.width() != neutral_map.width() || m.height() != neutral_map.height())
      throw InputError("furrow extract: " + file + " is " + std::to_string(m.width()) + "x" +
                       std::to_string(m.height()) + " but the neutral " + neutral + " is " +
                       std::to_string(neutral_map.width()) + "x" +
                       std::to_string(neutral_map.height()) + "; expected the same size");
    const auto ni = pipeline::build_scales(target, m, support, opt);
    if (ni.bad_normals)
      std::cerr << "warning: " << file << ": " << ni.bad_normals
                << " NaN, infinite or zero-length normals treated as masked\n";
    const std::string out = (std::filesystem::path(out_dir) / ("detail_" + name + ".exr")).string();
    pipeline::extract_expression_to_file(target, n0, ni, opt, out,
                                         {{"furrow.command", "extract"},
                                          {"furrow.expression", name},
                                          {"furrow.neutral", neutral},
                                          {"furrow.source", file}});
    std::cout << out << "\n";
  }
  dev.finish();
  return 0;
}

}  // namespace furrow::tools
