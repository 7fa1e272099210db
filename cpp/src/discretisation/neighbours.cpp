#include "sphheat/discretisation/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "sphheat/parallel.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sphheat {

namespace {

void check_radius(double radius) {
    if (!(radius > 0.0) || !std::isfinite(radius)) {
        std::ostringstream s;
        s << "neighbour search radius " << radius << " must be finite and positive (is h > 0?)";
        throw std::invalid_argument(s.str());
    }
}

}  // namespace

namespace {

// The cell-list search of find_neighbours; with `query` only the flagged particles get lists.
NeighbourList search(const Points& x, double radius, int threads, const std::vector<char>* query) {
    check_radius(radius);
    threads = resolve_thread_count(threads);
    const int n = static_cast<int>(x.rows());
    NeighbourList out;
    out.offsets.assign(static_cast<size_t>(n) + 1, 0);
    if (n == 0) return out;

    const Eigen::RowVector3d lo = x.colwise().minCoeff();
    const Eigen::RowVector3d hi = x.colwise().maxCoeff();
    // Cells of side >= radius, so all neighbours lie in the 27 surrounding cells. For a sparse
    // cloud the grid is coarsened to at most ~4N cells, which keeps memory O(N); correctness
    // needs only side >= radius.
    double side = radius;
    Eigen::Array3i dims;
    for (;;) {
        // Counted in double: the product of three axis counts can overflow any integer type.
        double cells = 1.0;
        for (int a = 0; a < 3; ++a) cells *= std::floor((hi[a] - lo[a]) / side) + 1.0;
        if (cells <= 4.0 * n + 64.0) {
            for (int a = 0; a < 3; ++a) dims[a] = static_cast<int>(std::floor((hi[a] - lo[a]) / side)) + 1;
            break;
        }
        side *= 1.5;
    }
    auto cell_of = [&](int i) {
        Eigen::Array3i c;
        for (int a = 0; a < 3; ++a) c[a] = std::min(dims[a] - 1, static_cast<int>((x(i, a) - lo[a]) / side));
        return c;
    };
    const long long n_cells = static_cast<long long>(dims[0]) * dims[1] * dims[2];
    // Counting sort of the particles by cell: deterministic, particles in increasing index per cell.
    std::vector<int> cell_start(static_cast<size_t>(n_cells) + 1, 0), cell_index(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
        const Eigen::Array3i c = cell_of(i);
        cell_index[static_cast<size_t>(i)] = c[0] + dims[0] * (c[1] + dims[1] * c[2]);
        ++cell_start[static_cast<size_t>(cell_index[static_cast<size_t>(i)]) + 1];
    }
    std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
    std::vector<int> cell_members(static_cast<size_t>(n));
    {
        std::vector<int> fill(cell_start.begin(), cell_start.end() - 1);
        for (int i = 0; i < n; ++i) cell_members[static_cast<size_t>(fill[static_cast<size_t>(cell_index[static_cast<size_t>(i)])]++)] = i;
    }
    const double r2 = radius * radius;
    // Visits the neighbours of i in arbitrary order; `emit` is called for each.
    auto visit = [&](int i, auto&& emit) {
        const Eigen::Array3i c = cell_of(i);
        for (int cz = std::max(0, c[2] - 1); cz <= std::min(dims[2] - 1, c[2] + 1); ++cz)
            for (int cy = std::max(0, c[1] - 1); cy <= std::min(dims[1] - 1, c[1] + 1); ++cy)
                for (int cx = std::max(0, c[0] - 1); cx <= std::min(dims[0] - 1, c[0] + 1); ++cx) {
                    const size_t cell = static_cast<size_t>(cx + dims[0] * (cy + dims[1] * cz));
                    for (int p = cell_start[cell]; p < cell_start[cell + 1]; ++p) {
                        const int j = cell_members[static_cast<size_t>(p)];
                        if (j == i) continue;
                        if ((x.row(j) - x.row(i)).squaredNorm() < r2) emit(j);
                    }
                }
    };
    // One search per particle: each thread gathers the (sorted) lists of its static share of the
    // particles into a buffer of its own, then, after the offsets are summed, copies them into
    // place (the same static share, in the same order). Searching twice, once to count and once
    // to fill, took half the neighbour search (perf, issue 9). No shared writes.
    std::vector<std::vector<int>> gathered(static_cast<size_t>(threads));
#pragma omp parallel num_threads(threads)
    {
        std::vector<int>& buf = gathered[static_cast<size_t>(thread_index())];
#pragma omp for schedule(static)
        for (int i = 0; i < n; ++i) {
            if (query && !(*query)[static_cast<size_t>(i)]) continue;
            const size_t start = buf.size();
            visit(i, [&](int j) { buf.push_back(j); });
            std::sort(buf.begin() + static_cast<long>(start), buf.end());
            out.offsets[static_cast<size_t>(i) + 1] = static_cast<int>(buf.size() - start);
        }
#pragma omp single
        {
            std::partial_sum(out.offsets.begin(), out.offsets.end(), out.offsets.begin());
            out.indices.resize(static_cast<size_t>(out.offsets.back()));
        }
        size_t at = 0;
#pragma omp for schedule(static)
        for (int i = 0; i < n; ++i) {
            const int begin = out.offsets[static_cast<size_t>(i)], count = out.offsets[static_cast<size_t>(i) + 1] - begin;
            std::copy(buf.begin() + static_cast<long>(at), buf.begin() + static_cast<long>(at) + count,
                      out.indices.begin() + begin);
            at += static_cast<size_t>(count);
        }
        std::vector<int>().swap(buf);
    }
    return out;
}

}  // namespace

NeighbourList find_neighbours(const Points& x, double radius, int threads) { return search(x, radius, threads, nullptr); }

NeighbourList find_neighbours_of(const Points& x, const std::vector<char>& query, double radius, int threads) {
    if (query.size() != static_cast<size_t>(x.rows())) {
        throw std::invalid_argument("find_neighbours_of: " + std::to_string(query.size()) + " query flags for " +
                                    std::to_string(x.rows()) + " points");
    }
    return search(x, radius, threads, &query);
}

NeighbourList find_neighbours_brute_force(const Points& x, double radius) {
    check_radius(radius);
    const int n = static_cast<int>(x.rows());
    NeighbourList out;
    out.offsets.assign(static_cast<size_t>(n) + 1, 0);
    const double r2 = radius * radius;
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            if (j != i && (x.row(j) - x.row(i)).squaredNorm() < r2) out.indices.push_back(j);
        }
        out.offsets[static_cast<size_t>(i) + 1] = static_cast<int>(out.indices.size());
    }
    return out;
}

}  // namespace sphheat
