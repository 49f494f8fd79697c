// furrow_bench_codecs FILE.exr [--repeats R] [--threads T] [--tile N] [--codecs LIST]
//                    [--precisions LIST] [--json OUT]
//
// What each OpenEXR codec costs on a file furrow writes (a detail file of `furrow extract`, a
// frame's normal map): every layer of FILE is written again with each codec, as float and as
// half, then read back. Prints per codec and precision the file size, the encode and decode
// times (median of R) and whether the values came back exactly; the ratios are against zip, the
// default; zip-1 and zip-9 are zip at those zlib levels (OpenEXR's default is 4). `--tile N` writes
// N x N tiles, as `furrow extract` writes its detail files (64): the codecs compare differently on
// tiles than on scanlines. The data decides the sizes: run it on a real file
// (docs/performance.md 6.3).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "furrow/error.hpp"
#include "furrow/map/exr_io.hpp"

using namespace furrow;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::string file, json, only_codecs, only_precisions;
  int repeats = 3, threads = 0, tile = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--repeats" && has_value)
      repeats = std::atoi(argv[++i]);
    else if (a == "--threads" && has_value)
      threads = std::atoi(argv[++i]);
    else if (a == "--tile" && has_value)
      tile = std::atoi(argv[++i]);
    else if (a == "--codecs" && has_value)
      only_codecs = "," + std::string(argv[++i]) + ",";  // e.g. zip,zip-1,none
    else if (a == "--precisions" && has_value)
      only_precisions = "," + std::string(argv[++i]) + ",";  // float, half or both
    else if (a == "--json" && has_value)
      json = argv[++i];
    else if (file.empty() && a.rfind("--", 0) != 0)
      file = a;
    else {
      std::fprintf(stderr, "furrow_bench_codecs: unknown option or missing value: %s\n", argv[i]);
      return 2;
    }
  }
  if (file.empty() || repeats < 1 || tile < 0) {
    std::fprintf(stderr,
                 "usage: furrow_bench_codecs FILE.exr [--repeats R] [--threads T] "
                 "[--tile N] [--codecs zip,zip-1,...] [--precisions float,half] [--json OUT]\n");
    return 2;
  }
  try {
    if (threads > 0) map::set_exr_threads(threads);
    const auto names = map::list_exr_layers(file);
    const auto layers = map::read_exr_layers(file, names, map::Precision::f32);
    std::size_t values = 0;
    for (const auto& l : layers) values += l.map.value_count();
    std::printf("%s: %zu layers, %d x %d, %.1f M values; %d repeats, EXR threads %d, %s\n",
                file.c_str(), layers.size(), layers[0].map.width(), layers[0].map.height(),
                double(values) / 1e6, repeats, threads,
                tile > 0 ? (std::to_string(tile) + " x " + std::to_string(tile) + " tiles").c_str()
                         : "scanlines");
    std::printf("%-8s %-6s %12s %8s %11s %11s %6s %s\n", "codec", "stored", "MB", "ratio",
                "encode ms", "decode ms", "exact", "vs zip (size, encode, decode)");
    const std::string temp = (std::filesystem::temp_directory_path() /
                              ("furrow_bench_codecs_" + std::to_string(getpid()) + ".exr"))
                                 .string();
    std::ofstream out;
    if (!json.empty()) out.open(json);
    struct Row {
      double mb, enc, dec;
    };
    for (const auto precision : {map::Precision::f32, map::Precision::f16}) {
      const std::string precision_name = precision == map::Precision::f32 ? "float" : "half";
      if (!only_precisions.empty() &&
          only_precisions.find("," + precision_name + ",") == std::string::npos)
        continue;
      // Half storage is compared against the half values: what a lossless codec must return.
      std::vector<map::NamedLayer> reference = layers;
      if (precision == map::Precision::f16)
        for (auto& l : reference)
          l.map = l.map.converted(map::Precision::f16).converted(map::Precision::f32);
      Row zip{0, 0, 0};
      // zip and zips at zlib levels 1 and 9 besides OpenEXR's default (4): the level trades
      // encode time for size, and decoding costs about the same at every level.
      struct Codec {
        map::ExrCompression codec;
        int level;
      };
      const Codec codecs[] = {{map::ExrCompression::zip, 0},  {map::ExrCompression::zip, 1},
                              {map::ExrCompression::zip, 9},  {map::ExrCompression::none, 0},
                              {map::ExrCompression::rle, 0},  {map::ExrCompression::zips, 0},
                              {map::ExrCompression::zips, 1}, {map::ExrCompression::piz, 0},
                              {map::ExrCompression::pxr24, 0}};
      for (const auto& [codec, level] : codecs) {
        map::ExrWriteOptions w;
        w.precision = precision;
        w.compression = codec;
        w.zip_level = level;
        const std::string label =
            std::string(map::to_string(codec)) + (level > 0 ? "-" + std::to_string(level) : "");
        if (!only_codecs.empty() && only_codecs.find("," + label + ",") == std::string::npos)
          continue;
        w.tiled = tile > 0;
        w.tile_width = w.tile_height = std::max(tile, 1);
        std::vector<double> enc, dec;
        std::vector<map::NamedLayer> back;
        for (int r = 0; r < repeats; ++r) {
          auto t0 = std::chrono::steady_clock::now();
          map::write_exr(temp, layers, w);
          auto t1 = std::chrono::steady_clock::now();
          back = map::read_exr_layers(temp, names, map::Precision::f32);
          auto t2 = std::chrono::steady_clock::now();
          enc.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
          dec.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
        }
        double worst = 0;
        for (std::size_t l = 0; l < back.size(); ++l) {
          const float* a = back[l].map.f32();
          const float* b = reference[l].map.f32();
          const std::size_t n = back[l].map.value_count();
          for (std::size_t k = 0; k < n; ++k)
            worst = std::max(worst, double(std::abs(a[k] - b[k])));
        }
        const Row row{double(std::filesystem::file_size(temp)) / 1e6, median(enc), median(dec)};
        if (codec == map::ExrCompression::zip && level == 0) zip = row;
        const char* stored = precision == map::Precision::f32 ? "float" : "half";
        char exact[32];
        if (worst == 0)
          std::snprintf(exact, sizeof exact, "yes");
        else
          std::snprintf(exact, sizeof exact, "%.1e", worst);
        std::printf("%-8s %-6s %12.1f %8.2f %11.0f %11.0f %6s ", label.c_str(), stored, row.mb,
                    double(values) * (precision == map::Precision::f32 ? 4 : 2) / 1e6 / row.mb,
                    row.enc, row.dec, exact);
        if (zip.mb > 0)  // zip itself was measured (not left out by --codecs)
          std::printf("%.2fx %.2fx %.2fx\n", row.mb / zip.mb, row.enc / zip.enc, row.dec / zip.dec);
        else
          std::printf("-\n");
        std::fflush(stdout);
        if (out)
          out << "{\"codec\":\"" << label << "\",\"stored\":\"" << stored << "\",\"mb\":" << row.mb
              << ",\"encode_ms\":" << row.enc << ",\"decode_ms\":" << row.dec
              << ",\"max_error\":" << worst << "}\n";
      }
    }
    std::filesystem::remove(temp);
  } catch (const Error& e) {
    std::fprintf(stderr, "furrow_bench_codecs: %s\n", e.what());
    return int(e.code());
  }
  return 0;
}
