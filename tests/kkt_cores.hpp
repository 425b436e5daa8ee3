// Pins the cores that the structured KKT solver's process-wide rule sees (lunarsite_kkt_set_cores)
// for a scope: a test that counts factorisations on two threads then holds on any machine.
#pragma once
#include "lunarsite/kkt/structured_kkt.h"

namespace lunarsite::test_support {
struct PinKktCores {
  explicit PinKktCores(int cores) { lunarsite_kkt_set_cores(cores); }
  ~PinKktCores() { lunarsite_kkt_set_cores(0); }
  PinKktCores(const PinKktCores&) = delete;
  PinKktCores& operator=(const PinKktCores&) = delete;
};
}  // namespace lunarsite::test_support
