#include "stop_signals.hpp"

#include <dlfcn.h>
#include <pthread.h>
#include <signal.h>

#include <mutex>
#include <thread>

namespace furrow::tools {
namespace {

std::mutex g_mutex;
std::function<void()> g_stop;

sigset_t stop_set() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

void take_signals() {
  const sigset_t set = stop_set();
  for (;;) {
    int sig = 0;
    if (sigwait(&set, &sig) != 0) continue;
    std::function<void()> stop;
    {
      const std::lock_guard<std::mutex> lock(g_mutex);
      stop = g_stop;
    }
    if (stop) {
      stop();
      continue;
    }
    // No command takes it yet: what the signal would have done, ending the process by it.
    signal(sig, SIG_DFL);
    sigset_t one;
    sigemptyset(&one);
    sigaddset(&one, sig);
    pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
    raise(sig);
  }
}

}  // namespace

void take_stop_signals() {
  const sigset_t set = stop_set();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  // OpenBLAS (CHOLMOD's BLAS here) starts its threads as it is loaded, before main(), with no
  // signal blocked, so a signal could go to one of them and to whatever handler is installed
  // then. Shut down, they start again at the next BLAS call, from a thread that blocks them.
  using Shutdown = int (*)();
  if (const auto shutdown =
          reinterpret_cast<Shutdown>(dlsym(RTLD_DEFAULT, "blas_thread_shutdown_")))
    shutdown();
  std::thread(take_signals).detach();
}

void on_stop_signal(std::function<void()> stop) {
  const std::lock_guard<std::mutex> lock(g_mutex);
  g_stop = std::move(stop);
}

}  // namespace furrow::tools
