#pragma once
// Threads that hold up on a busy machine: while a run asks for T > 1 threads, now and then a few
// steps (a probe) run with the other count (1 if it runs with T, T if it runs with 1), and the
// count whose median step time was lower is kept until the next probe. On a quiet machine T
// threads win every probe; when other processes hold the cores and T threads lose their barriers
// to the scheduler, the run goes on with one thread until T are faster again. Results do not
// depend on the thread count (bitwise: fixed chunks, runtime/force_pass.hpp), so switching
// between steps changes only the speed.
//
// What a probe costs is bounded whatever a step takes: a probe is kProbe steps, fewer (at least
// kProbeMin) when steps are long (about kProbeTime seconds of steps at the kept count), and the
// next one starts kPeriod seconds after the last one, or later, so that its extra time (its steps
// at the other count's median of the last probe, or at twice the kept count's before the first
// probe) is at most kShare of the time from the last probe's end, but never more than kMaxPeriod
// after it. So 10^4 spheres (steps of ~0.5 ms) probe 16 steps every second; 1.25 x 10^6 spheres
// (steps of ~0.065 s at 2 threads, ~0.125 s at 1) probe 3 steps about every 13 s, and take that
// long to notice a change of the machine's load.
//
// A change of the thread count made outside (omp_set_num_threads between steps) restarts the
// governor with that count. MUNSAT_THREADS_FIXED=1 in the environment turns it off (benchmarks
// that time a fixed thread count).
#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace munsat::runtime {

class ThreadGovernor {
 public:
  static constexpr int kProbe = 16;             // most steps per probe, and the samples kept per count
  static constexpr int kProbeMin = 3;           // fewest steps per probe (a median of 3)
  static constexpr double kProbeTime = 0.05;    // s: a probe's length at the kept count's step time
  static constexpr double kPeriod = 1.0;        // s: least time between probes
  static constexpr double kShare = 0.02;        // a probe's cost at most this share of the time between probes
  static constexpr double kMaxPeriod = 60.0;    // s: most time between probes (a change of load is seen within it)
  static constexpr std::size_t kSerial = 1000;  // spheres up to which the passes run serially anyway

  // Before each step of a system of n spheres: the time of the previous step is recorded and the
  // thread count of this step set.
  void before_step(std::size_t n) {
    before_step(n, std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
  }
  // The same at the wall time now (s): the time between two calls is the step's time.
  void before_step(std::size_t n, double now) {
    const int seen = omp_get_max_threads();
    if (!started_ || seen != set_) restart(seen, now);
    const double dt = now - last_;
    last_ = now;
    if (!active_ || n <= kSerial) return;
    if (have_prev_) record(ran_one_, dt);
    have_prev_ = true;
    ++steps_;
    if (probing_ > 0) {
      if (--probing_ == 0) decide(now);
    } else if (now - phase_start_ >= kPeriod && count_[one_] >= kProbeMin) {
      // the probe's length and the time since the last one, from the kept count's median step
      const double t = median(one_);
      const double fit = t > 0.0 ? std::min(kProbeTime / t, static_cast<double>(kProbe)) : kProbe;
      const int len = std::clamp(static_cast<int>(fit), kProbeMin, kProbe);
      // what the probe would cost: its len + 1 steps (the first is not compared) at the other
      // count's time of the last probe (twice the kept count's before the first one)
      const double cost = (len + 1) * (other_t_ > 0.0 ? std::max(other_t_ - t, 0.0) : t);
      const double period = std::clamp(cost / kShare, kPeriod, kMaxPeriod);
      if (count_[one_] >= len && now - phase_start_ >= period) {
        probing_ = len + 1;  // the first step after a switch is not compared (threads wake up)
        count_[!one_] = 0;
        skip_ = true;
      }
    }
    const bool run_one = probing_ > 0 ? !one_ : one_;
    if (run_one != ran_one_ || skip_) {
      set_ = run_one ? 1 : max_;
      omp_set_num_threads(set_);
    }
    steps_one_ += run_one && probing_ == 0;
    ran_one_ = run_one;
  }

  int requested() const { return started_ ? max_ : omp_get_max_threads(); }
  // fraction of the governed steps that ran with one thread because it was faster (probes not
  // counted; 0 when the governor was not active)
  double fraction_one_thread() const { return steps_ ? static_cast<double>(steps_one_) / static_cast<double>(steps_) : 0.0; }

 private:
  void restart(int threads, double now) {
    started_ = true;
    max_ = set_ = threads;
    const char* fixed = std::getenv("MUNSAT_THREADS_FIXED");
    active_ = threads > 1 && !(fixed && std::strcmp(fixed, "0") != 0 && *fixed);
    one_ = ran_one_ = false;
    probing_ = 0;
    skip_ = false;
    have_prev_ = false;
    count_[0] = count_[1] = 0;
    other_t_ = 0.0;
    last_ = now;
    phase_start_ = now - kPeriod;  // the first probe as soon as its period allows
  }

  void record(bool one, double dt) {
    if (skip_) { skip_ = false; return; }
    auto& r = times_[one];
    r[static_cast<std::size_t>(count_[one] % kProbe)] = dt;
    ++count_[one];
  }

  double median(bool one) const {
    std::array<double, kProbe> t = times_[one];
    const std::size_t m = static_cast<std::size_t>(std::min(count_[one], kProbe));
    std::nth_element(t.begin(), t.begin() + m / 2, t.begin() + m);
    return t[m / 2];
  }

  void decide(double now) {
    if (count_[!one_] > 0 && count_[one_] > 0) {
      const double probed = median(!one_), kept = median(one_);
      other_t_ = std::max(probed, kept);  // the count not kept, for the next probe's cost
      if (probed < kept) {
        one_ = !one_;
        count_[one_] = std::min(count_[one_], kProbe);
      }
    }
    count_[!one_] = 0;  // the next probe measures the other count afresh
    phase_start_ = now;
    skip_ = true;       // back to the kept count: its first step is not compared
  }

  bool started_ = false, active_ = false;
  int max_ = 1, set_ = 1;
  bool one_ = false;       // the kept count is one thread
  bool ran_one_ = false;   // the last step ran with one thread
  int probing_ = 0;        // steps left in the probe
  bool skip_ = false;      // the next recorded step follows a switch
  bool have_prev_ = false;
  std::array<std::array<double, kProbe>, 2> times_{};
  std::array<int, 2> count_{};
  double last_ = 0.0, phase_start_ = 0.0;
  double other_t_ = 0.0;   // median step time (s) of the count not kept, at the last probe (0: none yet)
  std::int64_t steps_ = 0, steps_one_ = 0;
};

}  // namespace munsat::runtime
