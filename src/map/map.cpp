#include "furrow/map/map.hpp"

#include <atomic>

#include <Imath/half.h>

#include <cassert>
#include <cstring>

// The F16C conversions: x86-64 with GCC's or clang's intrinsics and target attributes.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define FURROW_F16C 1
#include <cpuid.h>
#include <immintrin.h>
#else
#define FURROW_F16C 0
#endif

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

namespace {

#if FURROW_F16C
// F16C (every x86-64 CPU since 2012), chosen at run time: Debian's builds target the baseline.
// From CPUID (clang 14's __builtin_cpu_supports does not know "f16c"): F16C, AVX, and the
// operating system saving the YMM registers (OSXSAVE, then XCR0's SSE and AVX state bits).
bool has_f16c() {
  static const bool yes = [] {
    unsigned a = 0, b = 0, c = 0, d = 0;
    if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
    const bool osxsave = c & (1u << 27), avx = c & (1u << 28), f16c = c & (1u << 29);
    if (!osxsave || !avx || !f16c) return false;
    unsigned lo = 0, hi = 0;
    __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    return (lo & 6u) == 6u;
  }();
  return yes;
}

__attribute__((target("avx,f16c"))) std::size_t floats_to_halves_f16c(const float* in,
                                                                      std::size_t n,
                                                                      std::uint16_t* out) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 v = _mm256_loadu_ps(in + i);
    // A NaN keeps Imath's bits (its payload rounded as Imath rounds it): the scalar path.
    if (_mm256_movemask_ps(_mm256_cmp_ps(v, v, _CMP_UNORD_Q)) != 0) {
      for (std::size_t k = i; k < i + 8; ++k) out[k] = float_to_half(in[k]);
      continue;
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i),
                     _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
  }
  return i;
}

__attribute__((target("avx,f16c"))) std::size_t halves_to_floats_f16c(const std::uint16_t* in,
                                                                      std::size_t n, float* out) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i));
    // A NaN keeps its bits as Imath widens them (F16C quiets a signalling one): the scalar path.
    const __m128i exponent = _mm_and_si128(h, _mm_set1_epi16(0x7c00));
    const __m128i mantissa = _mm_and_si128(h, _mm_set1_epi16(0x03ff));
    const __m128i nan = _mm_andnot_si128(_mm_cmpeq_epi16(mantissa, _mm_setzero_si128()),
                                         _mm_cmpeq_epi16(exponent, _mm_set1_epi16(0x7c00)));
    if (_mm_movemask_epi8(nan) != 0) {
      for (std::size_t k = i; k < i + 8; ++k) out[k] = half_to_float(in[k]);
      continue;
    }
    _mm256_storeu_ps(out + i, _mm256_cvtph_ps(h));
  }
  return i;
}
#endif

}  // namespace

void floats_to_halves(const float* in, std::size_t n, std::uint16_t* out) {
  std::size_t i = 0;
#if FURROW_F16C
  if (has_f16c()) i = floats_to_halves_f16c(in, n, out);
#endif
  for (; i < n; ++i) out[i] = float_to_half(in[i]);
}

void halves_to_floats(const std::uint16_t* in, std::size_t n, float* out) {
  std::size_t i = 0;
#if FURROW_F16C
  if (has_f16c()) i = halves_to_floats_f16c(in, n, out);
#endif
  for (; i < n; ++i) out[i] = half_to_float(in[i]);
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
    floats_to_halves(f32(), n, out.f16());
  } else {
    halves_to_floats(f16(), n, out.f32());
  }
  out.m_mask = m_mask;
  return out;
}

std::vector<std::uint8_t>& Map::mask() {
  if (m_mask.empty() && !empty()) m_mask.assign(texel_count(), 1);
  return m_mask;
}

}  // namespace furrow::map
