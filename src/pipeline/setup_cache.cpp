#include "furrow/pipeline/setup_cache.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "furrow/error.hpp"
#include "furrow/map/content_hash.hpp"
#include "furrow/pipeline/job_fingerprint.hpp"
#include "furrow/pipeline/names.hpp"
#include "furrow/temporary_files.hpp"

namespace furrow::pipeline {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr const char* k_artifact_file = "artifact.json";
constexpr const char* k_shapes_magic = "furrow-shapes-1";  // 15 characters, then a zero

bool placed_here(const FacePlacement& p) {
  return !p.landmarks.empty() || p.place.has_value();
}

double age_seconds(const fs::path& p) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  if (ec) return 0;
  return std::chrono::duration<double>(fs::file_time_type::clock::now() - t).count();
}

// Whether the lock at `path` may be broken: its process is gone (this host), it is older than
// k_stale_lock_hours, or it has stayed unreadable for a minute.
bool stale_lock(const fs::path& path, std::string* holder = nullptr) {
  std::ifstream in(path);
  std::string host;
  long pid = 0;
  long long started = 0;
  if (!(in >> host >> pid >> started)) return age_seconds(path) > 60;
  if (holder) *holder = host + " (pid " + std::to_string(pid) + ")";
  if (age_seconds(path) > k_stale_lock_hours * 3600) return true;
  if (host == temporary_host() && pid > 0 && kill(pid_t(pid), 0) != 0 && errno == ESRCH)
    return true;
  return false;
}

bool try_lock(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) return false;
  const std::string text = temporary_host() + " " + std::to_string(getpid()) + " " +
                           std::to_string(static_cast<long long>(std::time(nullptr))) + "\n";
  const bool ok = ::write(fd, text.data(), text.size()) == ssize_t(text.size());
  ::close(fd);
  if (!ok) {
    std::error_code ec;
    fs::remove(path, ec);
  }
  return ok;
}

// Whether `name` is one this cache gives an artifact's folder, KIND-KEY with the key 32 hex
// digits (examples-463ced910b135d0795e406ac6d06c182): listing and pruning touch only those and
// their locks, never other files of the folder they are given (a mistyped --cache .).
bool artifact_name(const std::string& name) {
  static const std::regex pattern("[a-z]+-[0-9a-f]{32}");
  return std::regex_match(name, pattern);
}

// Whether `folder` holds an artifact of this cache: its record says the format.
bool is_artifact(const fs::path& folder) {
  std::ifstream in(folder / k_artifact_file);
  if (!in) return false;
  try {
    const auto j = json::parse(in);
    return j.is_object() && j.value("format", "") == "furrow-cache-artifact";
  } catch (const json::exception&) {
    return false;
  }
}

// The artifact's files as its record lists them, each of its recorded size; false if it is
// not there or not whole.
bool artifact_whole(const fs::path& folder, std::string* why = nullptr) {
  std::ifstream in(folder / k_artifact_file);
  if (!in) return false;
  try {
    const auto j = json::parse(in);
    for (const auto& f : j.at("files")) {
      std::error_code ec;
      const auto bytes = fs::file_size(folder / f.at("name").get<std::string>(), ec);
      if (ec || bytes != f.at("bytes").get<std::uint64_t>()) {
        if (why) *why = f.at("name").get<std::string>() + " is missing or of another size";
        return false;
      }
    }
    return true;
  } catch (const json::exception&) {
    if (why) *why = std::string(k_artifact_file) + " is not a record";
    return false;
  }
}

// A file of the cache into the job's output folder for the user (as a run that made it would
// have left it): a hard link where the file system allows one, else a copy. Files are only ever
// replaced by a rename, never changed in place, so the link cannot change the cached file.
void place_copy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  // A link placed by an earlier run: renaming another link of the same file onto it would do
  // nothing (POSIX rename) and leave the temporary behind.
  if (fs::exists(to, ec) && fs::equivalent(from, to, ec)) return;
  fs::create_directories(to.parent_path(), ec);
  remove_stale_temporaries(to.parent_path());
  const fs::path temp = temporary_path_for(to);
  fs::create_hard_link(from, temp, ec);
  if (ec) {
    ec.clear();
    fs::copy_file(from, temp, fs::copy_options::overwrite_existing, ec);
  }
  if (!ec) fs::rename(temp, to, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(temp, ignore);
    throw OutputError("cannot place '" + from.string() + "' at '" + to.string() +
                      "': " + ec.message());
  }
}

