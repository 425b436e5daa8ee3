#pragma once
// Whether a solve's second chain pays, measured while it runs (src/kkt/pardiso_abi.cpp).
//
// The process-wide rule (two threads only while 2 x live solves <= cores) cannot see other
// processes: two site_decider runs at once on two cores kept four chains spinning, 4.3-6.7 s each
// against 0.9-1.5 s alone (a factorisation on two threads then took 18 times as long). So a
// solver allowed two threads times its complete factorisations, in probes of four consecutive
// ones (the same matrix): two on two threads, then two on one. The factorisations after them run
// on two only if the faster two-thread probe took at most kGain of the faster one-thread probe's
// time. Probes come once per period of factorisations, counted over the process's solvers
// (ThreadChoiceMemory), and the first solver of a process starts with one. A period that chose
// one thread is twice as long as the one before (up to kMaxPeriod), so that a machine others keep
// busy sees few two-thread probes; one that chose two is kMinPeriod long. A choice of one thread
// made on a matrix less than half the size of a new solver's is probed again at once: the second
// chain pays more on larger matrices, and a probe on a small one is the easiest to mislead. One
// thread or two, the results are the same bits.
#include <algorithm>
#include <atomic>
#include <limits>

namespace lunarsite::kkt {

/// What the solvers of a process measured last: shared by them, updated without a lock (a race
/// costs a probe at most).
struct ThreadChoiceMemory {
  std::atomic<int> period{64};
  std::atomic<int> choice{2};
  static constexpr int kDue = 1 << 30;  ///< `since` for "probe at the next factorisation"
  std::atomic<int> since{kDue};         ///< factorisations since the last probe
  std::atomic<int> n{0};  ///< the order of the matrix the last choice was measured on
};

class ThreadChoice {
 public:
  static constexpr int kMinPeriod = 64, kMaxPeriod = 1024;
  static constexpr double kGain = 0.95;

  /// A solver's, for its matrix of order n.
  ThreadChoice(ThreadChoiceMemory& memory, int n) : memory_(&memory), n_(n) {
    if (memory.choice.load(std::memory_order_relaxed) < 2 && n >= 2 * memory.n.load(std::memory_order_relaxed))
      memory.since.store(ThreadChoiceMemory::kDue, std::memory_order_relaxed);
  }

  /// The threads for the next factorisation (1 or 2), when two are allowed.
  int next() const {
    if (probe_ >= 0) return probe_ < 2 ? 2 : 1;
    if (due()) return 2;  // the first probe
    return memory_->choice.load(std::memory_order_relaxed) >= 2 ? 2 : 1;
  }
  /// After a complete factorisation on `threads` (what next() gave) that took `seconds`.
  void record(int threads, double seconds) {
    if (probe_ < 0) {
      if (!due() || threads < 2) {
        memory_->since.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      probe_ = 0;
      best_[0] = best_[1] = std::numeric_limits<double>::infinity();
    }
    double& b = best_[threads >= 2 ? 1 : 0];
    b = std::min(b, seconds);
    if (++probe_ < 4) return;
    probe_ = -1;
    const int choice = best_[1] <= kGain * best_[0] ? 2 : 1;
    const int period = memory_->period.load(std::memory_order_relaxed);
    memory_->period.store(choice == 2 ? kMinPeriod : std::min(2 * std::max(period, kMinPeriod), kMaxPeriod),
                         std::memory_order_relaxed);
    memory_->choice.store(choice, std::memory_order_relaxed);
    memory_->n.store(n_, std::memory_order_relaxed);
    memory_->since.store(0, std::memory_order_relaxed);
  }

 private:
  bool due() const {
    return memory_->since.load(std::memory_order_relaxed) >= memory_->period.load(std::memory_order_relaxed);
  }
  ThreadChoiceMemory* memory_;
  int n_;
  int probe_ = -1;  ///< the probe under way (0-3), or -1
  double best_[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
};

}  // namespace lunarsite::kkt
