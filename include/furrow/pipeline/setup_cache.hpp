// The setup cache (docs/jobs.md "The setup cache"): what a job derives from its examples (their
// detail files and the neutral's correspondence), from its target (its correspondence, and
// landmarks placed by ICP) and from both (the expressions' shapes transferred onto the target),
// kept in a folder as artifacts named by their fingerprints (pipeline/job_fingerprint.hpp) and
// reused by every later run, take and chunk whose fingerprints are the same, on this machine or
// another sharing the folder.
//
// An artifact is made in a uniquely named temporary folder and renamed into place whole, so
// correctness never rests on a lock: two processes that make one at once make the same bytes,
// and the second rename finds the first's in place. A lock file (host, pid, start time) beside
// it only spares the duplicate work; a lock whose process is gone (this host) or that is older
// than k_stale_lock_hours (any host) is broken. The cache is held under a size by removing the
// artifacts used longest ago (`furrow cache --prune`, and after every artifact made).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "furrow/mesh/mesh.hpp"
#include "furrow/pipeline/callbacks.hpp"
#include "furrow/pipeline/job.hpp"

namespace furrow::pipeline {

constexpr double k_stale_lock_hours = 6;
constexpr std::uint64_t k_default_cache_bytes = 20'000'000'000ull;

struct SetupCacheOptions {
  std::string folder;  // empty: no cache
  std::uint64_t max_bytes = k_default_cache_bytes;
};

// The folder the command line uses when none is named: $FURROW_CACHE, else
// $XDG_CACHE_HOME/furrow, else ~/.cache/furrow.
std::string default_cache_folder();

// Uses the cache for one job: constructed before prepare_job, it rewrites the job to read the
// artifacts the cache holds (the detail files, the correspondences) and, for those it lacks,
// takes their locks; publish() after prepare_job copies what the run made (into the job's
// output folder) into the cache. The destructor releases the locks still held.
class CachedSetup {
 public:
  CachedSetup(const SetupCacheOptions& options, Job& job, const std::string& device,
              const Log& log = {}, const Cancelled& cancelled = {});
  ~CachedSetup();
  CachedSetup(const CachedSetup&) = delete;
  CachedSetup& operator=(const CachedSetup&) = delete;

  // The expressions' shapes on the target from the cache (read here), if it has them.
  std::optional<std::vector<std::vector<mesh::Vec3>>> shapes() const;

  // After prepare_job: what it made (files in the job's output folder, and `shapes`, the
  // setup's transferred shapes) into the cache where the cache lacked it.
  void publish(const std::vector<std::vector<mesh::Vec3>>& shapes);

  // The folder of the target's bindings in the cache (TransferSetup::binding_folder), made
  // here as an artifact of its own (bindings-KEY, by the target's fingerprint) the first time;
  // empty without a cache.
  std::string binding_folder() const;

  bool examples_hit() const { return m_parts[0].hit; }
  bool target_hit() const { return m_parts[1].hit; }
  bool shapes_hit() const { return m_parts[2].hit; }

 private:
  struct Part {
    std::string kind;    // "examples", "target" or "shapes"
    std::string key;     // the fingerprint's hash
    std::string folder;  // the artifact's
    std::string fingerprint;
    // Made by the run into the job's output folder: {path there, name in the artifact}.
    std::vector<std::pair<std::string, std::string>> files;
    bool cacheable = false, hit = false;
    std::string lock;  // held while this process makes it
  };
  SetupCacheOptions m_options;
  Log m_log;
  Part m_parts[3];
  std::string m_target_key;  // the target's fingerprint hashed, for its bindings
};

struct CacheArtifact {
  std::string kind, key, folder;
  std::uint64_t bytes = 0;
  double days_since_use = 0;
};
// The artifacts in a cache folder, used most recently first.
std::vector<CacheArtifact> list_cache(const std::string& folder);

struct PruneResult {
  std::size_t removed = 0, kept = 0;
  std::uint64_t freed_bytes = 0, kept_bytes = 0;
  std::size_t temporaries = 0, stale_locks = 0;
};
// Removes the artifacts used longest ago until the rest fit `max_bytes`, and the temporaries
// and stale locks of dead processes.
PruneResult prune_cache(const std::string& folder, std::uint64_t max_bytes);

}  // namespace furrow::pipeline
