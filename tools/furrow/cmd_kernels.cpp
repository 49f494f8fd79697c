#include <iostream>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/opencl/kernel_source.hpp"
#include "furrow/opencl/runtime.hpp"
#include "results.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

// Builds every embedded program once with its default options, so that a deployment can warm
// the on-disk cache (and the tests can show that a second process compiles nothing).
int cmd_kernels(const Args& args) {
  po::options_description options("furrow kernels");
  std::string device;
  options.add_options()("device,d", po::value(&device), "device selector (see furrow devices)");
  po::variables_map vm;
  if (!parse_args(args, options, {}, vm, "furrow kernels [--device SEL]",
                  "FURROW_CACHE_DIR=/tmp/furrow-cache furrow kernels --device cpu"))
    return 0;

  opencl::Runtime runtime(opencl::RuntimeOptions{device, ""});
  const auto names = opencl::embedded_kernel_names();
  for (const auto& name : names) runtime.programs().get(name);
  const auto stats = runtime.programs().stats();
  // Filling the cache is this command's one job: a cache that takes nothing is a failure.
  if (stats.not_written > 0)
    throw OutputError("the program cache '" + runtime.programs().cache_dir() + "' took " +
                      std::to_string(stats.compiled - stats.not_written) + " of the " +
                      std::to_string(stats.compiled) +
                      " programs compiled; expected a folder furrow can create and write "
                      "(FURROW_CACHE_DIR)");
  std::cerr << "device: " << runtime.info().name << "\n"
            << "cache: "
            << (runtime.programs().cache_dir().empty() ? "off" : runtime.programs().cache_dir())
            << "\n"
            << "programs: " << names.size() << ", compiled: " << stats.compiled
            << ", disk hits: " << stats.disk_hits << "\n";
  if (!runtime.programs().cache_dir().empty()) results().path(runtime.programs().cache_dir());
  return 0;
}

}  // namespace furrow::tools
