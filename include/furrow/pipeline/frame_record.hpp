// A frame's record: written beside a frame's files once they are all in place (frame.NNNN.json,
// docs/jobs.md "Resuming"), it lists each file with its size and SHA-256, the weights the frame
// used and a fingerprint of the settings that made it. A rerun makes again only the frames whose
// record is missing, names other settings, or no longer matches its files; the weights of a take
// are gathered from the records into weights.csv once every frame has one, so chunks of a take
// made by different processes never overwrite each other.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "furrow/pipeline/sequence.hpp"

namespace furrow::pipeline {

struct FrameRecord {
  int frame = 0;
  std::string settings;              // the fingerprint of what made it (frame_settings)
  double seconds = 0;                // the time its compute and writing took
  std::vector<std::string> names;    // the expressions
  std::vector<float> weights;        // per expression
  std::vector<std::string> regions;  // per region, per expression (Sequence::region_weights)
  std::vector<std::vector<float>> region_weights;
  struct File {
    std::string name;  // in the frame's folder
    std::uint64_t bytes = 0;
    std::string sha256;
  };
  std::vector<File> files;
};

// dir/frame.NNNN.json (frame_file_stem's numbering).
std::string frame_record_path(const std::string& dir, int frame);

// The files (paths in `dir`) hashed into `record.files`, then the record written atomically.
void write_frame_record(const std::string& dir, FrameRecord record,
                        const std::vector<std::string>& files);

// The record of `frame` in `dir`; false when there is none or it cannot be read as one.
bool read_frame_record(const std::string& dir, int frame, FrameRecord& record);

enum class FrameState {
  missing,         // no record: never made, or killed before its record
  other_settings,  // made, but with other settings or weights than these
  damaged,         // a file of its record is gone, of another size or another hash
  complete,        // every file there, whole, made with these settings
};
struct FrameCheck {
  FrameState state = FrameState::missing;
  std::string why;  // for damaged and other_settings: which file or what differs
};
// `hash_files`: the files' hashes compared too (resuming), not only their sizes (a status).
FrameCheck check_frame(const std::string& dir, int frame, const std::string& settings,
                       bool hash_files = true);

// The fingerprint of one frame: the take's settings (the setup, the transfer and output
// options) and the frame's own weights; `extra` what else makes it (a capture frame's mesh).
std::string frame_settings(const std::string& take_settings, const Sequence& s, std::size_t i,
                           const std::string& extra = {});

// weights.csv in `dir` from the records of `frames` (the take's, every one with a record);
// false, writing nothing, when a record is missing.
bool gather_weights(const std::string& dir, const std::vector<int>& frames);

}  // namespace furrow::pipeline
