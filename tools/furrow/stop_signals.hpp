// Ctrl-C and a farm's SIGTERM, taken by a thread of their own rather than by a signal handler.
//
// main() blocks SIGINT and SIGTERM before it starts any thread, so every thread (the
// executor's, OpenEXR's, PoCL's and LLVM's) inherits the mask, and one thread takes the signals
// with sigwait(); OpenBLAS's threads, started before main(), are started again. A handler would be
// at the mercy of the libraries: LLVM, inside PoCL, installs its own for SIGINT and SIGTERM while
// it compiles a kernel, with SA_RESETHAND, so a second signal in quick succession (GNU timeout
// sends one to the command and one to its group) killed the process by the signal instead of
// cancelling it (exit 6).
#pragma once

#include <functional>

namespace furrow::tools {

// In main(), before anything starts a thread.
void take_stop_signals();

// What a SIGINT or SIGTERM does from now on: `stop` runs on the signals' thread (any code, not
// only what is signal-safe), once per signal. Before a command sets one, a signal ends the
// process as it would by default.
void on_stop_signal(std::function<void()> stop);

}  // namespace furrow::tools
