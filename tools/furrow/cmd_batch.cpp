// furrow batch MANIFEST.json: many takes (docs/jobs.md "Batches", pipeline/batch.hpp), their
// setups shared through the setup cache, their frames resumable and split into chunks: one chunk
// per process (--chunk, or a Slurm array task's SLURM_ARRAY_TASK_ID), every chunk here (the
// default), or every chunk in --jobs processes at once. --setup fills the cache alone (a
// cluster's setup job); --status says from the frames' records what is done.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include "cache_options.hpp"
#include "command.hpp"
#include "frames_in_flight.hpp"
#include "furrow/error.hpp"
#include "furrow/pipeline/batch.hpp"
#include "furrow/pipeline/frame_record.hpp"
#include "furrow/pipeline/job_fingerprint.hpp"
#include "furrow/pipeline/run_job.hpp"
#include "results.hpp"
#include "schedule_options.hpp"

extern char** environ;

namespace furrow::tools {
namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// An exit code worth a retry (the device, an output, a cancellation), rather than bad input.
bool retryable(ExitCode c) {
  return c == ExitCode::device || c == ExitCode::output || c == ExitCode::cancelled;
}

// Of two failures, the code the chunk exits with: a retryable one first, so that a retry also
// makes the frames that did not fail for good.
ExitCode worse(ExitCode a, ExitCode b) {
  if (a == ExitCode::ok) return b;
  if (b == ExitCode::ok) return a;
  if (retryable(a) != retryable(b)) return retryable(a) ? a : b;
  return a;
}

std::size_t parse_count(const std::string& text, const std::string& what, std::size_t least) {
  std::size_t value = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size() ||
      value > 1000000 || value < least)
    throw UsageError(what + " is '" + text + "', expected a whole number from " +
                     std::to_string(least) + " to 1000000");
  return value;
}

struct BatchSettings {
  std::string manifest_path;
  std::size_t chunks = 0;
  std::optional<std::size_t> chunk;
  pipeline::RunJobOptions run;
};

// The setups this process has made, by setup fingerprint: takes with the same examples and
// target share one (the two made last are kept, so that memory stays that of two setups).
class SharedSetups {
 public:
  std::shared_ptr<pipeline::PreparedJob> find(const std::string& fp, std::string& made_for) {
    for (auto& e : m_entries)
      if (e.fingerprint == fp) {
        made_for = e.take;
        return e.prepared;
      }
    return nullptr;
  }
  void add(const std::string& fp, const std::string& take,
           std::shared_ptr<pipeline::PreparedJob> p) {
    if (m_entries.size() == 2) m_entries.erase(m_entries.begin());
    m_entries.push_back({fp, take, std::move(p)});
  }

 private:
  struct Entry {
    std::string fingerprint, take;
    std::shared_ptr<pipeline::PreparedJob> prepared;
  };
  std::vector<Entry> m_entries;
};

