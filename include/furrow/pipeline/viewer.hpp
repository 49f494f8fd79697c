// The browser viewer of an export (furrow view): a page (web/viewer/) and the three.js modules it
// imports, embedded in furrow at build time from web/'s npm packages, written beside the pack
// with the proxies it shows (at most 1024 texels: the pack's maps and furrow's exact per-frame
// maps, 8-bit PNG) and viewer.json, so that it needs no network.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "furrow/map/map.hpp"
#include "furrow/pipeline/engine_pack.hpp"
#include "furrow/pipeline/sequence.hpp"

namespace furrow::pipeline {

// The page, its script and three.js's modules by their path in the viewer's folder; empty where
// furrow was built without web/'s packages (tools/install.sh installs them).
const std::vector<std::pair<std::string, std::string>>& viewer_files();

// Writes `dir`/viewer/ for the pack in `dir` (write_engine_pack): the page, viewer.json and the
// proxies; `exact` holds furrow's exact frame (exact_tangent_space) by frame number, the frames
// the viewer's timeline shows. Returns the files written; none (and `why` says so) where furrow
// has no viewer files.
std::vector<std::string> write_viewer(const std::string& dir, const EnginePack& pack,
                                      const Sequence& sequence,
                                      const std::map<int, map::Map>& exact,
                                      const std::string& target_name, std::string& why);

}  // namespace furrow::pipeline