std::uint64_t folder_bytes(const fs::path& folder) {
  std::uint64_t bytes = 0;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) bytes += it->file_size(ec);
  return bytes;
}

}  // namespace

std::string default_cache_folder() {
  if (const char* c = std::getenv("FURROW_CACHE"); c && *c) return c;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return (fs::path(x) / "furrow").string();
  if (const char* h = std::getenv("HOME"); h && *h)
    return (fs::path(h) / ".cache" / "furrow").string();
  return ".furrow-cache";
}

CachedSetup::CachedSetup(const SetupCacheOptions& options, Job& job, const std::string& device,
                         const Log& log, const Cancelled& cancelled)
    : m_options(options), m_log(log) {
  const auto say = [&](const std::string& s) {
    if (m_log) m_log(s);
  };
  m_parts[0].kind = "examples";
  m_parts[1].kind = "target";
  m_parts[2].kind = "shapes";
  if (options.folder.empty()) return;
  std::error_code ec;
  fs::create_directories(options.folder, ec);
  if (!fs::is_directory(options.folder))
    throw OutputError("cannot create the setup cache folder '" + options.folder + "'");
  remove_stale_temporaries(options.folder);
  const fs::path out(job.output_folder);
  const bool keeps = job.keep_intermediates && !job.output_folder.empty();

  Part& ex = m_parts[0];
  ex.fingerprint = examples_fingerprint(job, device);
  if (!job.has_details())
    for (const auto& e : job.expressions)
      ex.files.push_back({path_inside((out / "details").string(), "detail_" + e.name + ".exr"),
                          "detail_" + e.name + ".exr"});
  if (placed_here(job.neutral_placement)) {
    ex.files.push_back({(out / "neutral.atlas.json").string(), "neutral.atlas.json"});
    if (job.neutral_placement.place)
      ex.files.push_back({(out / "neutral.landmarks.json").string(), "neutral.landmarks.json"});
  }
  Part& tg = m_parts[1];
  tg.fingerprint = target_fingerprint(job);
  if (placed_here(job.target_placement)) {
    tg.files.push_back({(out / "target.atlas.json").string(), "target.atlas.json"});
    if (job.target_placement.place)
      tg.files.push_back({(out / "target.landmarks.json").string(), "target.landmarks.json"});
  }

  m_target_key = map::sha256_hex(tg.fingerprint).substr(0, 32);
  Part& sh = m_parts[2];
  sh.fingerprint = setup_fingerprint(job, device);

  for (Part& p : m_parts) {
    // The shapes are written by publish() itself; the others are files the run leaves in its
    // output folder.
    p.cacheable = p.kind == "shapes" || (keeps && !p.files.empty());
    if (!p.cacheable) continue;
    p.key = map::sha256_hex(p.fingerprint).substr(0, 32);
    p.folder = (fs::path(options.folder) / (p.kind + "-" + p.key)).string();
    const fs::path lock = p.folder + ".lock";
    bool waited = false;
    for (;;) {
      std::string why;
      if (artifact_whole(p.folder, &why)) {
        p.hit = true;
        break;
      }
      if (fs::exists(p.folder) && !why.empty()) {
        say("warning: the cached " + p.kind + " " + p.folder + " is damaged (" + why +
            "): made again");
        fs::remove_all(p.folder, ec);
      }
      if (try_lock(lock)) {
        p.lock = lock.string();
        if (artifact_whole(p.folder)) {  // published while the lock was being taken
          p.hit = true;
          fs::remove(lock, ec);
          p.lock.clear();
        }
        break;
      }
      std::string holder = "another process";
      if (stale_lock(lock, &holder)) {
        say("breaking the stale lock " + lock.string() + " of " + holder);
        fs::remove(lock, ec);
        continue;
      }
      if (!waited) say("waiting for " + holder + ", which is making the cached " + p.kind);
      waited = true;
      if (cancelled && cancelled())
        throw Error(ExitCode::cancelled, "cancelled while waiting for the cached " + p.kind);
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
  }

  if (ex.hit) {
    for (auto& e : job.expressions)
      if (e.details.empty())
        e.details = (fs::path(ex.folder) / ("detail_" + e.name + ".exr")).string();
    if (placed_here(job.neutral_placement)) {
      FacePlacement p;
      p.correspondence = (fs::path(ex.folder) / "neutral.atlas.json").string();
      job.neutral_placement = p;
    }
    say("examples' details and placement from the setup cache: " + ex.folder);
  }
  if (tg.hit) {
    FacePlacement p;
    p.correspondence = (fs::path(tg.folder) / "target.atlas.json").string();
    job.target_placement = p;
    say("target's placement from the setup cache: " + tg.folder);
  }
  // The output folder as a run that made them would leave it, and the artifacts' last use.
  for (Part& p : m_parts)
    if (p.hit) {
      for (const auto& [path, name] : p.files) place_copy(fs::path(p.folder) / name, path);
      fs::last_write_time(fs::path(p.folder) / k_artifact_file, fs::file_time_type::clock::now(),
                          ec);
    }
}

CachedSetup::~CachedSetup() {
  for (Part& p : m_parts)
    if (!p.lock.empty()) {
      std::error_code ec;
      fs::remove(p.lock, ec);
    }
}

std::string CachedSetup::binding_folder() const {
  if (m_options.folder.empty() || m_target_key.empty()) return "";
  const fs::path folder = fs::path(m_options.folder) / ("bindings-" + m_target_key);
  std::error_code ec;
  if (!fs::exists(folder / k_artifact_file)) {
    // An artifact whose files (one a binding's options) are added later, each renamed into
    // place whole; its record lists none, so that it is whole as soon as it is there.
    const fs::path temp = temporary_path_for(folder);
    fs::create_directories(temp, ec);
    json j;
    j["format"] = "furrow-cache-artifact";
    j["version"] = 1;
    j["kind"] = "bindings";
    j["key"] = m_target_key;
    j["files"] = json::array();
    std::ofstream(temp / k_artifact_file) << j.dump(1) << "\n";
    fs::rename(temp, folder, ec);  // fails when another process made it first
    if (ec) fs::remove_all(temp, ec);
  }
  if (!fs::exists(folder / k_artifact_file)) return "";
  fs::last_write_time(folder / k_artifact_file, fs::file_time_type::clock::now(), ec);
  return folder.string();
}

std::optional<std::vector<std::vector<mesh::Vec3>>> CachedSetup::shapes() const {
  const Part& p = m_parts[2];
  if (!p.hit) return std::nullopt;
  const std::string path = (fs::path(p.folder) / "shapes.bin").string();
  std::ifstream in(path, std::ios::binary);
  char magic[16] = {0};
  std::uint64_t count = 0, vertices = 0;
  in.read(magic, sizeof magic);
  in.read(reinterpret_cast<char*>(&count), sizeof count);
  in.read(reinterpret_cast<char*>(&vertices), sizeof vertices);
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (!in || std::string(magic, 15) != k_shapes_magic || ec || count > (1u << 20) ||
      vertices > (1ull << 32) ||
      bytes != sizeof magic + 2 * sizeof count + count * vertices * sizeof(mesh::Vec3))
    throw InputError("the setup cache's '" + path + "' is not a shapes file of its size; " +
                     "remove it (furrow cache --prune --max-gb 0 empties the cache)");
  std::vector<std::vector<mesh::Vec3>> shapes(count, std::vector<mesh::Vec3>(vertices));
  for (auto& shape : shapes)
    in.read(reinterpret_cast<char*>(shape.data()), std::streamsize(vertices * sizeof(mesh::Vec3)));
  if (!in) throw InputError("reading the setup cache's '" + path + "' failed");
  return shapes;
}

void CachedSetup::publish(const std::vector<std::vector<mesh::Vec3>>& shapes) {
  bool published = false;
  for (Part& p : m_parts) {
    if (!p.cacheable || p.hit || p.lock.empty()) continue;
    std::error_code ec;
    bool all = true;
    for (const auto& f : p.files) all = all && fs::is_regular_file(f.first, ec);
    if (all) {
      const fs::path temp = temporary_path_for(p.folder);
      fs::create_directories(temp, ec);
      json files = json::array();
      try {
        if (p.kind == "shapes") {
          // The shapes as the setup holds them, doubles in this machine's byte order (the
          // fingerprint names the device, so the artifact is read where it was made).
          std::ofstream out(temp / "shapes.bin", std::ios::binary);
          char magic[16] = {0};
          std::copy(k_shapes_magic, k_shapes_magic + 15, magic);
          const std::uint64_t count = shapes.size(),
                              vertices = shapes.empty() ? 0 : shapes[0].size();
          out.write(magic, sizeof magic);
          out.write(reinterpret_cast<const char*>(&count), sizeof count);
          out.write(reinterpret_cast<const char*>(&vertices), sizeof vertices);
          for (const auto& shape : shapes)
            out.write(reinterpret_cast<const char*>(shape.data()),
                      std::streamsize(shape.size() * sizeof(mesh::Vec3)));
          out.close();
          if (!out) throw fs::filesystem_error("writing the shapes failed", temp, ec);
          const auto h = map::hash_file((temp / "shapes.bin").string());
          files.push_back({{"name", "shapes.bin"}, {"bytes", h.bytes}, {"sha256", h.sha256}});
        }
        for (const auto& [path, name] : p.files) {
          fs::copy_file(path, temp / name, fs::copy_options::overwrite_existing);
          const auto h = map::hash_file((temp / name).string());
          files.push_back({{"name", name}, {"bytes", h.bytes}, {"sha256", h.sha256}});
        }
        json j;
        j["format"] = "furrow-cache-artifact";
        j["version"] = 1;
        j["kind"] = p.kind;
        j["key"] = p.key;
        j["made_by"] = {{"host", temporary_host()},
                        {"pid", long(getpid())},
                        {"time", static_cast<long long>(std::time(nullptr))}};
        j["files"] = files;
        j["fingerprint"] = json::parse(p.fingerprint);
        std::ofstream(temp / k_artifact_file) << j.dump(1) << "\n";
        fs::rename(temp, p.folder, ec);  // fails when another process published it first
        if (ec)
          fs::remove_all(temp, ec);
        else
          published = true;
        if (m_log) m_log("the setup cache's " + p.kind + " made: " + p.folder);
      } catch (const fs::filesystem_error& e) {
        fs::remove_all(temp, ec);
        if (m_log)
          m_log("warning: cannot cache the " + p.kind + " in " + p.folder + ": " + e.what());
      }
    }
    fs::remove(p.lock, ec);
    p.lock.clear();
  }
  if (published) {
    const auto r = prune_cache(m_options.folder, m_options.max_bytes);
    if (r.removed > 0 && m_log)
      m_log("setup cache over its size: " + std::to_string(r.removed) +
            " artifact(s) used longest ago removed (" + std::to_string(r.freed_bytes / 1000000) +
            " MB)");
  }
}

std::vector<CacheArtifact> list_cache(const std::string& folder) {
  std::vector<CacheArtifact> out;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const auto dash = name.find('-');
    if (!it->is_directory(ec) || !artifact_name(name) || !is_artifact(it->path())) continue;
    CacheArtifact a;
    a.kind = name.substr(0, dash);
    a.key = name.substr(dash + 1);
    a.folder = it->path().string();
    a.bytes = folder_bytes(it->path());
    a.days_since_use = age_seconds(it->path() / k_artifact_file) / 86400.0;
    out.push_back(a);
  }
  std::sort(out.begin(), out.end(), [](const CacheArtifact& a, const CacheArtifact& b) {
    return a.days_since_use < b.days_since_use;
  });
  return out;
}

PruneResult prune_cache(const std::string& folder, std::uint64_t max_bytes) {
  PruneResult r;
  // Now, not once per process: a long batch prunes after every artifact it makes, and chunks
  // may have died since.
  r.temporaries = std::size_t(remove_stale_temporaries_now(folder));
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".lock" && artifact_name(it->path().stem().string()) &&
        stale_lock(it->path())) {
      fs::remove(it->path(), ec);
      ++r.stale_locks;
    }
  std::uint64_t total = 0;
  for (const auto& a : list_cache(folder)) {  // most recently used first
    if (total + a.bytes <= max_bytes) {
      total += a.bytes;
      ++r.kept;
      continue;
    }
    // Not while a process holds its lock (it is being made again).
    if (fs::exists(a.folder + ".lock")) {
      total += a.bytes;
      ++r.kept;
      continue;
    }
    fs::remove_all(a.folder, ec);
    ++r.removed;
    r.freed_bytes += a.bytes;
  }
  r.kept_bytes = total;
  return r;
}

}  // namespace furrow::pipeline
