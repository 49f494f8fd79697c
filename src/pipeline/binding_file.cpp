#include "binding_file.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include "furrow/temporary_files.hpp"

namespace furrow::pipeline::detail {
namespace fs = std::filesystem;

namespace {

// 2: the padding plans hold their rounds; 3: the own-UV tables of the target's other UDIM
// tiles; 4: the resampling's taps kept on the surface (src/mesh/atlas_taps.hpp).
constexpr char k_magic[16] = "furrow-binding4";

class Writer {
 public:
  explicit Writer(std::ofstream& out) : m_out(out) {}
  void raw(const void* p, std::size_t n) {
    m_out.write(static_cast<const char*>(p), std::streamsize(n));
  }
  void u64(std::uint64_t v) { raw(&v, sizeof v); }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    u64(v.size());
    raw(v.data(), v.size() * sizeof(T));
  }
  void pad(const mesh::PadPlan& p) {
    vec(p.texel);
    vec(p.begin);
    vec(p.source);
    vec(p.round);
  }
  void own(const mesh::TexelBinding& own, const mesh::ResampleTable& t,
           const map::Map& own_support) {
    texels(own);
    u64(std::uint64_t(t.size));
    u64(std::uint64_t(t.atlas_width));
    u64(std::uint64_t(t.atlas_height));
    vec(t.texel);
    vec(t.tap);
    vec(t.fraction);
    pad(t.pad);
    image(own_support);
  }
  void texels(const mesh::TexelBinding& b) {
    u64(std::uint64_t(b.size));
    u64(std::uint64_t(b.padding));
    vec(b.texel);
    vec(b.triangle);
    vec(b.corner);
    vec(b.weight);
    pad(b.pad);
  }
  void image(const map::Map& m) {
    u64(std::uint64_t(m.width()));
    u64(std::uint64_t(m.height()));
    u64(std::uint64_t(m.channels()));
    u64(m.precision() == map::Precision::f16 ? 1 : 0);
    raw(m.data(), m.byte_size());
  }

 private:
  std::ofstream& m_out;
};

// Every count is checked against the bytes left before anything is reserved.
class Reader {
 public:
  Reader(std::ifstream& in, std::uint64_t bytes) : m_in(in), m_left(bytes) {}
  bool raw(void* p, std::uint64_t n) {
    if (n > m_left) return false;
    m_in.read(static_cast<char*>(p), std::streamsize(n));
    m_left -= n;
    return bool(m_in);
  }
  bool u64(std::uint64_t& v) { return raw(&v, sizeof v); }
  bool small(int& v) {
    std::uint64_t u = 0;
    if (!u64(u) || u > (1u << 30)) return false;
    v = int(u);
    return true;
  }
  template <class T>
  bool vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    if (!u64(n) || n > m_left / sizeof(T)) return false;
    v.resize(n);
    return raw(v.data(), n * sizeof(T));
  }
  bool pad(mesh::PadPlan& p) {
    return vec(p.texel) && vec(p.begin) && vec(p.source) && vec(p.round) && consistent(p);
  }
  // A plan the device can follow without reading outside its arrays: rounds and sources in
  // order and within their arrays (the cache's files are ours, but a file may be cut short).
  static bool consistent(const mesh::PadPlan& p) {
    if (p.begin.size() != p.texel.size() + 1 || p.round.empty() || p.round.front() != 0 ||
        p.round.back() != p.texel.size() || p.begin.front() != 0 ||
        p.begin.back() != p.source.size())
      return false;
    for (std::size_t i = 1; i < p.begin.size(); ++i)
      if (p.begin[i] < p.begin[i - 1]) return false;
    for (std::size_t i = 1; i < p.round.size(); ++i)
      if (p.round[i] < p.round[i - 1]) return false;
    return true;
  }
  // One tile's own-UV tables; the resampling's taps inside the atlas map, its texels inside
  // the own map.
  bool own(mesh::TexelBinding& own, mesh::ResampleTable& t, map::Map& own_support) {
    if (!texels(own) || !small(t.size) || !small(t.atlas_width) || !small(t.atlas_height) ||
        !vec(t.texel) || !vec(t.tap) || !vec(t.fraction) || !pad(t.pad))
      return false;
    if (t.tap.size() != t.texel.size() || t.fraction.size() != t.texel.size() ||
        !inside(t.texel, t.size) || !inside(t.pad.texel, t.size) || !inside(t.pad.source, t.size))
      return false;
    const std::uint64_t atlas_texels = std::uint64_t(t.atlas_width) * std::uint64_t(t.atlas_height);
    for (const auto& taps : t.tap)
      for (std::uint32_t i : taps)
        if (i >= atlas_texels) return false;
    return image(own_support);
  }
  bool texels(mesh::TexelBinding& b) {
    return small(b.size) && small(b.padding) && vec(b.texel) && vec(b.triangle) && vec(b.corner) &&
           vec(b.weight) && pad(b.pad) && b.triangle.size() == b.texel.size() &&
           b.corner.size() == b.texel.size() && b.weight.size() == b.texel.size() &&
           inside(b.texel, b.size) && inside(b.pad.texel, b.size) && inside(b.pad.source, b.size);
  }
  // Every texel index inside a size x size map.
  static bool inside(const std::vector<std::uint32_t>& texels, int size) {
    const std::uint64_t n = std::uint64_t(size) * std::uint64_t(size);
    for (std::uint32_t t : texels)
      if (t >= n) return false;
    return true;
  }
  bool image(map::Map& m) {
    int w = 0, h = 0, c = 0, half = 0;
    if (!small(w) || !small(h) || !small(c) || !small(half) || c > 16 || half > 1) return false;
    if (std::uint64_t(w) * std::uint64_t(h) * std::uint64_t(c) * (half ? 2 : 4) > m_left)
      return false;
    m = map::Map(w, h, c, half ? map::Precision::f16 : map::Precision::f32);
    return raw(m.data(), m.byte_size());
  }
  bool done() const { return m_left == 0; }

