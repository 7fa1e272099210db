#include "sphheat/bandwidth.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <vector>

#include "sphheat/parallel.hpp"

namespace sphheat {

double triad_bandwidth(long n, int repeats, int threads) {
    if (n < 1 || repeats < 1) throw std::invalid_argument("triad_bandwidth: n and repeats must be >= 1");
    threads = resolve_thread_count(threads);
    // Raw arrays, not std::vector, so that the first touch happens in the parallel loop below.
    std::unique_ptr<double[]> a(new double[static_cast<size_t>(n)]), b(new double[static_cast<size_t>(n)]),
        c(new double[static_cast<size_t>(n)]);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (long i = 0; i < n; ++i) {
        a[i] = 0.0;
        b[i] = 1.0;
        c[i] = 2.0;
    }
    const double s = 3.0;
    std::vector<double> rates;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static) num_threads(threads)
        for (long i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        rates.push_back(24.0 * static_cast<double>(n) / sec * 1e-9);
    }
    // Keeps the stores from being optimised away.
    volatile double sink = a[static_cast<size_t>(n) / 2];
    (void)sink;
    std::nth_element(rates.begin(), rates.begin() + static_cast<long>(rates.size() / 2), rates.end());
    return rates[rates.size() / 2];
}

}  // namespace sphheat
