// furrow view DIR: serves an export's folder (its viewer/, pipeline/viewer.hpp) on the loopback
// interface only, for a browser on this machine; stops on Ctrl-C or SIGTERM (exit 0).
#include <httplib.h>
#include <sys/socket.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include "command.hpp"
#include "furrow/error.hpp"
#include "results.hpp"
#include "stop_signals.hpp"

namespace furrow::tools {
namespace po = boost::program_options;
namespace {
std::atomic<bool> g_stop{false};
}  // namespace

int cmd_view(const Args& args) {
  po::options_description options("furrow view");
  std::string dir;
  int port = 8765;
  double seconds = 0;
  options.add_options()("dir", po::value(&dir)->required(),
                        "an export's folder (furrow export -o DIR), or a demo's")  //
      ("port", po::value(&port)->default_value(port, shown(port)),
       "the port on 127.0.0.1 (0: any free one)")  //
      ("seconds", po::value(&seconds)->default_value(seconds, "0: until Ctrl-C"),
       "stop serving after this long");
  po::positional_options_description pos;
  pos.add("dir", 1);
  po::variables_map vm;
  if (!parse_args(args, options, pos, vm, "furrow view DIR [--port N]",
                  "furrow view furrow-demo/export"))
    return 0;
  if (port < 0 || port > 65535)
    throw UsageError("--port " + std::to_string(port) + ": expected 0..65535");
  if (seconds < 0) throw UsageError("--seconds: expected 0 or more");
  namespace fs = std::filesystem;
  // The folder holding viewer/: the export's, or a demo's export/ below it.
  fs::path root = dir;
  if (!fs::exists(root / "viewer" / "viewer.json") &&
      fs::exists(root / "export" / "viewer" / "viewer.json"))
    root /= "export";
  if (!fs::exists(root / "viewer" / "viewer.json"))
    throw InputError("furrow view: '" + dir +
                     "' has no viewer/viewer.json, expected a folder furrow export (or furrow "
                     "demo) wrote, with its viewer");
  httplib::Server server;
  if (!server.set_mount_point("/", fs::absolute(root).string()))
    throw InputError("furrow view: cannot serve '" + root.string() + "'");
  // SO_REUSEADDR only: cpp-httplib's default adds SO_REUSEPORT, with which a second furrow view
  // on a port in use listens beside the first and the kernel splits the requests between the
  // two exports. Refused instead (exit 5 below).
  server.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, reinterpret_cast<const void*>(&yes), sizeof(yes));
  });
  server.set_file_extension_and_mimetype_mapping("glb", "model/gltf-binary");
  server.set_file_extension_and_mimetype_mapping("js", "text/javascript");
  server.set_file_extension_and_mimetype_mapping("json", "application/json");
  const int bound = port == 0 ? server.bind_to_any_port("127.0.0.1")
                              : (server.bind_to_port("127.0.0.1", port) ? port : -1);
  if (bound < 0)
    throw OutputError("furrow view: cannot listen on 127.0.0.1:" + std::to_string(port) +
                      " (in use?), expected a free port: --port N, or 0 for any");
  on_stop_signal([] { g_stop.store(true); });
  results().text("http://127.0.0.1:" + std::to_string(bound) + "/viewer/index.html\n");
  std::cerr << "furrow view: serving " << root.string() << " on 127.0.0.1:" << bound
            << " (Ctrl-C stops)" << std::endl;
  const auto start = std::chrono::steady_clock::now();
  std::thread watcher([&] {
    while (
        !g_stop.load() &&
        (seconds == 0 ||
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds))
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    server.stop();
  });
  server.listen_after_bind();
  g_stop.store(true);
  watcher.join();
  return 0;
}

}  // namespace furrow::tools
