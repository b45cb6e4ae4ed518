// Ctrl-C for long runs: while an InterruptGuard lives, the first SIGINT or SIGTERM only sets a
// flag that the run's loop polls (interrupt_requested()), so the run stops after its current step
// or output and writes everything with status "interrupted"; the handler then restores the
// default action, so a second signal ends a run stuck in a long step at once.  The previous
// handlers come back when the guard goes.
#pragma once

namespace porelab {

class InterruptGuard {
 public:
  // Active: installs the handlers and clears the flag.  Inactive: installs nothing and leaves the
  // flag alone (a library caller's own loop polls it, e.g. a sweep running several runs at once).
  explicit InterruptGuard(bool active = true);
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  bool active_;
  void (*old_int_)(int) = nullptr;
  void (*old_term_)(int) = nullptr;
};

// The signal received since the newest guard was made (SIGINT or SIGTERM), else 0.
int interrupt_signal();
inline bool interrupt_requested() { return interrupt_signal() != 0; }

}  // namespace porelab
