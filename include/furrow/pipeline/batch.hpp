// A batch (docs/jobs.md "Batches"): many takes from one manifest, their frames split into
// chunks that separate processes (a Slurm job array's tasks, or `furrow batch --jobs`) make,
// sharing one setup per distinct examples and target through the setup cache.
//
// A manifest:
//   {"cache": {"folder": "cache", "max_gb": 20}, "chunks": 4,
//    "defaults": {... job keys for every take ...},
//    "takes": [{"name": "smile", "job": "jerry.json", "frames": "1-48",
//               "output": {"folder": "out/smile"}}, ...]}
// A take is a job (pipeline/job.hpp): its job file if it names one, the manifest's defaults
// merged over it, then the take's own keys (read_job_layers), every path relative to the file
// it is written in.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "furrow/pipeline/job.hpp"

namespace furrow::pipeline {

struct Take {
  std::string name;  // a safe name (pipeline/names.hpp), unique in the manifest
  Job job;
};

struct Manifest {
  std::string file;
  std::string cache_folder;  // resolved; empty: the command line's default
  double cache_max_gb = 0;   // 0: the default
  int chunks = 0;            // 0: not given (the command line says)
  std::vector<Take> takes;
};

// Reads and validates a manifest and every take's job; InputError naming the manifest, the
// take and the key. Two takes may not write one frames folder.
Manifest read_manifest(const std::string& path);

// The frame numbers of a job's take, in order, without its setup: a capture's from its range or
// the files on disk, the others' from their source (keyframes, curves, weights) as
// job_sequence reads it.
std::vector<int> take_frames(const Job& job);

// A take's part of one chunk: the indices into its frames (take_frames) that the chunk makes.
struct ChunkPart {
  std::size_t take = 0;
  std::vector<std::size_t> indices;
};
// Chunk `chunk` of `chunks` (0-based): every take's frames in manifest order, cut into `chunks`
// runs as equal as whole frames allow, the run numbered `chunk`. Fixed by the frame counts and
// `chunks` alone, so that a chunk made again (a resubmitted array index) is the same frames.
std::vector<ChunkPart> chunk_parts(const std::vector<std::size_t>& frames_per_take,
                                   std::size_t chunk, std::size_t chunks);

}  // namespace furrow::pipeline
