#include "furrow/map/image_io.hpp"

// libjpeg's headers need FILE and size_t declared first.
#include <cstdio>
#include <cstdlib>

#include <jerror.h>
#include <jpeglib.h>
#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "furrow/error.hpp"
#include "furrow/map/atomic_file.hpp"
#include "furrow/map/exr_io.hpp"
#include "furrow/map/input_file.hpp"
#include "furrow/map/input_limits.hpp"

namespace furrow::map {

namespace {

// Bytes left uninitialized until a codec writes them: the pages of a file's rows cost memory
// only as they are decoded, so a file that declares more than it holds fails before.
class Samples {
 public:
  void resize(std::size_t size) { m_bytes.reset(new unsigned char[size]); }
  unsigned char* data() { return m_bytes.get(); }
  unsigned char operator[](std::size_t i) const { return m_bytes[i]; }
  unsigned char& operator[](std::size_t i) { return m_bytes[i]; }

 private:
  std::unique_ptr<unsigned char[]> m_bytes;
};

// 8- or 16-bit samples, interleaved, as the codecs hand them over (16-bit: big-endian pairs).
struct Decoded {
  int width = 0, height = 0, channels = 0, bit_depth = 0;
  Samples bytes;
  std::vector<unsigned char*> rows;
};

struct FileCloser {
  std::FILE* fp = nullptr;
  ~FileCloser() {
    if (fp != nullptr) std::fclose(fp);
  }
};

std::FILE* open_for_reading(const char* fn, const std::string& path, FileCloser& closer) {
  closer.fp = std::fopen(path.c_str(), "rb");
  if (closer.fp == nullptr) {
    throw InputError(std::string(fn) + ": cannot open '" + path + "': " + std::strerror(errno));
  }
  return closer.fp;
}

// What a file may declare (map/input_limits.hpp), checked once its header is read and before
// any memory is reserved for its texels.
struct SizeCheck {
  const char* fn;
  const std::string& path;
  std::uint64_t file_bytes;
};

void check_image_size(const SizeCheck& c, std::uint64_t width, std::uint64_t height) {
  const InputLimits limits = input_limits();
  check_limit(c.fn, c.path, "the width", width, limits.image_side, "image_side");
  check_limit(c.fn, c.path, "the height", height, limits.image_side, "image_side");
  check_limit(c.fn, c.path, "width x height", width * height, limits.texels, "texels");
}

// A PNG's rows are deflated: zlib expands a byte into at most 1032, so a file of B bytes holds
// at most 1032 B bytes of filtered rows, whatever its header says.
void check_png_data(const SizeCheck& c, std::uint64_t width, std::uint64_t height,
                    std::uint64_t bits_per_texel) {
  const std::uint64_t rows_bytes = height * (1 + (width * bits_per_texel + 7) / 8);
  if (rows_bytes / 1032 > c.file_bytes)
    throw InputError(std::string(c.fn) + ": '" + c.path + "' declares " + std::to_string(width) +
                     " x " + std::to_string(height) + " texels (" + std::to_string(rows_bytes) +
                     " bytes of rows), more than its " + std::to_string(c.file_bytes) +
                     " bytes can hold at deflate's largest ratio of 1032; expected a whole PNG "
                     "file (truncated?)");
}

// ---- PNG -----------------------------------------------------------------------------------
// libpng reports errors by longjmp: the functions that call libpng hold no C++ objects with
// destructors, and every such object lives in the caller, beyond the jump.

struct PngErrorState {
  std::jmp_buf jump;
  char message[256] = "";
};

extern "C" void furrow_png_error(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", message);
  std::longjmp(state->jump, 1);
}

extern "C" void furrow_png_warning(png_structp, png_const_charp) {}

struct PngReader {
  PngErrorState err;
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngReader() {
    if (png != nullptr) png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr);
  }
};

bool decode_png(PngReader& r, std::FILE* fp, Decoded& out, const SizeCheck& check) {
  if (setjmp(r.err.jump) != 0) return false;
  png_init_io(r.png, fp);
  // libpng's own limits: IHDR's sides (ours are checked below, with their names), and the
  // memory one ancillary chunk may take (a zTXt or iCCP declaring gigabytes).
  png_set_user_limits(r.png, 0x7fffffff, 0x7fffffff);
  png_set_chunk_malloc_max(r.png, png_alloc_size_t(input_limits().attribute_bytes));
  png_set_chunk_cache_max(r.png, 1000);
  png_read_info(r.png, r.info);
  png_uint_32 width = 0, height = 0;
  int depth = 0, color = 0, interlace = 0;
  png_get_IHDR(r.png, r.info, &width, &height, &depth, &color, &interlace, nullptr, nullptr);
  // Throws (no libpng call is in progress, and nothing here has a destructor to skip).
  check_image_size(check, width, height);
  check_png_data(check, width, height,
                 std::uint64_t(png_get_channels(r.png, r.info)) * std::uint64_t(depth));
  // Palette to RGB, grey below 8 bits to 8, tRNS to an alpha channel.
  png_set_expand(r.png);
  if (interlace != PNG_INTERLACE_NONE) png_set_interlace_handling(r.png);
  png_read_update_info(r.png, r.info);
  out.width = int(width);
  out.height = int(height);
  out.channels = png_get_channels(r.png, r.info);
  out.bit_depth = png_get_bit_depth(r.png, r.info);
  const std::size_t row_bytes = png_get_rowbytes(r.png, r.info);
  out.bytes.resize(row_bytes * height);
  out.rows.resize(height);
  for (png_uint_32 y = 0; y < height; ++y) out.rows[y] = out.bytes.data() + y * row_bytes;
  png_read_image(r.png, out.rows.data());
  png_read_end(r.png, nullptr);
  return true;
}

void read_png(const char* fn, const std::string& path, Decoded& out) {
  FileCloser closer;
  std::FILE* fp = open_for_reading(fn, path, closer);
  PngReader r;
  r.png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &r.err, furrow_png_error, furrow_png_warning);
  if (r.png != nullptr) r.info = png_create_info_struct(r.png);
  if (r.png == nullptr || r.info == nullptr) {
    throw InternalError(std::string(fn) + ": libpng could not start reading '" + path +
                        "' (out of memory?)");
  }
  std::error_code ec;
  const SizeCheck check{fn, path, std::uint64_t(std::filesystem::file_size(path, ec))};
  if (!decode_png(r, fp, out, check)) {
    throw InputError(std::string(fn) + ": cannot read '" + path +
                     "' (truncated or corrupt PNG file): " + r.err.message);
  }
}

