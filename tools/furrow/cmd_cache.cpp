// furrow cache: the setup cache's artifacts (pipeline/setup_cache.hpp), and --prune to hold it
// under its size cap.
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/pipeline/setup_cache.hpp"
#include "results.hpp"

namespace furrow::tools {
namespace po = boost::program_options;

int cmd_cache(const Args& args) {
  po::options_description options("furrow cache");
  std::string folder;
  bool prune = false;
  double max_gb = double(pipeline::k_default_cache_bytes) / 1e9;
  options.add_options()("cache", po::value(&folder),
                        "the cache's folder (default $FURROW_CACHE, else ~/.cache/furrow)")  //
      ("prune", po::bool_switch(&prune),
       "remove the artifacts used longest ago until the rest fit --max-gb, and what killed "
       "runs left (temporaries, stale locks)")  //
      ("max-gb", po::value(&max_gb)->default_value(max_gb, shown(max_gb)),
       "the size to prune to, in GB");
  po::positional_options_description pos;
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow cache [--cache DIR] [--prune [--max-gb G]]",
                  "furrow cache --cache /shared/furrow-cache --prune --max-gb 100"))
    return 0;
  if (!(max_gb >= 0) || max_gb > 1e9)
    throw UsageError("--max-gb " + number_text(max_gb) + ": expected a size of 0 GB or more");
  if (!vm["max-gb"].defaulted() && !prune)
    throw UsageError("--max-gb goes with --prune (the listing prunes nothing)");
  if (folder.empty()) folder = pipeline::default_cache_folder();
  {
    // A folder not made yet is an empty cache; a file there is none.
    std::error_code ec;
    if (std::filesystem::exists(folder, ec) && !std::filesystem::is_directory(folder, ec))
      throw InputError("--cache '" + folder +
                       "' is not a folder; expected the setup cache's folder (docs/jobs.md)");
    // Said, so that a mistyped folder is not taken for an empty cache unawares.
    if (!std::filesystem::exists(folder, ec))
      std::fprintf(stderr, "furrow cache: %s does not exist (yet): an empty cache\n",
                   folder.c_str());
  }
  if (prune) {
    const auto r = pipeline::prune_cache(folder, std::uint64_t(max_gb * 1e9));
    std::fprintf(stderr,
                 "furrow cache: %s: %zu artifact(s) removed (%.1f MB), %zu kept (%.1f MB); %zu "
                 "temporaries and %zu stale lock(s) removed\n",
                 folder.c_str(), r.removed, double(r.freed_bytes) / 1e6, r.kept,
                 double(r.kept_bytes) / 1e6, r.temporaries, r.stale_locks);
  }
  const auto list = pipeline::list_cache(folder);
  std::uint64_t total = 0;
  nlohmann::json artifacts = nlohmann::json::array();
  for (const auto& a : list) {
    std::printf("%-9s %s  %10.1f MB  used %.1f days ago\n", a.kind.c_str(), a.key.c_str(),
                double(a.bytes) / 1e6, a.days_since_use);
    total += a.bytes;
    artifacts.push_back({{"kind", a.kind},
                         {"key", a.key},
                         {"bytes", a.bytes},
                         {"days_since_use", a.days_since_use}});
  }
  std::printf("%zu artifact(s), %.1f MB in %s\n", list.size(), double(total) / 1e6, folder.c_str());
  results().set("artifacts", artifacts);
  return 0;
}

}  // namespace furrow::tools
