// furrow: facial expression wrinkle transfer. Dispatches to the subcommands and turns every
// error into one line on stderr and a documented exit code (furrow/error.hpp, README.md).
#include <malloc.h>

#include <boost/program_options/errors.hpp>
#include <cstdio>
#include <iostream>
#include <new>
#include <regex>

#include "command.hpp"
#include "furrow/error.hpp"
#include "furrow/input_files.hpp"
#include "results.hpp"
#include "stop_signals.hpp"

namespace {

void usage(std::ostream& out) {
  out << "furrow " FURROW_VERSION
         " - facial expression wrinkle transfer (Shin et al. 2014)\n\n"
         "usage: furrow <command> [options]    furrow <command> --help\n\ncommands:\n";
  for (const auto& c : furrow::tools::commands()) {
    out << "  " << c.name;
    for (std::size_t i = std::char_traits<char>::length(c.name); i < 18; ++i) out << ' ';
    out << c.summary << '\n';
  }
  out << "\nexit codes (docs/cli.md): 0 ok, 1 internal error, 2 usage, 3 bad input, 4 device, "
         "5 output, 6 cancelled, 7 incomplete (batch --status)\n";
}

// One prefix per error line: "furrow run: error: cannot open ...", never the command twice,
// whatever layer phrased the message.
std::string without_prefix(std::string message, const std::string& command) {
  for (const std::string& p : {"furrow " + command + ": ", command + ": "})
    while (message.rfind(p, 0) == 0) message.erase(0, p.size());
  return message;
}

// A user's error names the file, the value and what was expected (docs/cli.md "Errors and exit
// codes"), not the function of furrow that found it: "mesh::read_mesh(): " (or
// "map::AtomicFile::AtomicFile(): ") is dropped where it begins the message or follows a ": ",
// one at a time, since a dropped name can uncover the next. An internal error keeps them.
std::string without_function_names(const std::string& message) {
  static const std::regex name(
      R"((^|: )(?:[A-Za-z_][A-Za-z0-9_]*::)+[A-Za-z_][A-Za-z0-9_]*\(\): )");
  // nlohmann::json's tag of its message, "[json.exception.parse_error.101] ", too.
  static const std::regex json_tag(R"(\[json\.exception\.[a-z_]+\.[0-9]+\] )");
  std::string out = std::regex_replace(message, json_tag, ""), before;
  while (out != before) {
    before = out;
    out = std::regex_replace(before, name, "$1", std::regex_constants::format_first_only);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using furrow::ExitCode;
  // Keep freed memory in the process: maps are hundreds of MB, and in the VMs furrow is measured
  // on, touching fresh pages costs ~3 ms per MB (docs/performance.md 2.4). glibc would return
  // each freed map to the kernel (mmap) and fault it in again for the next one. Where the
  // command links jemalloc (malloc_conf.cpp, every build but the sanitizers') these set glibc's
  // unused allocator and change nothing.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // Logs and progress are whole lines on stderr, also where it is a pipe or a file.
  std::setvbuf(stderr, nullptr, _IOLBF, 1 << 12);
  // Before any thread starts (tools/furrow/stop_signals.hpp).
  furrow::tools::take_stop_signals();
  // No output replaces an input of the command (furrow/input_files.hpp).
  furrow::guard_input_files();
  if (argc < 2) {
    usage(std::cerr);
    return static_cast<int>(ExitCode::usage);
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    usage(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "furrow " FURROW_VERSION "\n";
    return 0;
  }
  const furrow::tools::Args args(argv + 2, argv + argc);
  for (const auto& c : furrow::tools::commands()) {
    if (name != c.name) continue;
    try {
      const int rc = c.run(args);
      if (rc == 0) furrow::tools::results().finish(name);
      return rc;
    } catch (const furrow::Error& e) {
      const std::string what = without_prefix(e.what(), name);
      std::cerr << "furrow " << name << ": error: "
                << (e.code() == ExitCode::internal ? what : without_function_names(what)) << '\n';
      return static_cast<int>(e.code());
    } catch (const boost::program_options::error& e) {
      std::cerr << "furrow " << name << ": error: " << without_prefix(e.what(), name)
                << " (see furrow " << name << " --help)\n";
      return static_cast<int>(ExitCode::usage);
    } catch (const std::bad_alloc&) {
      std::cerr << "furrow " << name << ": error: out of host memory\n";
      return static_cast<int>(ExitCode::internal);
    } catch (const std::exception& e) {
      std::cerr << "furrow " << name << ": internal error: " << e.what()
                << " (please report this)\n";
      return static_cast<int>(ExitCode::internal);
    }
  }
  std::cerr << "furrow: unknown command \"" << name << "\"\n\n";
  usage(std::cerr);
  return static_cast<int>(ExitCode::usage);
}
