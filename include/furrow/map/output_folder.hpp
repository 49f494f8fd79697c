// A command's output folder, made (with its parents) where it is not there yet.
#pragma once

#include <string>

namespace furrow::map {

// Throws OutputError (exit 5) naming `who`, the folder and why it cannot be made: a file of
// that name, a name too long for the file system, no permission. Never a filesystem exception,
// which would read as an internal error.
void make_output_folder(const std::string& dir, const std::string& who);

}  // namespace furrow::map
