#include "furrow/map/exr_compression.hpp"

#include <string>

#include "furrow/error.hpp"

namespace furrow::map {
namespace {

constexpr ExrCompression k_all_compressions[] = {
    ExrCompression::none, ExrCompression::rle,   ExrCompression::zips, ExrCompression::zip,
    ExrCompression::piz,  ExrCompression::pxr24, ExrCompression::b44,  ExrCompression::b44a,
    ExrCompression::dwaa, ExrCompression::dwab};

}  // namespace

const char* to_string(ExrCompression c) {
  switch (c) {
    case ExrCompression::none:
      return "none";
    case ExrCompression::rle:
      return "rle";
    case ExrCompression::zips:
      return "zips";
    case ExrCompression::zip:
      return "zip";
    case ExrCompression::piz:
      return "piz";
    case ExrCompression::pxr24:
      return "pxr24";
    case ExrCompression::b44:
      return "b44";
    case ExrCompression::b44a:
      return "b44a";
    case ExrCompression::dwaa:
      return "dwaa";
    case ExrCompression::dwab:
      return "dwab";
  }
  throw InternalError("map::to_string(ExrCompression): unknown value " + std::to_string(int(c)));
}

ExrCompression parse_exr_compression(const std::string& text) {
  std::string names;
  for (ExrCompression c : k_all_compressions) {
    if (text == to_string(c)) return c;
    names += (names.empty() ? "" : ", ") + std::string(to_string(c));
  }
  throw UsageError("map::parse_exr_compression(): unknown EXR compression '" + text + "'" +
                   ", expected one of " + names);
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
