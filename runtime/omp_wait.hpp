#pragma once
// munsat-run's OpenMP wait policy: a bounded spin before sleeping.
//
// libgomp's default (neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT set) spins about 300,000
// iterations at every barrier and at the end of every parallel region before it sleeps. On a quiet
// machine that is the fastest choice, but when other processes hold the cores a spinning thread
// takes the time slice the thread it waits for needs: 2 threads ran 1.6-5.8x slower than one with
// two competing CPU-bound processes. OMP_WAIT_POLICY=passive (sleep at once) holds up under load
// but costs 3-12 % on a quiet machine. A spin of kSpinCount iterations keeps both
// (bench/results/threads_under_load.md).
//
// libgomp reads its environment once, in its constructor, before main() runs (and before any
// .preinit_array entry of the program), so munsat-run sets GOMP_SPINCOUNT and replaces itself with
// the same program and argv (execv of /proc/self/exe): the same process (pid, open files, stdin /
// stdout / stderr, signal mask and ignored signals, exit status) with a new libgomp. A user's
// OMP_WAIT_POLICY or GOMP_SPINCOUNT is left alone. The guard variable kGuard, set together with
// GOMP_SPINCOUNT, marks the re-executed image: it never re-executes again. Under valgrind
// (/proc/self/exe is then valgrind's own tool) and when execv fails, the run goes on in the first
// image with libgomp's default; set OMP_WAIT_POLICY or GOMP_SPINCOUNT there yourself.
namespace munsat::runtime {

inline constexpr const char* kSpinCount = "1000";
inline constexpr const char* kGuard = "MUNSAT_RUN_OMP_SPIN";

// Called first in main(): returns only when no re-execution is needed or execv failed (then the
// environment is restored and the run goes on with libgomp's default).
void choose_omp_wait(char** argv);

// The wait policy this process's libgomp read, for the summary line, e.g.
// "GOMP_SPINCOUNT=1000 (munsat-run's default)" or "OMP_WAIT_POLICY=passive".
const char* omp_wait_description();

}  // namespace munsat::runtime
