// Fingerprints of a job's parts: canonical JSON of every setting that makes that part's
// results and the content hashes (SHA-256) of every file it reads, with furrow's version and
// the artifact format's. Equal fingerprints mean equal results, so the setup cache
// (pipeline/setup_cache.hpp) keys its artifacts by them, a batch shares one setup between the
// takes whose setup fingerprints agree, and a frame's record (pipeline/frame_record.hpp) names
// the take's. A path's hash is the content's, not the name's: the same file under two names is
// one input.
#pragma once

#include <string>

#include "furrow/pipeline/job.hpp"

namespace furrow::pipeline {

// The examples' details and the neutral's place in the atlas: the examples, their placement,
// the maps' size and sigmas, the extraction and the large-scale split, the feathering, the
// template; `device` where the ops run (their results may differ by a rounding between kinds).
std::string examples_fingerprint(const Job& job, const std::string& device);

// The target's place in the atlas: its mesh, smoothing, placement and the template.
std::string target_fingerprint(const Job& job);

// The whole setup a take's frames are made from (both of the above and how the details are
// held and the shapes transferred).
std::string setup_fingerprint(const Job& job, const std::string& device);

// What makes a take's frames besides their weights: the setup and the transfer and output
// options. Not the device nor its numerics: a frame made on any device is the frame within the
// ops' accuracy bound, so a take resumed on another kind of node keeps what it has, and a login
// node without the chunks' device can say (`furrow batch --status`) what is complete.
std::string take_fingerprint(const Job& job);

// The SHA-256 of a file's content, remembered per path, size and modification time for the
// process (a batch names one mesh in many takes); "" for an empty path.
std::string content_hash(const std::string& path);

}  // namespace furrow::pipeline
