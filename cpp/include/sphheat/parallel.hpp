#pragma once
/// \file parallel.hpp
/// Thread-count policy. Every parallel loop in sphheat runs over particles and writes whole rows
/// into storage sized beforehand, with no floating-point reduction across threads, so results are
/// bit-identical for any thread count.

namespace sphheat {

/// \returns the default thread count: OMP_NUM_THREADS when set to a positive integer, else 2.
int default_thread_count();

/// \returns `threads` when positive, else default_thread_count().
int resolve_thread_count(int threads);

/// \returns the calling thread's number in its OpenMP team (0 outside a parallel region or
/// without OpenMP).
int thread_index();

/// \returns true when the library was built with OpenMP.
bool have_openmp();

}  // namespace sphheat
