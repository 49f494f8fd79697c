#include "furrow/pipeline/batch.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "../json_known_keys.hpp"
#include "furrow/error.hpp"
#include "furrow/map/input_file.hpp"
#include "furrow/map/input_limits.hpp"
#include "furrow/pipeline/names.hpp"
#include "furrow/pipeline/run_job.hpp"
#include "furrow/pipeline/sequence.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr std::size_t k_max_takes = 100000;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw InputError("'" + path + "': " + what);
}

}  // namespace

Manifest read_manifest(const std::string& path) {
  const std::string why = map::open_input_file_why(path);
  std::ifstream in(path);
  if (!why.empty() || !in)
    throw InputError("cannot open the manifest '" + path + "'" + (why.empty() ? "" : ": " + why));
  json root;
  try {
    root = furrow::detail::parse_json_keys_once<json>(in);
  } catch (const json::exception& e) {
    fail(path, std::string("is not JSON (") + e.what() + ")");
  }
  if (!root.is_object()) fail(path, "is not a JSON object");
  if (const auto u =
          furrow::detail::unknown_key(root, {"comment", "cache", "chunks", "defaults", "takes"}))
    fail(path, "\"" + u->key + "\" is not a known key (" + u->known + ")");
  const fs::path dir = fs::path(path).parent_path();
  const auto resolve = [&](const std::string& p) {
    return (fs::path(p).is_absolute() ? fs::path(p) : dir / p).lexically_normal().string();
  };
  Manifest m;
  m.file = path;
  if (root.contains("cache")) {
    const json& c = root["cache"];
    if (!c.is_object()) fail(path, "cache is not an object ({\"folder\": ..., \"max_gb\": ...})");
    if (const auto u = furrow::detail::unknown_key(c, {"folder", "max_gb"}))
      fail(path, "cache." + u->key + " is not a known key (" + u->known + ")");
    if (c.contains("folder")) {
      if (!c["folder"].is_string() || c["folder"].get<std::string>().empty())
        fail(path, "cache.folder is " + c["folder"].dump() + ", expected a folder");
      m.cache_folder = resolve(c["folder"].get<std::string>());
    }
    if (c.contains("max_gb")) {
      if (!c["max_gb"].is_number() || !(c["max_gb"].get<double>() > 0) ||
          c["max_gb"].get<double>() > 1e9)
        fail(path, "cache.max_gb is " + c["max_gb"].dump() + ", expected a size above 0");
      m.cache_max_gb = c["max_gb"].get<double>();
    }
  }
  if (root.contains("chunks")) {
    const json& c = root["chunks"];
    if (!c.is_number_integer() || c.get<long long>() < 1 || c.get<long long>() > 1000000)
      fail(path, "chunks is " + c.dump() + ", expected a whole number from 1 to 1000000");
    m.chunks = int(c.get<long long>());
  }
  std::string defaults;
  if (root.contains("defaults")) {
    if (!root["defaults"].is_object()) fail(path, "defaults is not an object of job keys");
    defaults = root["defaults"].dump();
  }
  if (!root.contains("takes") || !root["takes"].is_array() || root["takes"].empty())
    fail(path, "takes is missing or empty, expected a list of takes");
  if (root["takes"].size() > k_max_takes)
    fail(path, "has " + std::to_string(root["takes"].size()) + " takes, at most " +
                   std::to_string(k_max_takes) + " expected");
  std::map<std::string, std::pair<std::string, std::string>>
      frames_folders;  // resolved -> take, as written
  std::set<std::string> names;
  std::size_t index = 0;
  for (const json& t : root["takes"]) {
    const std::string where = "takes[" + std::to_string(index++) + "]";
    if (!t.is_object()) fail(path, where + " is not an object");
    if (!t.contains("name") || !t["name"].is_string())
      fail(path, where + ".name is missing, expected the take's name");
    const std::string name = t["name"].get<std::string>();
    if (const std::string why = unsafe_name_reason(name); !why.empty())
      fail(path, where + ".name is '" + name + "': " + why);
    if (!names.insert(name).second) fail(path, where + ".name '" + name + "' is given twice");
    std::vector<JobLayer> layers;
    json own = t;
    own.erase("name");
    if (t.contains("job")) {
      if (!t["job"].is_string())
        fail(path, where + ".job is " + t["job"].dump() + ", expected a job file");
      const std::string job_path = resolve(t["job"].get<std::string>());
      const std::string why = map::open_input_file_why(job_path);
      std::ifstream jf(job_path);
      if (!why.empty() || !jf)
        fail(path, where + ".job names '" + job_path + "', which cannot be opened" +
                       (why.empty() ? "" : ": " + why));
      layers.push_back({std::string(std::istreambuf_iterator<char>(jf), {}),
                        fs::path(job_path).parent_path().string(), job_path});
      own.erase("job");
    }
    if (!defaults.empty()) layers.push_back({defaults, dir.string(), path + " (defaults)"});
    layers.push_back({own.dump(), dir.string(), path + " (take " + name + ")"});
    Take take;
    take.name = name;
    take.job = read_job_layers(layers, path + ": take " + name);
    take.job.command = "batch";
    const std::string frames_folder =
        (fs::path(take.job.output_folder) / take.job.frames_subfolder).lexically_normal().string();
    // One folder by two names (a symbolic link, a link above it) is one folder: its path with
    // the links of the part that exists resolved.
    std::error_code ec;
    std::string resolved = fs::weakly_canonical(fs::absolute(frames_folder), ec).string();
    if (ec) resolved = frames_folder;
    const auto [it, fresh] = frames_folders.emplace(resolved, std::pair{name, frames_folder});
    if (!fresh)
      fail(path, "takes '" + it->second.first + "' and '" + name + "' both write '" +
                     frames_folder + "'" +
                     (it->second.second == frames_folder
                          ? ""
                          : " (as '" + it->second.second + "', the same folder)") +
                     "; expected an output folder per take");
    m.takes.push_back(std::move(take));
  }
  return m;
}

