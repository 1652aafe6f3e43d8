#pragma once
// A parallel loop over independent runs, each into its own slot, so the result does not depend on
// the schedule or the thread count. Batches of evaluations go through dynamics/run_batch.hpp; this
// loop serves the robust evaluator's design-by-scenario runs and the placement rule's models.
#include <omp.h>

#include <exception>
#include <new>
#include <string>

namespace absorber::detail {

// Calls run(i, thread) for every i in [0, n) on `threads` OpenMP threads, one index at a time (runs
// differ in length by orders of magnitude). Nothing may leave an OpenMP region: a std::exception
// from run i becomes fail(i, reason), that run's failure and not the batch's (nor that of a search
// that ran for minutes); only a lost allocation ends the batch, rethrown after the loop.
template <class Run, class Fail>
void parallel_runs(long n, int threads, const Run& run, const Fail& fail) {
  std::exception_ptr fatal;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (long i = 0; i < n; ++i) {
    try {
      run(i, omp_get_thread_num());
    } catch (const std::bad_alloc&) {
#pragma omp critical(absorber_parallel_runs)
      if (!fatal) fatal = std::current_exception();
    } catch (const std::exception& e) {
      fail(i, std::string("the evaluation threw: ") + e.what());
    } catch (...) {
      fail(i, "the evaluation threw an unknown exception");
    }
  }
  if (fatal) std::rethrow_exception(fatal);
}

}  // namespace absorber::detail