// ---- JPEG ----------------------------------------------------------------------------------

struct JpegErrorState {
  jpeg_error_mgr mgr;  // first, so that cinfo->err points at the whole state
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX] = "";
  bool data_lost = false;
};

extern "C" void furrow_jpeg_error_exit(j_common_ptr cinfo) {
  auto* state = reinterpret_cast<JpegErrorState*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, state->message);
  std::longjmp(state->jump, 1);
}

// libjpeg only warns on damaged data (and fills the gap with grey); furrow refuses such files.
extern "C" void furrow_jpeg_emit_message(j_common_ptr cinfo, int level) {
  if (level >= 0) return;
  auto* state = reinterpret_cast<JpegErrorState*>(cinfo->err);
  const int code = cinfo->err->msg_code;
  const bool lost = code == JWRN_JPEG_EOF || code == JWRN_HIT_MARKER ||
                    code == JWRN_HUFF_BAD_CODE || code == JWRN_MUST_RESYNC ||
                    code == JWRN_NOT_SEQUENTIAL || code == JWRN_BOGUS_PROGRESSION;
  if (lost && !state->data_lost) {
    state->data_lost = true;
    (*cinfo->err->format_message)(cinfo, state->message);
  }
  cinfo->err->num_warnings++;
}

struct JpegReader {
  JpegErrorState err;
  jpeg_decompress_struct cinfo{};
  // Safe on a zeroed struct: jpeg_destroy frees nothing while cinfo.mem is null.
  ~JpegReader() { jpeg_destroy_decompress(&cinfo); }
};

enum class JpegResult { ok, failed, cmyk };