std::vector<int> take_frames(const Job& job) {
  if (!job.sequence.capture.empty()) {
    const auto frames =
        job.sequence.frames.empty()
            ? frames_on_disk(job.sequence.capture)
            : parse_frame_range(job.sequence.frames, setting_named(job, "frames", "--frames"));
    if (frames.empty())
      throw InputError(setting_named(job, "sequence.capture", "--capture") +
                       ": no capture frames match \"" + job.sequence.capture + "\"");
    return frames;
  }
  TransferSetup names_only;
  names_only.names = job.names();
  return job_sequence(job, names_only).sequence.frames;
}

std::vector<ChunkPart> chunk_parts(const std::vector<std::size_t>& frames_per_take,
                                   std::size_t chunk, std::size_t chunks) {
  if (chunks == 0 || chunk >= chunks)
    throw UsageError("chunk " + std::to_string(chunk) + " of " + std::to_string(chunks) +
                     ": expected a chunk from 0 to " + std::to_string(chunks) + " - 1");
  std::size_t total = 0;
  for (std::size_t n : frames_per_take) total += n;
  // [begin, end) of the take-major list of every frame: floor(total * c / chunks), as
  // q * c + floor(r * c / chunks) with total = q * chunks + r, so that nothing overflows.
  const std::size_t q = total / chunks, r = total % chunks;
  const auto bound = [&](std::size_t c) { return q * c + r * c / chunks; };
  const std::size_t begin = bound(chunk), end = bound(chunk + 1);
  std::vector<ChunkPart> parts;
  std::size_t first = 0;  // the take's first frame in the list
  for (std::size_t t = 0; t < frames_per_take.size(); ++t) {
    const std::size_t last = first + frames_per_take[t];
    ChunkPart part{t, {}};
    for (std::size_t g = std::max(begin, first); g < std::min(end, last); ++g)
      part.indices.push_back(g - first);
    if (!part.indices.empty()) parts.push_back(std::move(part));
    first = last;
  }
  return parts;
}

}  // namespace furrow::pipeline
