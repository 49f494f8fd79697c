// A host map: a width x height grid of texels with 1 to 4 channels, stored as float or half,
// with an optional per-texel validity mask.
//
// Layout: row-major, texel (x, y) at index y * width + x, its channels interleaved, so a
// 4-channel float map is the float4 array an OpenCL kernel reads. Half texels are stored as
// their IEEE 754 binary16 bit patterns (what vload_half/vstore_half read and write).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace furrow::map {

// Storage precision: a numerics choice (it changes results), made by the user and recorded in
// every output.
enum class Precision { f32, f16 };

const char* to_string(Precision p);
// Parses "float"/"f32" or "half"/"f16"; throws UsageError naming the value otherwise.
Precision parse_precision(const std::string& text);
std::size_t bytes_per_channel(Precision p);

// IEEE 754 binary16 conversions (round to nearest even), the same as vstore_half_rte.
std::uint16_t float_to_half(float value);
float half_to_float(std::uint16_t bits);
// The same over n values (F16C's conversions where the CPU has them: the same bits, ~10x faster;
// tests compare every half and every float rounding boundary).
void floats_to_halves(const float* in, std::size_t n, std::uint16_t* out);
void halves_to_floats(const std::uint16_t* in, std::size_t n, float* out);

// Texel storage that counts the bytes of every map alive in the process, so that tests and
// benchmarks can show what bounds host memory (a band, not the whole map).
struct MapMemory {
  static std::size_t live_bytes();
  static std::size_t peak_bytes();  // since the last reset_peak()
  static void reset_peak();
};

namespace detail {
void count_map_bytes(std::ptrdiff_t delta);
// Before a map's storage is allocated: the allocator's free pages handed back where a
// map::FreeMemoryBeforeMaps asks for it and they have grown large (map/free_memory.hpp).
void make_room_for(std::size_t bytes);
template <class T>
struct CountingAllocator {
  using value_type = T;
  CountingAllocator() = default;
  template <class U>
  CountingAllocator(const CountingAllocator<U>&) {}
  T* allocate(std::size_t n) {
    make_room_for(n * sizeof(T));
    T* p = std::allocator<T>().allocate(n);
    count_map_bytes(std::ptrdiff_t(n * sizeof(T)));
    return p;
  }
  void deallocate(T* p, std::size_t n) {
    count_map_bytes(-std::ptrdiff_t(n * sizeof(T)));
    std::allocator<T>().deallocate(p, n);
  }
  template <class U>
  bool operator==(const CountingAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const CountingAllocator<U>&) const {
    return false;
  }
};
}  // namespace detail

class Map {
 public:
  Map() = default;
  // Zero-filled; throws InputError on a size <= 0 or channels outside 1..4.
  Map(int width, int height, int channels, Precision precision = Precision::f32);

  int width() const { return m_width; }
  int height() const { return m_height; }
  int channels() const { return m_channels; }
  Precision precision() const { return m_precision; }
  bool empty() const { return m_width == 0; }
  std::size_t texel_count() const { return std::size_t(m_width) * std::size_t(m_height); }
  std::size_t value_count() const { return texel_count() * std::size_t(m_channels); }
  std::size_t byte_size() const { return value_count() * bytes_per_channel(m_precision); }

  // Channel c of texel (x, y), converted to float; no bounds checks in release builds.
  float get(int x, int y, int c) const;
  void set(int x, int y, int c, float value);
  // Value i of the interleaved array.
  float get(std::size_t i) const;
  void set(std::size_t i, float value);

  // Raw storage; the typed accessors throw InternalError on the wrong precision.
  void* data() { return m_bytes.data(); }
  const void* data() const { return m_bytes.data(); }
  float* f32();
  const float* f32() const;
  std::uint16_t* f16();
  const std::uint16_t* f16() const;

  // The same values in another precision (a copy; rounding when narrowing to half).
  Map converted(Precision precision) const;

  // Validity mask: one byte per texel, non-zero = valid. Empty until first used.
  bool has_mask() const { return !m_mask.empty(); }
  // Creates the mask (all valid) when absent.
  std::vector<std::uint8_t>& mask();
  const std::vector<std::uint8_t>& mask() const { return m_mask; }
  bool valid(int x, int y) const {
    return m_mask.empty() || m_mask[std::size_t(y) * std::size_t(m_width) + std::size_t(x)] != 0;
  }

 private:
  int m_width = 0;
  int m_height = 0;
  int m_channels = 0;
  Precision m_precision = Precision::f32;
  std::vector<std::uint8_t, detail::CountingAllocator<std::uint8_t>> m_bytes;
  std::vector<std::uint8_t> m_mask;
};

}  // namespace furrow::map