JpegResult decode_jpeg(JpegReader& r, std::FILE* fp, Decoded& out, const SizeCheck& check) {
  r.cinfo.err = jpeg_std_error(&r.err.mgr);
  r.err.mgr.error_exit = furrow_jpeg_error_exit;
  r.err.mgr.emit_message = furrow_jpeg_emit_message;
  if (setjmp(r.err.jump) != 0) return JpegResult::failed;
  jpeg_create_decompress(&r.cinfo);
  jpeg_stdio_src(&r.cinfo, fp);
  jpeg_read_header(&r.cinfo, TRUE);
  check_image_size(check, r.cinfo.image_width, r.cinfo.image_height);
  // libjpeg's own memory (a progressive file's coefficients, 2 bytes a sample) at most what an
  // image of the texel limit needs, with room for its tables.
  r.cinfo.mem->max_memory_to_use = long(std::min<std::uint64_t>(
      input_limits().texels * 8 + (std::uint64_t(64) << 20), std::uint64_t(1) << 62));
  if (r.cinfo.jpeg_color_space == JCS_CMYK || r.cinfo.jpeg_color_space == JCS_YCCK) {
    return JpegResult::cmyk;
  }
  r.cinfo.out_color_space = r.cinfo.num_components == 1 ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_start_decompress(&r.cinfo);
  out.width = int(r.cinfo.output_width);
  out.height = int(r.cinfo.output_height);
  out.channels = r.cinfo.output_components;
  out.bit_depth = 8;
  const std::size_t row_bytes = std::size_t(out.width) * std::size_t(out.channels);
  out.bytes.resize(row_bytes * std::size_t(out.height));
  while (r.cinfo.output_scanline < r.cinfo.output_height) {
    JSAMPROW row = out.bytes.data() + std::size_t(r.cinfo.output_scanline) * row_bytes;
    jpeg_read_scanlines(&r.cinfo, &row, 1);
    // A truncated file decodes on as grey, with a warning: stop at the first.
    if (r.err.data_lost) return JpegResult::failed;
  }
  jpeg_finish_decompress(&r.cinfo);
  return r.err.data_lost ? JpegResult::failed : JpegResult::ok;
}

void read_jpeg(const char* fn, const std::string& path, Decoded& out) {
  FileCloser closer;
  std::FILE* fp = open_for_reading(fn, path, closer);
  JpegReader r;
  std::error_code ec;
  const SizeCheck check{fn, path, std::uint64_t(std::filesystem::file_size(path, ec))};
  switch (decode_jpeg(r, fp, out, check)) {
    case JpegResult::ok:
      return;
    case JpegResult::cmyk:
      throw InputError(std::string(fn) + ": '" + path +
                       "' is a CMYK JPEG; expected greyscale or RGB (YCbCr)");
    case JpegResult::failed:
      throw InputError(std::string(fn) + ": cannot read '" + path +
                       "' (truncated or corrupt JPEG file): " + r.err.message);
  }
}

Map to_map(const Decoded& d, Encoding encoding, const char* fn, const std::string& path) {
  if (encoding == Encoding::normal && d.channels < 3) {
    throw InputError(std::string(fn) + ": '" + path + "' has " + std::to_string(d.channels) +
                     " channel(s); a normal map needs RGB");
  }
  Map map(d.width, d.height, d.channels, Precision::f32);
  float* dst = map.f32();
  const std::size_t n = map.value_count();
  if (d.bit_depth == 16) {
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned v = (unsigned(d.bytes[2 * i]) << 8) | unsigned(d.bytes[2 * i + 1]);
      dst[i] = float(v) / 65535.0f;
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) dst[i] = float(d.bytes[i]) / 255.0f;
  }
  if (encoding == Encoding::normal) {
    const std::size_t ch = std::size_t(d.channels);
    for (std::size_t t = 0; t < map.texel_count(); ++t) {
      for (std::size_t c = 0; c < 3; ++c) dst[t * ch + c] = 2.0f * dst[t * ch + c] - 1.0f;
    }
  }
  return map;
}

// ---- PNG writing ---------------------------------------------------------------------------

struct PngWriter {
  PngErrorState err;
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngWriter() {
    if (png != nullptr) png_destroy_write_struct(&png, info != nullptr ? &info : nullptr);
  }
};

