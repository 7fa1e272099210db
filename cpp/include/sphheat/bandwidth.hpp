#pragma once
/// \file bandwidth.hpp
/// The memory bandwidth the machine sustains, measured the way a step streams memory: the STREAM
/// triad a_i = b_i + s c_i over arrays far larger than the caches, parallel over i like every
/// particle loop (examples/benchmark.py compares the step against it).

namespace sphheat {

/// \returns the median over `repeats` passes of the triad's bandwidth in GB/s (1e9 bytes/s),
/// counting 24 bytes an element (two loads, one store; no write-allocate traffic), on arrays of
/// `n` doubles each, with `threads` threads (0: the default count). First-touch initialisation is
/// parallel with the same static schedule, so each thread streams its own pages.
/// \throws std::invalid_argument for n < 1 or repeats < 1.
double triad_bandwidth(long n = 1L << 24, int repeats = 10, int threads = 0);

}  // namespace sphheat
