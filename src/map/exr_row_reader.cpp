#include "furrow/map/exr_row_reader.hpp"

#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfPartType.h>

#include <mutex>

#include "exr_channels.hpp"
#include "exr_header.hpp"
#include "furrow/error.hpp"

namespace furrow::map {

using namespace detail;

struct ExrRowReader::Impl {
  std::string path;
  std::unique_ptr<Imf::MultiPartInputFile> file;
  Imath::Box2i dw;
  std::vector<std::string> names;
  std::mutex mutex;
};

ExrRowReader::ExrRowReader(const std::string& path) : m(std::make_unique<Impl>()) {
  const char* fn = "map::ExrRowReader()";
  m->path = path;
  check_exr_file(fn, path);
  try {
    m->file = std::make_unique<Imf::MultiPartInputFile>(path.c_str());
    const Imf::Header& header = m->file->header(0);
    if (header.hasType() && Imf::isDeepData(header.type()))
      throw InputError(std::string(fn) + ": '" + path + "' holds deep data (" + header.type() +
                       "); expected a flat scanline or tiled image");
    m->dw = header.dataWindow();
    m->names = find_layer_channels(header.channels(), "");
    if (m->names.empty())
      throw InputError(std::string(fn) + ": '" + path + "' has no main layer; its channels are: " +
                       join_channels(header.channels()));
    for (const auto& n : m->names)
      if (header.channels()[n].xSampling != 1 || header.channels()[n].ySampling != 1)
        throw InputError(std::string(fn) + ": channel " + quoted(n) + " of '" + path +
                         "' is subsampled; expected full resolution");
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string(fn) + ": cannot read '" + path +
                     "' (truncated or corrupt OpenEXR file): " + e.what());
  }
}

ExrRowReader::~ExrRowReader() = default;
int ExrRowReader::width() const {
  return m->dw.max.x - m->dw.min.x + 1;
}
int ExrRowReader::height() const {
  return m->dw.max.y - m->dw.min.y + 1;
}
int ExrRowReader::channels() const {
  return int(m->names.size());
}

Map ExrRowReader::read_rows(int y0, int y1) {
  const char* fn = "map::ExrRowReader::read_rows()";
  if (y0 < 0 || y1 > height() || y0 >= y1)
    throw InternalError(std::string(fn) + ": rows " + std::to_string(y0) + ".." +
                        std::to_string(y1) + " outside '" + m->path + "'");
  Map out(width(), y1 - y0, channels(), Precision::f32);
  const std::size_t xs = 4 * std::size_t(out.channels());
  Imf::FrameBuffer fb;
  for (int c = 0; c < out.channels(); ++c)
    fb.insert(m->names[std::size_t(c)],
              Imf::Slice::Make(Imf::FLOAT, static_cast<char*>(out.data()) + 4 * std::size_t(c),
                               Imath::V2i(m->dw.min.x, m->dw.min.y + y0), out.width(), out.height(),
                               xs, xs * std::size_t(out.width())));
  std::lock_guard<std::mutex> lock(m->mutex);
  try {
    Imf::InputPart in(*m->file, 0);
    in.setFrameBuffer(fb);
    in.readPixels(m->dw.min.y + y0, m->dw.min.y + y1 - 1);
  } catch (const std::exception& e) {
    throw InputError(std::string(fn) + ": cannot read rows " + std::to_string(y0) + ".." +
                     std::to_string(y1 - 1) + " of '" + m->path +
                     "' (truncated or corrupt OpenEXR file): " + e.what());
  }
  return out;
}

}  // namespace furrow::map