 private:
  std::ifstream& m_in;
  std::uint64_t m_left;
};

}  // namespace

bool write_binding_file(const std::string& path, const TransferSetup::Binding& b) {
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  const fs::path temp = temporary_path_for(path);
  {
    std::ofstream out(temp, std::ios::binary);
    if (!out) return false;
    Writer w(out);
    w.raw(k_magic, sizeof k_magic);
    w.texels(b.atlas);
    w.image(b.support);
    w.image(b.transfer);
    w.u64(b.region_weights.size());
    for (const auto& m : b.region_weights) w.image(m);
    w.own(b.own, b.own_from_atlas, b.own_support);
    w.u64(b.other_tiles.size());
    for (const auto& t : b.other_tiles) {
      w.u64(std::uint64_t(t.tile));
      w.own(t.own, t.own_from_atlas, t.own_support);
    }
    out.close();
    if (!out) {
      fs::remove(temp, ec);
      return false;
    }
  }
  fs::rename(temp, path, ec);
  if (ec) fs::remove(temp, ec);
  return !ec;
}

bool read_binding_file(const std::string& path, TransferSetup::Binding& b) {
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (ec) return false;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  Reader r(in, bytes);
  char magic[sizeof k_magic] = {0};
  if (!r.raw(magic, sizeof magic) || std::memcmp(magic, k_magic, sizeof magic) != 0) return false;
  std::uint64_t regions = 0, tiles = 0;
  if (!r.texels(b.atlas) || !r.image(b.support) || !r.image(b.transfer) || !r.u64(regions) ||
      regions > 4096)
    return false;
  b.region_weights.resize(regions);
  for (auto& m : b.region_weights)
    if (!r.image(m)) return false;
  if (!r.own(b.own, b.own_from_atlas, b.own_support) || !r.u64(tiles) || tiles > 999) return false;
  b.other_tiles.resize(tiles);
  for (auto& t : b.other_tiles) {
    std::uint64_t tile = 0;
    if (!r.u64(tile) || !mesh::is_udim_tile(int(tile)) || tile > 1999 ||
        !r.own(t.own, t.own_from_atlas, t.own_support))
      return false;
    t.tile = int(tile);
  }
  return r.done();
}

}  // namespace furrow::pipeline::detail
