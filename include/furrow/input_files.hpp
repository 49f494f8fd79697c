// The files a command read as its inputs, so that none of its outputs replaces one: "inputs are
// never modified". The readers note each file they open (meshes, maps, landmarks,
// correspondences, sequences, job files and manifests); map::AtomicFile::commit() refuses to
// rename an output over a noted input unless the output has the input's bytes (a run that
// writes again the correspondence it was given changes nothing). The guard is on only where a
// command turns it on (tools/furrow/main.cpp): a library caller or a test may rewrite its own
// files. Paths are compared canonical (links resolved), so a link to an input is the input.
// Header-only, with no dependency, so that every layer can use it.
#pragma once

#include <filesystem>
#include <mutex>
#include <set>
#include <string>

namespace furrow {

namespace detail {
struct InputFiles {
  std::mutex mutex;
  std::set<std::string> paths;
  bool guarded = false;
};
inline InputFiles& input_files() {
  static InputFiles files;
  return files;
}
inline std::string canonical_path(const std::string& path) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(std::filesystem::absolute(path, ec), ec);
  return ec ? path : p.string();
}
}  // namespace detail

// From now on, outputs may not replace the inputs noted (with other bytes).
inline void guard_input_files(bool on = true) {
  auto& f = detail::input_files();
  const std::lock_guard<std::mutex> lock(f.mutex);
  f.guarded = on;
}

inline void note_input_file(const std::string& path) {
  const std::string canonical = detail::canonical_path(path);
  auto& f = detail::input_files();
  const std::lock_guard<std::mutex> lock(f.mutex);
  f.paths.insert(canonical);
}

// Whether `path` is a noted input and the guard is on.
inline bool is_guarded_input_file(const std::string& path) {
  const std::string canonical = detail::canonical_path(path);
  auto& f = detail::input_files();
  const std::lock_guard<std::mutex> lock(f.mutex);
  return f.guarded && f.paths.count(canonical) > 0;
}

}  // namespace furrow
