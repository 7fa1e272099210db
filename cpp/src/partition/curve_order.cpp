#include "sphheat/partition/curve_order.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sphheat {

namespace {

// Spreads the low 21 bits of v to every third bit (bit k to bit 3k).
std::uint64_t spread(std::uint64_t v) {
    v &= 0x1fffffULL;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
}

}  // namespace

std::vector<int> morton_order(const Points& x, double cell) {
    if (!(cell > 0.0) || !std::isfinite(cell))
        throw std::invalid_argument("morton_order: cell size " + std::to_string(cell) + " must be finite and positive");
    const int n = static_cast<int>(x.rows());
    std::vector<int> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    if (n == 0) return order;
    const Eigen::RowVector3d lo = x.colwise().minCoeff(), hi = x.colwise().maxCoeff();
    for (int a = 0; a < 3; ++a) {
        if (!((hi[a] - lo[a]) / cell < 2097152.0)) {
            throw std::invalid_argument("morton_order: the cloud spans " + std::to_string((hi[a] - lo[a]) / cell) +
                                        " cells along axis " + std::to_string(a) + ", more than 2^21; use a larger cell");
        }
    }
    std::vector<std::uint64_t> code(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
        std::uint64_t c = 0;
        for (int a = 0; a < 3; ++a) c |= spread(static_cast<std::uint64_t>(std::floor((x(i, a) - lo[a]) / cell))) << a;
        code[static_cast<size_t>(i)] = c;
    }
    // Stable: particles of one cell stay in increasing index.
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return code[static_cast<size_t>(a)] < code[static_cast<size_t>(b)]; });
    return order;
}

}  // namespace sphheat