// Makes one chunk (or, without one, every frame; with setup_only, only the setups). Returns
// the exit code: ok, or the worst failure of a take (the other takes still made).
ExitCode make_chunk(const pipeline::Manifest& m, const BatchSettings& b, DeviceOptions& dev,
                    const pipeline::JobCallbacks& callbacks, bool setup_only) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::size_t> counts;
  std::vector<std::vector<int>> frames;
  // A take whose sequence cannot be read fails alone (no frames; every chunk sees the same), the
  // other takes are made.
  ExitCode code = ExitCode::ok;
  std::size_t failed = 0;
  std::vector<std::string> failures;
  std::vector<bool> unreadable(m.takes.size(), false);
  for (std::size_t t = 0; t < m.takes.size(); ++t) {
    std::vector<int> f;
    try {
      f = pipeline::take_frames(m.takes[t].job);
    } catch (const Error& e) {
      if (e.code() == ExitCode::cancelled) throw;
      unreadable[t] = true;
      ++failed;
      code = worse(code, e.code());
      failures.push_back(m.takes[t].name);
      callbacks.log("error: take " + m.takes[t].name + " failed (exit code " +
                    std::to_string(int(e.code())) + "): " + e.what());
    }
    frames.push_back(std::move(f));
    counts.push_back(frames.back().size());
  }
  std::vector<pipeline::ChunkPart> parts;
  if (setup_only || !b.chunk) {
    for (std::size_t t = 0; t < m.takes.size(); ++t) {
      pipeline::ChunkPart p{t, {}};
      if (!setup_only)
        for (std::size_t i = 0; i < counts[t]; ++i) p.indices.push_back(i);
      parts.push_back(p);
    }
  } else {
    parts = pipeline::chunk_parts(counts, *b.chunk, b.chunks);
  }
  const std::string label =
      b.chunk ? "chunk " + std::to_string(*b.chunk) + " of " + std::to_string(b.chunks) : "batch";
  std::size_t asked = 0;
  for (const auto& p : parts) asked += p.indices.size();
  if (!setup_only)
    callbacks.log(label + ": " + std::to_string(asked) + " frame(s) of " +
                  std::to_string(parts.size()) + " take(s)");

  SharedSetups shared;
  std::size_t made = 0, kept = 0;
  double frame_seconds = 0;
  for (const auto& part : parts) {
    if (unreadable[part.take]) continue;
    const pipeline::Take& take = m.takes[part.take];
    const auto say = [&](const std::string& s) { callbacks.log("take " + take.name + ": " + s); };
    try {
      pipeline::check_capture_outside_frames(take.job);
      const std::string fp = pipeline::setup_fingerprint(take.job, b.run.device);
      std::string other;
      auto prepared = shared.find(fp, other);
      if (prepared) {
        say("the setup of take " + other + " shared (the same examples, target and settings)");
      } else {
        say("setup");
        pipeline::check_udim_tiles(take.job);
        prepared = std::make_shared<pipeline::PreparedJob>(
            pipeline::prepare_job_cached(ops::Target(dev.executor()), take.job, callbacks, b.run));
        shared.add(fp, take.name, prepared);
      }
      if (setup_only) continue;
      pipeline::Job job = take.job;
      pipeline::RunJobOptions run = b.run;
      run.only = part.indices;
      // A capture fits its frames one by one: a chunk fits only its own, unless smoothing
      // joins them.
      if (!job.sequence.capture.empty() && job.sequence.smooth == 0 && b.chunk) {
        std::string list;
        for (std::size_t i : part.indices)
          list += (list.empty() ? "" : ",") + std::to_string(frames[part.take][i]);
        job.sequence.frames = list;
        run.only.clear();
        run.take_frames = frames[part.take];  // weights.csv: of the whole take
      }
      const auto source = pipeline::job_sequence(job, prepared->setup, callbacks);
      const pipeline::RenderOptions ro = pipeline::job_render_options(job, run);
      // A line per frame where stderr is a log; on a terminal, the progress bar.
      const auto s = pipeline::render_sequence(
          ops::Target(dev.executor()), prepared->setup, source, ro,
          {callbacks.frame_log ? pipeline::Progress() : callbacks.progress, callbacks.cancelled,
           callbacks.frame_log ? pipeline::Log(say) : pipeline::Log()});
      results().path(ro.out_dir);  // stdout: the frames folder of each take made (docs/cli.md)
      made += s.made;
      kept += s.kept;
      frame_seconds += s.seconds;
      // The preview sheet once the take is whole, by whichever chunk completes it.
      const std::string sheet = (fs::path(job.output_folder) / "sheet.png").string();
      if (s.weights_gathered && job.output.previews && !job.sheet.empty() && !fs::exists(sheet)) {
        pipeline::write_transfer_sheet(ops::Target(dev.executor()), prepared->setup, job.transfer,
                                       job.sheet, fs::path(job.target).filename().string(), sheet);
        say("preview sheet " + sheet);
      }
      if (s.weights_gathered) say("complete: " + ro.out_dir + "/weights.csv gathered");
    } catch (const Error& e) {
      if (e.code() == ExitCode::cancelled) throw;  // SIGTERM: stop the chunk here
      ++failed;
      code = worse(code, e.code());
      failures.push_back(take.name);
      callbacks.log("error: take " + take.name + " failed (exit code " +
                    std::to_string(int(e.code())) + "): " + e.what());
    }
  }
  if (setup_only) {
    callbacks.log("setup of " + std::to_string(m.takes.size()) + " take(s) in " +
                  fixed(since(start), 1) + " s");
  } else {
    std::string line = label + " done in " + fixed(since(start), 1) +
                       " s: " + std::to_string(made) + " frame(s) made";
    if (made) line += " (" + fixed(frame_seconds / double(made), 2) + " s a frame)";
    line += ", " + std::to_string(kept) + " kept from an earlier run, " + std::to_string(failed) +
            " take(s) failed";
    for (std::size_t i = 0; i < failures.size(); ++i) line += (i ? ", " : ": ") + failures[i];
    callbacks.log(line);
  }
  results().set("summary",
                {{"frames_made", made}, {"frames_kept", kept}, {"takes_failed", failed}});
  return code;
}

