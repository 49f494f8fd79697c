#include "furrow/map/exr_compression.hpp"

#include <string>

#include "furrow/error.hpp"
#include "furrow/name_table.hpp"

namespace furrow::map {
namespace {

constexpr auto k_compression_names =
    name_table<ExrCompression>("EXR compression", {{ExrCompression::none, "none"},
                                                   {ExrCompression::rle, "rle"},
                                                   {ExrCompression::zips, "zips"},
                                                   {ExrCompression::zip, "zip"},
                                                   {ExrCompression::piz, "piz"},
                                                   {ExrCompression::pxr24, "pxr24"},
                                                   {ExrCompression::b44, "b44"},
                                                   {ExrCompression::b44a, "b44a"},
                                                   {ExrCompression::dwaa, "dwaa"},
                                                   {ExrCompression::dwab, "dwab"}});

}  // namespace

const char* to_string(ExrCompression c) {
  return k_compression_names.name(c);
}

ExrCompression parse_exr_compression(const std::string& text) {
  return k_compression_names.parse<UsageError>(text, "map::parse_exr_compression()");
}

bool is_lossless(ExrCompression c) {
  switch (c) {
    case ExrCompression::none:
    case ExrCompression::rle:
    case ExrCompression::zips:
    case ExrCompression::zip:
    case ExrCompression::piz:
      return true;
    default:
      // pxr24 rounds float to 24 bits; b44 and dwa quantize half.
      return false;
  }
}

}  // namespace furrow::map
