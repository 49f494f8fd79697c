// The names of furrow's temporary files, and the removal of those a killed run left behind.
//
// Every output is written to a temporary in its destination's folder and renamed into place
// (map/atomic_file.hpp; the trace and the program cache, below the map layer, do the same).
// A temporary is named ".NAME.furrow-tmp.HOST.PID.N": HOST is this machine's name (characters
// other than letters, digits, '-' and '_' as '_'), PID the writing process, N a counter. A run
// killed with SIGKILL leaves its temporaries; the next run that writes into that folder removes
// those of processes that no longer run on its own host. Temporaries of other hosts (a shared
// file system) are left alone: whether their process lives cannot be told from here.
// Header-only, with no dependency, so that every layer can use it.
#pragma once

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <mutex>
#include <set>
#include <string>

namespace furrow {

constexpr const char* k_temporary_marker = ".furrow-tmp.";

// This machine's name as temporaries carry it.
inline const std::string& temporary_host() {
  static const std::string host = [] {
    char name[256] = {0};
    if (gethostname(name, sizeof name - 1) != 0 || name[0] == 0) return std::string("host");
    std::string h = name;
    for (char& c : h)
      if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
            c == '-' || c == '_'))
        c = '_';
    return h;
  }();
  return host;
}

// The temporary for `final_path`, in its folder: ".NAME.furrow-tmp.HOST.PID.N". NAME is cut
// where the whole would pass a file name's 255 bytes, so that any name a file system takes can
// be written (the temporary stays unique by its process and counter).
inline std::filesystem::path temporary_path_for(const std::filesystem::path& final_path) {
  static std::atomic<unsigned> counter{0};  // one process may write one file from several threads
  const std::filesystem::path folder =
      final_path.has_parent_path() ? final_path.parent_path() : std::filesystem::path(".");
  const std::string tail = k_temporary_marker + temporary_host() + "." + std::to_string(getpid()) +
                           "." + std::to_string(counter++);
  std::string name = final_path.filename().string();
  constexpr std::size_t k_name_max = 255;
  if (1 + name.size() + tail.size() > k_name_max)
    name.resize(tail.size() + 1 < k_name_max ? k_name_max - 1 - tail.size() : 0);
  return folder / ("." + name + tail);
}

// The host and process of a temporary's name; false when `name` is not one.
inline bool parse_temporary_name(const std::string& name, std::string& host, long& pid) {
  const auto marker = name.rfind(k_temporary_marker);
  if (name.empty() || name[0] != '.' || marker == std::string::npos) return false;
  const std::string rest = name.substr(marker + std::char_traits<char>::length(k_temporary_marker));
  const auto dot2 = rest.rfind('.');
  if (dot2 == std::string::npos || dot2 == 0) return false;
  const auto dot1 = rest.rfind('.', dot2 - 1);
  if (dot1 == std::string::npos || dot1 == 0) return false;
  host = rest.substr(0, dot1);
  const std::string pid_text = rest.substr(dot1 + 1, dot2 - dot1 - 1);
  if (pid_text.empty() || pid_text.size() > 9 ||
      pid_text.find_first_not_of("0123456789") != std::string::npos)
    return false;
  pid = std::stol(pid_text);
  return pid > 0;
}

// Removes the temporaries in `folder` of processes of this host that no longer run, now;
// returns how many.
inline int remove_stale_temporaries_now(const std::filesystem::path& folder) {
  int removed = 0;
  std::error_code ec;
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    std::string host;
    long pid = 0;
    if (!parse_temporary_name(it->path().filename().string(), host, pid)) continue;
    if (host != temporary_host() || pid == long(getpid())) continue;
    // ESRCH: no such process. EPERM means it lives (as another user): kept.
    if (kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    if (std::filesystem::remove_all(it->path(), rm) > 0)
      ++removed;  // a file, or a folder (a cache artifact)
  }
  return removed;
}

// remove_stale_temporaries_now, each folder once per process (a run writes many files into one).
inline int remove_stale_temporaries(const std::filesystem::path& folder) {
  static std::mutex mutex;
  static std::set<std::string> done;
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::error_code ec;
    const auto key = std::filesystem::weakly_canonical(folder, ec).string();
    if (!done.insert(ec ? folder.string() : key).second) return 0;
  }
  return remove_stale_temporaries_now(folder);
}

}  // namespace furrow
