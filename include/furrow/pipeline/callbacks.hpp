// How the workflows talk to their caller while they run: messages for people, progress of a
// long loop, and a question whether to stop. The command line prints the first two on stderr
// (docs/cli.md "stdout and stderr") and answers the third from Ctrl-C and SIGTERM.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace furrow::pipeline {

// A message: what was done, a measure, a warning ("warning: ..." for warnings).
using Log = std::function<void(const std::string&)>;
// `done` of `total` finished; `note` says what the last one was ("frame 12").
using Progress = std::function<void(std::size_t done, std::size_t total, const std::string& note)>;
// True when the caller wants the run to stop: the loop throws CancelledError between steps.
using Cancelled = std::function<bool()>;

}  // namespace furrow::pipeline
