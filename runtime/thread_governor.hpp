#pragma once
// Threads that hold up on a busy machine: while a run asks for T > 1 threads, after its first
// kProbe steps and then every second the next kProbe steps run with the other count (1 if it runs with T, T if it runs with 1), and the
// count whose median step time was lower is kept for the next second. On a quiet machine T
// threads win every probe (the probes cost ~1 % of the steps at 1 thread); when other processes
// hold the cores and T threads lose their barriers to the scheduler, the run goes on with one
// thread until T are faster again. Results do not depend on the thread count (bitwise: fixed
// chunks, runtime/force_pass.hpp), so switching between steps changes only the speed.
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
  static constexpr int kProbe = 16;             // steps per probe, and the samples compared
  static constexpr double kPeriod = 1.0;        // s between probes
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
    } else if (now - phase_start_ >= kPeriod && count_[one_] >= kProbe) {
      probing_ = kProbe + 1;  // the first step after a switch is not compared (threads wake up)
      count_[!one_] = 0;
      skip_ = true;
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
    last_ = now;
    phase_start_ = now - kPeriod;  // the first probe as soon as there are kProbe samples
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
    if (count_[!one_] > 0 && count_[one_] > 0 && median(!one_) < median(one_)) {
      one_ = !one_;
      count_[one_] = std::min(count_[one_], kProbe);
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
  std::int64_t steps_ = 0, steps_one_ = 0;
};

}  // namespace munsat::runtime
