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
    // Cells of side >= radius, so all neighbours lie in the 27 surrounding cells. (Cells of side
    // radius / 2, searched 2 cells out, hold about one lattice particle each: gathering their
    // candidates then cost more than the tests it saved, measured.) For a sparse cloud the grid is
    // coarsened to at most ~4N cells, which keeps memory O(N); correctness needs only side >= radius.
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
    // Positions in cell order, by coordinate (contiguous loads in the test below).
    std::vector<double> px(static_cast<size_t>(n)), py(static_cast<size_t>(n)), pz(static_cast<size_t>(n));
    for (int p = 0; p < n; ++p) {
        const int j = cell_members[static_cast<size_t>(p)];
        px[static_cast<size_t>(p)] = x(j, 0);
        py[static_cast<size_t>(p)] = x(j, 1);
        pz[static_cast<size_t>(p)] = x(j, 2);
    }
    // One search per particle, cell by cell: the candidates of a cell's 27 surrounding cells are
    // gathered once for all its particles, by coordinate (before: gathered again for every
    // particle, through the cell member list; 1.3 times the CPU time, measured), and each
    // particle's list is sorted into increasing index. The distance is (x_j - x_i)^2 summed over
    // x, y, z in that order, the arithmetic of (x.row(j) - x.row(i)).squaredNorm(), so that the
    // lists are the same as before, points at exactly the radius included (a lattice has them).
    // Each thread keeps the lists it found, with the particles they belong to, in a buffer of its
    // own, and after the offsets are summed copies them into place: no shared writes, and the lists
    // do not depend on the schedule.
    std::vector<std::vector<int>> gathered(static_cast<size_t>(threads)), owners(static_cast<size_t>(threads));
#pragma omp parallel num_threads(threads)
    {
        std::vector<int>& buf = gathered[static_cast<size_t>(thread_index())];
        std::vector<int>& mine = owners[static_cast<size_t>(thread_index())];
        std::vector<double> qx, qy, qz;
        std::vector<int> qi;
#pragma omp for schedule(dynamic, 8)
        for (long long cell = 0; cell < n_cells; ++cell) {
            const int first = cell_start[static_cast<size_t>(cell)], last = cell_start[static_cast<size_t>(cell) + 1];
            if (first == last) continue;
            // A partial search (find_neighbours_of) skips a cell none of whose particles is
            // queried before gathering its candidates.
            if (query) {
                bool any = false;
                for (int p = first; p < last && !any; ++p) any = (*query)[static_cast<size_t>(cell_members[static_cast<size_t>(p)])] != 0;
                if (!any) continue;
            }
            const int c0 = static_cast<int>(cell % dims[0]), c1 = static_cast<int>((cell / dims[0]) % dims[1]),
                      c2 = static_cast<int>(cell / (static_cast<long long>(dims[0]) * dims[1]));
            qx.clear();
            qy.clear();
            qz.clear();
            qi.clear();
            for (int cz = std::max(0, c2 - 1); cz <= std::min(dims[2] - 1, c2 + 1); ++cz)
                for (int cy = std::max(0, c1 - 1); cy <= std::min(dims[1] - 1, c1 + 1); ++cy) {
                    // The cells cx - 1 .. cx + 1 of a row are contiguous in cell order.
                    const size_t row = static_cast<size_t>(dims[0]) * (static_cast<size_t>(cy) + static_cast<size_t>(dims[1]) * cz);
                    const int from = cell_start[row + static_cast<size_t>(std::max(0, c0 - 1))];
                    const int to = cell_start[row + static_cast<size_t>(std::min(dims[0] - 1, c0 + 1)) + 1];
                    qx.insert(qx.end(), px.begin() + from, px.begin() + to);
                    qy.insert(qy.end(), py.begin() + from, py.begin() + to);
                    qz.insert(qz.end(), pz.begin() + from, pz.begin() + to);
                    qi.insert(qi.end(), cell_members.begin() + from, cell_members.begin() + to);
                }
            const size_t m = qi.size();
            for (int p = first; p < last; ++p) {
                const int i = cell_members[static_cast<size_t>(p)];
                if (query && !(*query)[static_cast<size_t>(i)]) continue;
                const double xi = px[static_cast<size_t>(p)], yi = py[static_cast<size_t>(p)], zi = pz[static_cast<size_t>(p)];
                const size_t start = buf.size();
                for (size_t q = 0; q < m; ++q) {
                    const double d0 = qx[q] - xi, d1 = qy[q] - yi, d2 = qz[q] - zi;
                    if (d0 * d0 + d1 * d1 + d2 * d2 < r2 && qi[q] != i) buf.push_back(qi[q]);
                }
                std::sort(buf.begin() + static_cast<long>(start), buf.end());
                out.offsets[static_cast<size_t>(i) + 1] = static_cast<int>(buf.size() - start);
                mine.push_back(i);
            }
        }
#pragma omp single
        {
            std::partial_sum(out.offsets.begin(), out.offsets.end(), out.offsets.begin());
            out.indices.resize(static_cast<size_t>(out.offsets.back()));
        }
        size_t at = 0;
        for (int i : mine) {
            const int begin = out.offsets[static_cast<size_t>(i)], count = out.offsets[static_cast<size_t>(i) + 1] - begin;
            std::copy(buf.begin() + static_cast<long>(at), buf.begin() + static_cast<long>(at) + count, out.indices.begin() + begin);
            at += static_cast<size_t>(count);
        }
        std::vector<int>().swap(buf);
        std::vector<int>().swap(mine);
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
