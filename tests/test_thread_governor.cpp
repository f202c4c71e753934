// The thread governor (runtime/thread_governor.hpp) on synthetic step times: it keeps the requested
// threads while they are faster, goes on with one thread while that is faster, comes back, and
// leaves the count alone when told to or when the passes are serial anyway.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdlib>

#include "runtime/thread_governor.hpp"

using munsat::runtime::ThreadGovernor;

namespace {

// Runs `seconds` of steps whose time depends on the thread count in effect: t_one with one thread,
// t_many with more; returns the fraction of those steps that ran with one thread (and their
// number in *steps_run when given).
double simulate(ThreadGovernor& g, double& now, double seconds, double t_one, double t_many, std::size_t n = 10000,
                long* steps_run = nullptr) {
  const double end = now + seconds;
  long steps = 0, one = 0;
  while (now < end) {
    g.before_step(n, now);
    const bool single = omp_get_max_threads() == 1;
    now += single ? t_one : t_many;
    ++steps;
    one += single;
  }
  if (steps_run) *steps_run = steps;
  return static_cast<double>(one) / static_cast<double>(steps);
}

// A run that asks for 2 threads, its governor, and the wall clock of the simulated steps (s).
class GovernedRun : public ::testing::Test {
 protected:
  void SetUp() override { omp_set_num_threads(2); }
  ThreadGovernor g;
  double now = 0.0;
};

}  // namespace

TEST_F(GovernedRun, KeepsTheThreadsWhileTheyAreFaster) {
  now = 100.0;
  const double one = simulate(g, now, 20.0, 2e-3, 1.1e-3);
  EXPECT_LT(one, 0.05);  // only the probes: 16 steps a second or less
  EXPECT_EQ(g.fraction_one_thread(), 0.0);
  EXPECT_EQ(g.requested(), 2);
}

TEST_F(GovernedRun, OneThreadWhileThatIsFasterAndBack) {
  EXPECT_GT(simulate(g, now, 20.0, 1e-3, 3e-3), 0.8);  // busy: one thread is faster
  simulate(g, now, 20.0, 2e-3, 1.1e-3);  // the machine turns quiet: two threads win the next probe
  EXPECT_LT(simulate(g, now, 20.0, 2e-3, 1.1e-3), 0.05);  // back to two threads
  EXPECT_EQ(g.requested(), 2);
  EXPECT_GT(g.fraction_one_thread(), 0.1);
  EXPECT_LT(g.fraction_one_thread(), 0.5);
}

// Long steps (10^6 spheres: ~0.066 s at 2 threads, ~0.13 s at 1): a probe of kProbeMin steps, and
// probes far enough apart that they cost at most kShare (2 %) of the time against two threads
// throughout (probing 16 one-thread steps every second would run most steps with one thread).
TEST_F(GovernedRun, LongStepsProbeAtABoundedCost) {
  const double t_one = 0.13, t_many = 0.066, seconds = 1200.0;
  long steps = 0;
  simulate(g, now, seconds, t_one, t_many, 1000000, &steps);
  // the steps two threads would have run in that time, less kShare of them
  EXPECT_GT(static_cast<double>(steps), (1.0 - ThreadGovernor::kShare) * seconds / t_many);
  EXPECT_EQ(g.fraction_one_thread(), 0.0);
  EXPECT_EQ(g.requested(), 2);
}

// Long steps on a busy machine: two threads three times slower than one are left within the
// longest period between probes.
TEST_F(GovernedRun, LongStepsStillLeaveABusyMachine) {
  EXPECT_GT(simulate(g, now, 10.0 * ThreadGovernor::kMaxPeriod, 0.13, 0.4, 1000000), 0.8);
  EXPECT_EQ(g.requested(), 2);
}

TEST_F(GovernedRun, ACountSetOutsideRestartsIt) {
  simulate(g, now, 5.0, 1e-3, 3e-3);
  omp_set_num_threads(3);
  g.before_step(10000, now);
  EXPECT_EQ(g.requested(), 3);
  EXPECT_EQ(omp_get_max_threads(), 3);
}

TEST(ThreadGovernor, FixedOrSerialLeavesTheCountAlone) {
  omp_set_num_threads(2);
  {
    ThreadGovernor g;
    double now = 0.0;
    EXPECT_EQ(simulate(g, now, 10.0, 1e-3, 3e-3, 1000), 0.0);  // serial passes: nothing to gain
  }
  setenv("MUNSAT_THREADS_FIXED", "1", 1);
  {
    ThreadGovernor g;
    double now = 0.0;
    EXPECT_EQ(simulate(g, now, 10.0, 1e-3, 3e-3), 0.0);
  }
  unsetenv("MUNSAT_THREADS_FIXED");
  EXPECT_EQ(omp_get_max_threads(), 2);
}
