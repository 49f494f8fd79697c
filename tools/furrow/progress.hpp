// Logs and progress on stderr (docs/cli.md "stdout and stderr"): a message is one line
// "furrow COMMAND: ..."; progress of a long loop is a bar redrawn in place when stderr is a
// terminal, otherwise whole lines, one per tenth of the work, so that a log file or a farm's
// output reads cleanly. These adapt the pipeline's callbacks (pipeline/callbacks.hpp).
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "furrow/pipeline/callbacks.hpp"

namespace furrow::tools {

class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  // `done` of `total` are finished; `note` says what the last one was ("frame 12"). A new
  // total starts a new loop.
  void update(std::size_t done, std::size_t total, const std::string& note);

 private:
  void end_line();
  std::string m_label;
  std::size_t m_total = 0;
  bool m_tty;
  bool m_drawn = false;
  double m_start = 0;
};

// "furrow COMMAND: message" lines on stderr.
pipeline::Log stderr_log(const std::string& command);
// Progress bars or lines labelled "furrow COMMAND" (the Progress lives in the returned
// function).
pipeline::Progress stderr_progress(const std::string& command);

}  // namespace furrow::tools
