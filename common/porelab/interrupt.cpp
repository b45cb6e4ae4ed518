#include "porelab/interrupt.h"

#include <atomic>
#include <csignal>

namespace porelab {
namespace {

std::atomic<int> g_signal{0};

extern "C" void on_signal(int sig) {
  g_signal.store(sig);
  std::signal(sig, SIG_DFL);
}

}  // namespace

InterruptGuard::InterruptGuard(bool active) : active_(active) {
  // only a guard that installs the handlers starts afresh; an inactive one (a run inside a caller's
  // own loop, e.g. one point of a sweep) leaves the caller's flag as it is
  if (active_) {
    g_signal.store(0);
    old_int_ = std::signal(SIGINT, on_signal);
    old_term_ = std::signal(SIGTERM, on_signal);
  }
}

InterruptGuard::~InterruptGuard() {
  if (active_) {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }
}

int interrupt_signal() { return g_signal.load(); }

}  // namespace porelab