// --status: what the frames' records say, per take and per chunk.
int print_status(const pipeline::Manifest& m, const BatchSettings& b) {
  std::vector<std::size_t> counts;
  std::vector<std::vector<bool>> done;
  std::size_t total = 0, complete = 0;
  // A take that cannot be read (a bad keyframe file) is said, and the others are still counted;
  // its error is the status's (the chunks, which depend on every take's frames, are unknown).
  std::optional<Error> unreadable;
  for (const auto& t : m.takes) try {
      const std::string dir = (fs::path(t.job.output_folder) / t.job.frames_subfolder).string();
      const std::string take_fp = pipeline::take_fingerprint(t.job);
      const bool capture = !t.job.sequence.capture.empty();
      // The weights as the take's sequence has them (the records' settings name them), read once:
      // its frames are the sequence's (take_frames would read it again).
      pipeline::LoadedSequence seq;
      if (!capture) {
        pipeline::TransferSetup names_only;
        names_only.names = t.job.names();
        seq = pipeline::job_sequence(t.job, names_only);
      }
      const std::vector<int> frames = capture ? pipeline::take_frames(t.job) : seq.sequence.frames;
      std::vector<bool> d(frames.size(), false);
      std::vector<int> missing;
      for (std::size_t i = 0; i < frames.size(); ++i) {
        pipeline::FrameCheck c;
        if (capture) {
          // A capture's fitted weights are known only by fitting: the record's own settings.
          pipeline::FrameRecord r;
          c.state = pipeline::read_frame_record(dir, frames[i], r)
                        ? pipeline::check_frame(dir, frames[i], r.settings, false).state
                        : pipeline::FrameState::missing;
        } else {
          c = pipeline::check_frame(dir, frames[i],
                                    pipeline::frame_settings(take_fp, seq.sequence, i), false);
        }
        d[i] = c.state == pipeline::FrameState::complete;
        if (!d[i]) missing.push_back(frames[i]);
      }
      const std::size_t n = frames.size() - missing.size();
      std::cout << "take " << t.name << ": " << n << " of " << frames.size()
                << " frame(s) complete";
      if (!missing.empty()) std::cout << "; to make: " << pipeline::frame_list_text(missing);
      std::cout << "\n";
      total += frames.size();
      complete += n;
      counts.push_back(frames.size());
      done.push_back(d);
    } catch (const Error& e) {
      std::cout << "take " << t.name << ": cannot be read: " << e.what() << "\n";
      if (!unreadable) unreadable = e;
    }
  std::cout << complete << " of " << total << " frame(s) complete\n";
  if (unreadable) throw *unreadable;
  if (b.chunks > 0) {
    std::string incomplete;
    for (std::size_t c = 0; c < b.chunks; ++c) {
      bool whole = true;
      for (const auto& p : pipeline::chunk_parts(counts, c, b.chunks))
        for (std::size_t i : p.indices) whole = whole && done[p.take][i];
      if (!whole) incomplete += (incomplete.empty() ? "" : ",") + std::to_string(c);
    }
    // One line a script reads (tools/slurm/check.sh): the array indices to submit again.
    std::cout << "incomplete chunks: " << (incomplete.empty() ? "none" : incomplete) << "\n";
  }
  return complete == total ? 0 : int(ExitCode::incomplete);
}

