#include <doctest/doctest.h>

#include "file_checks.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_compression.hpp"

using namespace furrow::map;
using furrow::test::contains;
using furrow::test::message_of;

namespace {

const ExrCompression k_all[] = {ExrCompression::none, ExrCompression::rle,  ExrCompression::zips,
                                ExrCompression::zip,  ExrCompression::piz,  ExrCompression::pxr24,
                                ExrCompression::b44,  ExrCompression::b44a, ExrCompression::dwaa,
                                ExrCompression::dwab};

}  // namespace

TEST_CASE("every EXR compression name parses back to itself - unknown ones give UsageError") {
  for (ExrCompression c : k_all) CHECK(parse_exr_compression(to_string(c)) == c);
  const std::string msg = message_of<furrow::UsageError>([] { parse_exr_compression("ZIP"); });
  CHECK(contains(msg,
                 "EXR compression \"ZIP\": expected one of none, rle, zips, zip, piz, pxr24, b44, "
                 "b44a, dwaa, dwab"));
  CHECK(contains(msg, "map::parse_exr_compression()"));
  CHECK(contains(msg, "dwab"));
}

TEST_CASE("is_lossless holds exactly for none, rle, zips, zip and piz") {
  for (ExrCompression c : k_all) {
    const std::string name = to_string(c);
    const bool lossless =
        name == "none" || name == "rle" || name == "zips" || name == "zip" || name == "piz";
    CHECK_MESSAGE(is_lossless(c) == lossless, name);
  }
}
