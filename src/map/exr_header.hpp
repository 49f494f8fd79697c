// Private to the map layer: an OpenEXR file's header, checked before reading and built for
// writing, shared by the whole-file I/O, the row reader and the tile writer.
#pragma once

#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfPixelType.h>

#include <string>

#include "furrow/map/exr_io.hpp"

namespace furrow::map::detail {

// Refuses a missing, empty or non-EXR file (InputError naming `fn` and `path`) before OpenEXR
// gives a vaguer message.
void check_exr_file(const char* fn, const std::string& path);

// The header of a file of width x height texels written with `options` (windows, compression,
// tiling, attributes); channels are added by the caller. Throws InputError or UsageError naming
// `fn` and `path` on windows, tile sizes, thread counts or attribute names that cannot be.
Imf::Header make_header(const char* fn, const std::string& path, int width, int height,
                        const ExrWriteOptions& options);

Box2i from_imath(const Imath::Box2i& b);

// The stored channel type of a precision.
Imf::PixelType pixel_type(Precision p);

}  // namespace furrow::map::detail
