#include "Interrupt.h"

#include <csignal>

namespace rangemap::app {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void onSignal(int) { g_interrupted = 1; }

}  // namespace

void catchInterrupts() {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

bool interrupted() { return g_interrupted != 0; }

}  // namespace rangemap::app
