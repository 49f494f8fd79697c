// OpenEXR's compression codecs, by the names the command line and the job files use.
#pragma once

#include <string>

namespace furrow::map {

enum class ExrCompression { none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab };
const char* to_string(ExrCompression c);
// Parses the lower-case names above; throws UsageError naming the value otherwise.
ExrCompression parse_exr_compression(const std::string& text);
// True when the codec reproduces half and float values exactly.
bool is_lossless(ExrCompression c);

}  // namespace furrow::map
