// Progress of a long loop on stderr (docs/cli.md "stdout and stderr"): a bar redrawn in place
// when stderr is a terminal; otherwise whole lines, one per tenth of the work, so that a log
// file or a farm's output reads cleanly.
#pragma once

#include <cstddef>
#include <string>

namespace furrow::tools {

class Progress {
 public:
  Progress(std::string label, std::size_t total);
  ~Progress();
  // `done` of the total are finished; `note` says what the last one was ("frame 12").
  void update(std::size_t done, const std::string& note);

 private:
  std::string m_label;
  std::size_t m_total;
  bool m_tty;
  bool m_drawn = false;
  double m_start;
};

}  // namespace furrow::tools
