// The largest sizes furrow accepts from an input file, checked before memory is reserved for
// them (docs/cli.md "Input limits"): a tiny file that declares 10^12 vertices, a 20000^2 image
// or keyframes two billion frames apart is refused, naming the file, the field and the limit,
// instead of taking all memory. Every command's `--limits` sets them; the fuzz targets lower
// them the same way.
#pragma once

#include <cstdint>
#include <string>

namespace furrow::map {

struct InputLimits {
  // An image's width x height (EXR, PNG, JPEG): 16384^2, a 4-channel float map of 4 GB.
  std::uint64_t texels = std::uint64_t(1) << 28;
  // An image's width or height alone.
  std::uint64_t image_side = std::uint64_t(1) << 16;
  // A mesh's vertices, and its faces (each alone): a 1M-triangle scan is 2^20.
  std::uint64_t mesh_elements = std::uint64_t(1) << 27;
  // One header attribute of an EXR file (a string, a list of channels, a preview image).
  std::uint64_t attribute_bytes = std::uint64_t(1) << 24;
  // The frames a sequence spans (keyframes, a frame range): 2^22 is 19 hours at 60 fps.
  std::uint64_t frames = std::uint64_t(1) << 22;
};

// The limits in force (the defaults above until set).
InputLimits input_limits();
void set_input_limits(const InputLimits& limits);

// "texels=1e8,frames=100000": the named limits changed from `base`, each a positive integer
// (1e8 style allowed). Throws UsageError naming the entry and the names there are.
InputLimits parse_input_limits(const std::string& text, InputLimits base = input_limits());

// "NAME=VALUE" of every limit, comma separated, for messages and --help.
std::string to_string(const InputLimits& limits);

// Throws InputError "fn: 'path': FIELD is VALUE, above the limit of LIMIT (--limits NAME=...)"
// when value > limit.
void check_limit(const char* fn, const std::string& path, const std::string& field,
                 std::uint64_t value, std::uint64_t limit, const char* limit_name);

}  // namespace furrow::map