// The arguments a chunk's process gets: this command's, less those that say what to run.
Args chunk_args(const Args& args, std::size_t chunk, std::size_t chunks) {
  Args out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto takes_value = [&](const char* name) {
      const std::string n = std::string("--") + name;
      if (a == n) {
        ++i;
        return true;
      }
      return a.rfind(n + "=", 0) == 0;
    };
    if (takes_value("jobs") || takes_value("chunk") || takes_value("chunks")) continue;
    if (a == "--setup") continue;
    out.push_back(a);
  }
  out.push_back("--chunk");
  out.push_back(std::to_string(chunk));
  out.push_back("--chunks");
  out.push_back(std::to_string(chunks));
  return out;
}

// --jobs: every chunk in its own process, `jobs` at once; the failed ones listed.
int run_chunks(const Args& args, const BatchSettings& b, std::size_t jobs,
               const pipeline::JobCallbacks& callbacks) {
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::map<pid_t, std::size_t> running;
  std::map<std::size_t, int> codes;
  std::size_t next = 0;
  bool stopping = false;
  while (next < b.chunks || !running.empty()) {
    while (!stopping && running.size() < jobs && next < b.chunks) {
      std::vector<std::string> argv_s = {self, "batch"};
      for (const auto& a : chunk_args(args, next, b.chunks)) argv_s.push_back(a);
      std::vector<char*> argv;
      for (auto& a : argv_s) argv.push_back(a.data());
      argv.push_back(nullptr);
      pid_t pid = 0;
      // The chunk starts with no signal blocked (this process blocks SIGINT and SIGTERM for
      // its signals' thread, tools/furrow/stop_signals.hpp); it takes them the same way.
      posix_spawnattr_t attr;
      posix_spawnattr_init(&attr);
      sigset_t none;
      sigemptyset(&none);
      posix_spawnattr_setsigmask(&attr, &none);
      posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
      const int spawned = posix_spawn(&pid, self.c_str(), nullptr, &attr, argv.data(), environ);
      posix_spawnattr_destroy(&attr);
      if (spawned != 0)
        throw Error(ExitCode::device, "cannot start a process for chunk " + std::to_string(next));
      running[pid] = next++;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      const std::size_t c = running[pid];
      running.erase(pid);
      codes[c] = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      continue;
    }
    if (!stopping && callbacks.cancelled && callbacks.cancelled()) {
      stopping = true;  // SIGTERM or Ctrl-C: passed on, each chunk finishes its frame in hand
      for (const auto& [p, c] : running) kill(p, SIGTERM);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::string failed;
  ExitCode code = ExitCode::ok;
  for (const auto& [c, rc] : codes)
    if (rc != 0) {
      failed += (failed.empty() ? "" : ", ") + std::to_string(c) + " (exit code " +
                std::to_string(rc) + ")";
      code = worse(code, rc > 0 && rc <= 7 ? ExitCode(rc) : ExitCode::device);
    }
  if (stopping && next < b.chunks) code = worse(code, ExitCode::cancelled);
  if (!failed.empty())
    callbacks.log("chunks failed: " + failed + "; `furrow batch " + b.manifest_path +
                  " --chunk I --chunks " + std::to_string(b.chunks) +
                  "` makes one again, or this command all that are not complete");
  else if (code == ExitCode::ok)
    callbacks.log("all " + std::to_string(b.chunks) + " chunk(s) done");
  return int(code);
}

}  // namespace

int cmd_batch(const Args& args) {
  po::options_description options("furrow batch");
  BatchSettings b;
  std::string chunk_text, chunks_text;
  CacheOptions cache;
  std::size_t jobs = 0;
  bool setup_only = false, status = false, overwrite = false;
  FramesInFlight frames_in_flight;
  DeviceOptions dev;
  options.add_options()("manifest", po::value(&b.manifest_path)->required(),
                        "the batch manifest (JSON; docs/jobs.md \"Batches\")")  //
      ("chunk", po::value(&chunk_text),
       "make only this chunk (0 to N - 1) of --chunks N; default SLURM_ARRAY_TASK_ID where set")  //
      ("chunks", po::value(&chunks_text),
       "how many chunks the takes' frames are split into (default the manifest's chunks, else "
       "--jobs, else 1)")  //
      ("jobs", po::value(&jobs),
       "make every chunk, in this many processes at once (after the setups, made once here)")  //
      ("setup", po::bool_switch(&setup_only),
       "only the takes' setups, into the setup cache (a cluster's first job)")  //
      ("status", po::bool_switch(&status),
       "say from the frames' records which frames and chunks are complete; exit code 7 while "
       "some are not")  //
      ("overwrite", po::bool_switch(&overwrite),
       "make every frame again, though an earlier run left it complete");
  cache.add_to(options, "the manifest's cache.folder, else $FURROW_CACHE, else ~/.cache/furrow");
  frames_in_flight.add_to(options);
  dev.add_to(options);
  po::positional_options_description pos;
  pos.add("manifest", 1);
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow batch MANIFEST [options]",
                  "furrow batch takes.json --jobs 2"))
    return 0;
  if (int(setup_only) + int(status) + int(vm.count("jobs") > 0) > 1)
    throw UsageError("--setup, --status and --jobs do different things: give one of them");
  if (vm.count("jobs") && (jobs < 1 || jobs > 1024))
    throw UsageError("--jobs " + std::to_string(jobs) + ": expected 1 to 1024 processes");
  if (vm.count("jobs") && !chunk_text.empty())
    throw UsageError("--jobs makes every chunk; --chunk makes one: give one of them");

  // Everything the manifest names is checked before any slow work.
  const pipeline::Manifest m = pipeline::read_manifest(b.manifest_path);
  if (!chunks_text.empty())
    b.chunks = parse_count(chunks_text, "--chunks", 1);  // as the manifest's chunks
  else if (m.chunks > 0)
    b.chunks = std::size_t(m.chunks);
  else if (jobs > 0)
    b.chunks = jobs;
  if (!chunk_text.empty()) {
    b.chunk = parse_count(chunk_text, "--chunk", 0);
  } else if (const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
             id && *id && !status && !setup_only && !jobs) {
    // The array index is the chunk; SLURM_ARRAY_TASK_COUNT and _MIN are never read, so that a
    // resubmission of some indices alone makes those chunks.
    b.chunk = parse_count(id, "SLURM_ARRAY_TASK_ID", 0);
  }
  if (b.chunk && b.chunks == 0)
    throw UsageError("--chunk " + std::to_string(*b.chunk) +
                     " needs the chunk count: --chunks N or the manifest's \"chunks\"");
  if (b.chunk && *b.chunk >= b.chunks)
    throw UsageError("chunk " + std::to_string(*b.chunk) + " of " + std::to_string(b.chunks) +
                     ": expected 0 to " + std::to_string(b.chunks - 1));
  b.run.cache = cache.resolved(
      m.cache_folder.empty() ? pipeline::default_cache_folder() : m.cache_folder, m.cache_max_gb);
  b.run.records = true;
  b.run.overwrite = overwrite;
  const int in_flight = frames_in_flight.checked();
  // The status reads records alone: no device (a login node may have none).
  if (status) return print_status(m, b);
  dev.open();
  b.run.device = opencl::device_kind(dev.runtime().info());

  pipeline::Manifest takes = m;
  for (auto& t : takes.takes) {
    t.job.frames_in_flight = in_flight;
    t.job.extract.numerics = t.job.transfer.numerics = dev.numerics();
    t.job.extract.schedule = t.job.transfer.schedule = dev.schedule();
  }
  const auto callbacks = DeviceOptions::callbacks(
      b.chunk ? "batch chunk " + std::to_string(*b.chunk) : std::string("batch"));
  callbacks.log(
      b.manifest_path + ": " + std::to_string(m.takes.size()) + " take(s), on " +
      dev.runtime().info().name +
      (b.run.cache.folder.empty() ? ", no setup cache" : ", setup cache " + b.run.cache.folder));
  int rc = 0;
  if (jobs > 0) {
    if (b.run.cache.folder.empty())
      callbacks.log("warning: --no-cache: every chunk's process makes its takes' setups again");
    else if (const ExitCode c = make_chunk(takes, b, dev, callbacks, true); c != ExitCode::ok)
      rc = int(c);
    if (rc == 0) rc = run_chunks(args, b, jobs, callbacks);
  } else {
    rc = int(make_chunk(takes, b, dev, callbacks, setup_only));
  }
  dev.finish();
  return rc;
}

}  // namespace furrow::tools
