// --cache, --cache-gb and --no-cache, as `furrow run` and `furrow batch` share them
// (docs/jobs.md "The setup cache").
#pragma once

#include <boost/program_options.hpp>
#include <cstdlib>
#include <string>

#include "furrow/error.hpp"
#include "furrow/pipeline/setup_cache.hpp"

namespace furrow::tools {

struct CacheOptions {
  std::string folder;
  double gb = 0;  // 0: not given
  bool none = false;

  // `folder_default` says in the help where the folder is when --cache is not given.
  void add_to(boost::program_options::options_description& options,
              const std::string& folder_default) {
    options.add_options()("cache", boost::program_options::value(&folder),
                          ("the setup cache's folder (default " + folder_default +
                           "): the examples' details, the faces' placements and the transferred "
                           "shapes are read from it where it has them")
                              .c_str())  //
        ("cache-gb", boost::program_options::value(&gb),
         "the setup cache's size cap in GB (default 20, or a manifest's cache.max_gb)")  //
        ("no-cache", boost::program_options::bool_switch(&none), "no setup cache");
  }

  // The cache to use: --cache, else `fallback` (empty: none); no folder with --no-cache. The
  // cap: --cache-gb, else `fallback_gb` (0: the default).
  pipeline::SetupCacheOptions resolved(const std::string& fallback, double fallback_gb) const {
    const double cap = gb > 0            ? gb
                       : fallback_gb > 0 ? fallback_gb
                                         : double(pipeline::k_default_cache_bytes) / 1e9;
    if (gb < 0 || !(cap > 0) || cap > 1e9)
      throw UsageError("--cache-gb " + std::to_string(gb) + ": expected a size above 0 GB");
    pipeline::SetupCacheOptions o;
    if (!none) o.folder = folder.empty() ? fallback : folder;
    o.max_bytes = std::uint64_t(cap * 1e9);
    return o;
  }
};

// $FURROW_CACHE, or empty.
inline std::string cache_from_environment() {
  const char* c = std::getenv("FURROW_CACHE");
  return c ? c : "";
}

}  // namespace furrow::tools