bool encode_png(PngWriter& w, std::FILE* fp, const Decoded& d) {
  if (setjmp(w.err.jump) != 0) return false;
  static const int k_color_types[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                      PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  png_init_io(w.png, fp);
  png_set_IHDR(w.png, w.info, png_uint_32(d.width), png_uint_32(d.height), d.bit_depth,
               k_color_types[d.channels - 1], PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(w.png, w.info);
  png_write_image(w.png, const_cast<png_bytepp>(d.rows.data()));
  png_write_end(w.png, nullptr);
  return true;
}

}  // namespace

FileFormat detect_format(const std::string& path) {
  const char* fn = "map::detect_format()";
  require_input_file(fn, path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(std::string(fn) + ": cannot open '" + path + "'");
  unsigned char m[8] = {0};
  in.read(reinterpret_cast<char*>(m), sizeof m);
  const std::streamsize n = in.gcount();
  if (n == 0) throw InputError(std::string(fn) + ": '" + path + "' is empty");
  if (n >= 4 && m[0] == 0x76 && m[1] == 0x2f && m[2] == 0x31 && m[3] == 0x01) {
    return FileFormat::exr;
  }
  static const unsigned char k_png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n == 8 && std::memcmp(m, k_png, 8) == 0) return FileFormat::png;
  if (n >= 3 && m[0] == 0xff && m[1] == 0xd8 && m[2] == 0xff) return FileFormat::jpeg;
  throw InputError(std::string(fn) + ": '" + path +
                   "' is of an unknown format; expected OpenEXR, PNG or JPEG");
}

Map read_image(const std::string& path, Encoding encoding) {
  const char* fn = "map::read_image()";
  Decoded d;
  switch (detect_format(path)) {
    case FileFormat::exr:
      return read_exr(path);
    case FileFormat::png:
      read_png(fn, path, d);
      break;
    case FileFormat::jpeg:
      read_jpeg(fn, path, d);
      break;
  }
  return to_map(d, encoding, fn, path);
}

void write_png(const std::string& path, const Map& map, int bit_depth, Encoding encoding) {
  const char* fn = "map::write_png()";
  if (bit_depth != 8 && bit_depth != 16) {
    throw UsageError(std::string(fn) + ": bit depth " + std::to_string(bit_depth) + " for '" +
                     path + "', expected 8 or 16");
  }
  if (map.empty()) throw InputError(std::string(fn) + ": empty map for '" + path + "'");
  if (encoding == Encoding::normal && map.channels() < 3) {
    throw InputError(std::string(fn) + ": a normal map for '" + path + "' needs 3 or 4 channels, " +
                     "got " + std::to_string(map.channels()));
  }
  Decoded d;
  d.width = map.width();
  d.height = map.height();
  d.channels = map.channels();
  d.bit_depth = bit_depth;
  const std::size_t bps = bit_depth == 16 ? 2 : 1;
  const std::size_t row_bytes = std::size_t(d.width) * std::size_t(d.channels) * bps;
  d.bytes.resize(row_bytes * std::size_t(d.height));
  const float top = bit_depth == 16 ? 65535.0f : 255.0f;
  const std::size_t ch = std::size_t(d.channels);
  for (std::size_t i = 0; i < map.value_count(); ++i) {
    float v = map.get(i);
    if (encoding == Encoding::normal && i % ch < 3) v = 0.5f * (v + 1.0f);
    v = std::isnan(v) ? 0.0f : std::clamp(v, 0.0f, 1.0f);
    const unsigned q = unsigned(std::lround(v * top));
    if (bps == 2) {
      d.bytes[2 * i] = static_cast<unsigned char>(q >> 8);
      d.bytes[2 * i + 1] = static_cast<unsigned char>(q & 0xff);
    } else {
      d.bytes[i] = static_cast<unsigned char>(q);
    }
  }
  d.rows.resize(std::size_t(d.height));
  for (int y = 0; y < d.height; ++y)
    d.rows[std::size_t(y)] = d.bytes.data() + std::size_t(y) * row_bytes;

  AtomicFile file(path);
  FileCloser closer;
  closer.fp = std::fopen(file.temp_path().c_str(), "wb");
  if (closer.fp == nullptr) {
    throw OutputError(std::string(fn) + ": cannot create '" + file.temp_path() +
                      "' (the temporary for '" + path + "'): " + std::strerror(errno));
  }
  {
    PngWriter w;
    w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &w.err, furrow_png_error,
                                    furrow_png_warning);
    if (w.png != nullptr) w.info = png_create_info_struct(w.png);
    if (w.png == nullptr || w.info == nullptr) {
      throw InternalError(std::string(fn) + ": libpng could not start writing '" + path +
                          "' (out of memory?)");
    }
    if (!encode_png(w, closer.fp, d)) {
      throw OutputError(std::string(fn) + ": cannot write '" + path + "' (through '" +
                        file.temp_path() + "'): " + w.err.message);
    }
  }
  std::FILE* fp = closer.fp;
  closer.fp = nullptr;
  // Buffered bytes reach the disk only here: a full disk shows up as a failing close.
  const bool flushed = std::fflush(fp) == 0 && std::ferror(fp) == 0;
  const int saved_errno = errno;
  if (std::fclose(fp) != 0 || !flushed) {
    throw OutputError(std::string(fn) + ": cannot write '" + path + "' (through '" +
                      file.temp_path() + "'): " + std::strerror(flushed ? errno : saved_errno));
  }
  file.commit();
}

}  // namespace furrow::map
