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

Progress::Progress(std::string label, std::size_t total)
    : m_label(std::move(label)), m_total(total), m_tty(isatty(fileno(stderr))), m_start(now_s()) {}

Progress::~Progress() {
  if (m_drawn && m_tty) std::fputc('\n', stderr);
}

void Progress::update(std::size_t done, const std::string& note) {
  const double spent = now_s() - m_start;
  const double each = done ? spent / double(done) : 0.0;
  const double left = each * double(m_total - std::min(done, m_total));
  if (m_tty) {
    constexpr int width = 30;
    const int filled = m_total ? int(double(width) * double(done) / double(m_total)) : width;
    std::string bar(std::size_t(filled), '=');
    bar.resize(width, ' ');
    std::fprintf(stderr, "\r%s [%s] %zu/%zu %s, %.2f s each, %.0f s left   ", m_label.c_str(),
                 bar.c_str(), done, m_total, note.c_str(), each, left);
    m_drawn = true;
  } else {
    const std::size_t step = std::max<std::size_t>(1, m_total / 10);
    if (done % step != 0 && done != m_total) return;
    std::fprintf(stderr, "%s: %s (%zu/%zu), %.2f s each, %.0f s left\n", m_label.c_str(),
                 note.c_str(), done, m_total, each, left);
  }
  std::fflush(stderr);
}

}  // namespace furrow::tools
