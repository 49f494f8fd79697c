#include "progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace furrow::tools {

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

Progress::Progress(std::string label) : m_label(std::move(label)), m_tty(isatty(fileno(stderr))) {}

Progress::~Progress() {
  end_line();
}

void Progress::end_line() {
  if (m_drawn && m_tty) std::fputc('\n', stderr);
  m_drawn = false;
}

void Progress::update(std::size_t done, std::size_t total, const std::string& note) {
  // A loop announces itself with done == 0 (the pipeline's loops do), which starts its clock;
  // a loop that does not starts it at its first report.
  if (done == 0 || total != m_total) {
    end_line();
    m_start = now_s();
    m_total = total;
    if (done == 0) return;
  }
  const double spent = now_s() - m_start;
  const double each = done ? spent / double(done) : 0.0;
  const double left = each * double(total - std::min(done, total));
  if (m_tty) {
    constexpr int width = 30;
    const int filled = total ? int(double(width) * double(done) / double(total)) : width;
    std::string bar(std::size_t(filled), '=');
    bar.resize(width, ' ');
    std::fprintf(stderr, "\r%s [%s] %zu/%zu %s, %.2f s each, %.0f s left   ", m_label.c_str(),
                 bar.c_str(), done, total, note.c_str(), each, left);
    m_drawn = true;
    if (done == total) end_line();
  } else {
    const std::size_t step = std::max<std::size_t>(1, total / 10);
    if (done % step != 0 && done != total) return;
    std::fprintf(stderr, "%s: %s (%zu/%zu), %.2f s each, %.0f s left\n", m_label.c_str(),
                 note.c_str(), done, total, each, left);
  }
  std::fflush(stderr);
}

pipeline::Log stderr_log(const std::string& command) {
  return [command](const std::string& message) {
    std::fprintf(stderr, "furrow %s: %s\n", command.c_str(), message.c_str());
  };
}

pipeline::Progress stderr_progress(const std::string& command) {
  auto bar = std::make_shared<Progress>("furrow " + command);
  return [bar](std::size_t done, std::size_t total, const std::string& note) {
    bar->update(done, total, note);
  };
}

}  // namespace furrow::tools
