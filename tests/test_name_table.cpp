#include <doctest/doctest.h>

#include <string>

#include "file_checks.hpp"
#include "furrow/error.hpp"
#include "furrow/map/exr_compression.hpp"
#include "furrow/map/map.hpp"
#include "furrow/mesh/tangent_space_map.hpp"
#include "furrow/name_table.hpp"
#include "furrow/ops/op_options.hpp"
#include "furrow/ops/quaternion_ops.hpp"
#include "furrow/ops/tuning_profile.hpp"
#include "furrow/pipeline/synth.hpp"

using namespace furrow;
using furrow::test::message_of;

namespace {

enum class Fruit { apple, pear, plum };

constexpr auto k_fruit = name_table<Fruit>(
    "fruit", {{Fruit::apple, "apple"}, {Fruit::pear, "pear"}, {Fruit::apple, "malus"}});

}  // namespace

TEST_CASE("a name table gives each value its first name and parses every name back") {
  CHECK(std::string(k_fruit.name(Fruit::apple)) == "apple");  // the first entry, not the alias
  CHECK(std::string(k_fruit.name(Fruit::pear)) == "pear");
  CHECK(k_fruit.parse<UsageError>("apple", "f()") == Fruit::apple);
  CHECK(k_fruit.parse<UsageError>("malus", "f()") == Fruit::apple);
  CHECK(k_fruit.parse<UsageError>("pear", "f()") == Fruit::pear);
  CHECK(k_fruit.names() == "apple, pear, malus");
  CHECK(k_fruit.entries().size() == 3);
}

TEST_CASE("a name table's parse error names where, what, the text and every accepted name") {
  const std::string usage =
      message_of<UsageError>([] { k_fruit.parse<UsageError>("Apple", "f()"); });
  CHECK(usage == "f(): fruit \"Apple\": expected one of apple, pear, malus");
  // The error type is the caller's: InputError for a value read from a file.
  CHECK(message_of<InputError>([] { k_fruit.parse<InputError>("", "g()"); }) ==
        "g(): fruit \"\": expected one of apple, pear, malus");
  // Prefixes and extensions of a name are not that name.
  CHECK_THROWS_AS(k_fruit.parse<UsageError>("app", "f()"), UsageError);
  CHECK_THROWS_AS(k_fruit.parse<UsageError>("apples", "f()"), UsageError);
}

TEST_CASE("a case-blind name table matches names in any case and prints them as written") {
  constexpr auto t = name_table<Fruit>("fruit", {{Fruit::apple, "apple"}, {Fruit::plum, "Plum"}},
                                       NameCase::ignore);
  CHECK(t.parse<UsageError>("APPLE", "f()") == Fruit::apple);
  CHECK(t.parse<UsageError>("pLUM", "f()") == Fruit::plum);
  CHECK(std::string(t.name(Fruit::plum)) == "Plum");
  CHECK_THROWS_AS(t.parse<UsageError>("pear", "f()"), UsageError);
}

TEST_CASE("a value missing from its name table is a bug: InternalError") {
  CHECK_THROWS_AS(k_fruit.name(Fruit::plum), InternalError);
}

// The enums whose names options and files use: each round-trips, and each parse error has the
// one shape, with the error type that function has always thrown.
TEST_CASE("every named enum of furrow prints, parses and refuses names the same way") {
  for (auto v : {map::Precision::f32, map::Precision::f16})
    CHECK(map::parse_precision(map::to_string(v)) == v);
  for (auto v :
       {ops::BlurAlgorithm::direct, ops::BlurAlgorithm::box5, ops::BlurAlgorithm::automatic})
    CHECK(ops::parse_blur_algorithm(ops::to_string(v)) == v);
  for (auto v : {ops::CancelForm::object, ops::CancelForm::frame})
    CHECK(ops::parse_cancel_form(ops::to_string(v)) == v);
  for (auto v : {ops::BlendMode::log, ops::BlendMode::nlerp})
    CHECK(ops::parse_blend_mode(ops::to_string(v)) == v);
  CHECK(mesh::parse_green_axis("Y+") == mesh::GreenAxis::y_up);
  CHECK(mesh::parse_green_axis("DirectX") == mesh::GreenAxis::y_down);
  CHECK(std::string(ops::to_string(ops::ProfileMatch::vendor_and_type)) == "vendor and type");
  CHECK(std::string(pipeline::synth::to_string(pipeline::synth::Expression::brows_up)) ==
        "brows_up");

  CHECK(message_of<UsageError>([] { ops::parse_blur_algorithm("fast"); }) ==
        "ops::parse_blur_algorithm(): blur algorithm \"fast\": expected one of direct, box5, auto");
  CHECK(message_of<UsageError>([] { ops::parse_cancel_form("objects"); }) ==
        "ops::parse_cancel_form(): cancel form \"objects\": expected one of object, frame");
  CHECK(message_of<UsageError>([] { ops::parse_blend_mode("slerp"); }) ==
        "ops::parse_blend_mode(): blend mode \"slerp\": expected one of log, nlerp");
  CHECK(message_of<UsageError>([] { map::parse_precision("double"); }) ==
        "map::parse_precision(): precision \"double\": expected one of float, half, f32, f16");
  CHECK(message_of<UsageError>([] { map::parse_exr_compression("zstd"); }) ==
        "map::parse_exr_compression(): EXR compression \"zstd\": expected one of none, rle, zips, "
        "zip, piz, pxr24, b44, b44a, dwaa, dwab");
  CHECK(message_of<InputError>([] { mesh::parse_green_axis("z+"); }) ==
        "mesh::parse_green_axis(): green axis \"z+\": expected one of y+, y-, opengl, directx");
}
