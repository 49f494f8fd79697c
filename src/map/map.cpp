#include "furrow/map/map.hpp"

#include <atomic>

#include <Imath/half.h>

#include <cassert>
#include <cstring>

#include "furrow/error.hpp"
#include "furrow/name_table.hpp"

namespace furrow::map {

namespace {
std::atomic<std::size_t> g_live{0}, g_peak{0};
}  // namespace

void detail::count_map_bytes(std::ptrdiff_t delta) {
  const std::size_t now = g_live.fetch_add(std::size_t(delta)) + std::size_t(delta);
  std::size_t peak = g_peak.load();
  while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
  }
}

std::size_t MapMemory::live_bytes() {
  return g_live.load();
}
std::size_t MapMemory::peak_bytes() {
  return g_peak.load();
}
void MapMemory::reset_peak() {
  g_peak.store(g_live.load());
}

namespace {

// "float" and "half" are the names; "f32" and "f16" (the enum's own spelling) are accepted too.
constexpr auto k_precision_names = name_table<Precision>("precision", {{Precision::f32, "float"},
                                                                       {Precision::f16, "half"},
                                                                       {Precision::f32, "f32"},
                                                                       {Precision::f16, "f16"}});

}  // namespace

const char* to_string(Precision p) {
  return k_precision_names.name(p);
}

Precision parse_precision(const std::string& text) {
  return k_precision_names.parse<UsageError>(text, "map::parse_precision()");
}

std::size_t bytes_per_channel(Precision p) {
  return p == Precision::f16 ? 2 : 4;
}

std::uint16_t float_to_half(float value) {
  // Imath's float-to-half rounds to nearest even, as vstore_half_rte does.
  return Imath::half(value).bits();
}

float half_to_float(std::uint16_t bits) {
  Imath::half h;
  h.setBits(bits);
  return float(h);
}

Map::Map(int width, int height, int channels, Precision precision)
    : m_width(width), m_height(height), m_channels(channels), m_precision(precision) {
  if (width <= 0 || height <= 0) {
    throw InputError("map::Map::Map(): size " + std::to_string(width) + " x " +
                     std::to_string(height) + " is not positive");
  }
  if (channels < 1 || channels > 4) {
    throw InputError("map::Map::Map(): " + std::to_string(channels) + " channels, expected 1 to 4");
  }
  m_bytes.assign(byte_size(), 0);
}

float Map::get(std::size_t i) const {
  assert(i < value_count());
  if (m_precision == Precision::f32) {
    float v;
    std::memcpy(&v, m_bytes.data() + i * 4, 4);
    return v;
  }
  std::uint16_t h;
  std::memcpy(&h, m_bytes.data() + i * 2, 2);
  return half_to_float(h);
}

void Map::set(std::size_t i, float value) {
  assert(i < value_count());
  if (m_precision == Precision::f32) {
    std::memcpy(m_bytes.data() + i * 4, &value, 4);
  } else {
    const std::uint16_t h = float_to_half(value);
    std::memcpy(m_bytes.data() + i * 2, &h, 2);
  }
}

float Map::get(int x, int y, int c) const {
  return get((std::size_t(y) * std::size_t(m_width) + std::size_t(x)) * std::size_t(m_channels) +
             std::size_t(c));
}

void Map::set(int x, int y, int c, float value) {
  set((std::size_t(y) * std::size_t(m_width) + std::size_t(x)) * std::size_t(m_channels) +
          std::size_t(c),
      value);
}

float* Map::f32() {
  if (m_precision != Precision::f32) {
    throw InternalError("map::Map::f32(): the map is stored as half, not float");
  }
  return reinterpret_cast<float*>(m_bytes.data());
}

const float* Map::f32() const {
  if (m_precision != Precision::f32) {
    throw InternalError("map::Map::f32(): the map is stored as half, not float");
  }
  return reinterpret_cast<const float*>(m_bytes.data());
}

std::uint16_t* Map::f16() {
  if (m_precision != Precision::f16) {
    throw InternalError("map::Map::f16(): the map is stored as float, not half");
  }
  return reinterpret_cast<std::uint16_t*>(m_bytes.data());
}

const std::uint16_t* Map::f16() const {
  if (m_precision != Precision::f16) {
    throw InternalError("map::Map::f16(): the map is stored as float, not half");
  }
  return reinterpret_cast<const std::uint16_t*>(m_bytes.data());
}

Map Map::converted(Precision precision) const {
  if (precision == m_precision || empty()) {
    Map copy = *this;
    copy.m_precision = empty() ? precision : m_precision;
    return copy;
  }
  Map out(m_width, m_height, m_channels, precision);
  const std::size_t n = value_count();
  if (precision == Precision::f16) {
    const float* src = f32();
    std::uint16_t* dst = out.f16();
    for (std::size_t i = 0; i < n; ++i) dst[i] = float_to_half(src[i]);
  } else {
    const std::uint16_t* src = f16();
    float* dst = out.f32();
    for (std::size_t i = 0; i < n; ++i) dst[i] = half_to_float(src[i]);
  }
  out.m_mask = m_mask;
  return out;
}

std::vector<std::uint8_t>& Map::mask() {
  if (m_mask.empty() && !empty()) m_mask.assign(texel_count(), 1);
  return m_mask;
}

}  // namespace furrow::map
