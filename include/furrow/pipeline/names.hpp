// Names that go into output file names (expressions: details/detail_NAME.exr, sheets, logs):
// one safe set from every source (job files, the command line), so that no name can reach
// outside its output folder or make an unreadable file name.
#pragma once

#include <string>

namespace furrow::pipeline {

constexpr std::size_t k_max_name_length = 128;

// 1 to k_max_name_length letters, digits, _ and - (ASCII): no separators, no dots, not empty.
bool is_safe_name(const std::string& name);
// The reason a name is refused, for "'<where>' is '<name>': <reason>"; "" when it is safe.
std::string unsafe_name_reason(const std::string& name);

// `folder / file_name`, checked to lie inside `folder` once resolved (lexically: no "..", no
// root, no separator in file_name); InternalError otherwise, as names are checked before.
std::string path_inside(const std::string& folder, const std::string& file_name);

}  // namespace furrow::pipeline
