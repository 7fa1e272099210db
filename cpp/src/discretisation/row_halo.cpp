#include "sphheat/discretisation/row_halo.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sphheat {

RowHalo find_row_halo(const Points& x, const std::vector<int>& rows, double radius, int threads) {
    const int n = static_cast<int>(x.rows());
    if (rows.empty()) throw std::invalid_argument("find_row_halo: no rows given");
    if (!(radius > 0.0) || !std::isfinite(radius))
        throw std::invalid_argument("find_row_halo: radius " + std::to_string(radius) + " must be finite and positive");
    std::vector<char> row_flag(static_cast<size_t>(n), 0);
    Eigen::Array3d lo = Eigen::Array3d::Constant(INFINITY), hi = Eigen::Array3d::Constant(-INFINITY);
    for (size_t k = 0; k < rows.size(); ++k) {
        const int i = rows[k];
        if (i < 0 || i >= n) {
            throw std::invalid_argument("row " + std::to_string(k) + " names particle " + std::to_string(i) + ", outside [0, " +
                                        std::to_string(n) + ")");
        }
        if (row_flag[static_cast<size_t>(i)]) throw std::invalid_argument("particle " + std::to_string(i) + " is listed twice among the rows");
        row_flag[static_cast<size_t>(i)] = 1;
        lo = lo.min(x.row(i).transpose().array());
        hi = hi.max(x.row(i).transpose().array());
    }
    // A neighbour lies strictly within `radius`, so within `radius` of the rows' box on every axis.
    lo -= radius;
    hi += radius;
    std::vector<int> cand;
    for (int j = 0; j < n; ++j) {
        const Eigen::Array3d p = x.row(j).transpose().array();
        if (row_flag[static_cast<size_t>(j)] || ((p >= lo).all() && (p <= hi).all())) cand.push_back(j);
    }
    const int nc = static_cast<int>(cand.size());
    Points xc(nc, 3);
    std::vector<char> query(static_cast<size_t>(nc));
    for (int c = 0; c < nc; ++c) {
        xc.row(c) = x.row(cand[static_cast<size_t>(c)]);
        query[static_cast<size_t>(c)] = row_flag[static_cast<size_t>(cand[static_cast<size_t>(c)])];
    }
    // Same positions, same radius and the same distance test as find_neighbours on the whole cloud:
    // the same neighbours. Candidates are in increasing global id, so the order is the same too.
    const NeighbourList nc_list = find_neighbours_of(xc, query, radius, threads);
    std::vector<int> local(static_cast<size_t>(nc), 0);
    for (int c = 0; c < nc; ++c) {
        if (query[static_cast<size_t>(c)]) local[static_cast<size_t>(c)] = 1;
        for (int p = nc_list.offsets[static_cast<size_t>(c)]; p < nc_list.offsets[static_cast<size_t>(c) + 1]; ++p)
            local[static_cast<size_t>(nc_list.indices[static_cast<size_t>(p)])] = 1;
    }
    RowHalo out;
    std::vector<int> to_local(static_cast<size_t>(nc), -1);
    for (int c = 0; c < nc; ++c) {
        if (!local[static_cast<size_t>(c)]) continue;
        to_local[static_cast<size_t>(c)] = static_cast<int>(out.local_to_global.size());
        out.local_to_global.push_back(cand[static_cast<size_t>(c)]);
        out.is_row.push_back(query[static_cast<size_t>(c)]);
    }
    const size_t nl = out.local_to_global.size();
    out.neighbours.offsets.assign(nl + 1, 0);
    out.neighbours.indices.reserve(nc_list.indices.size());
    for (int c = 0; c < nc; ++c) {
        const int l = to_local[static_cast<size_t>(c)];
        if (l < 0) continue;
        // The map is increasing, so each list stays sorted.
        for (int p = nc_list.offsets[static_cast<size_t>(c)]; p < nc_list.offsets[static_cast<size_t>(c) + 1]; ++p)
            out.neighbours.indices.push_back(to_local[static_cast<size_t>(nc_list.indices[static_cast<size_t>(p)])]);
        out.neighbours.offsets[static_cast<size_t>(l) + 1] = static_cast<int>(out.neighbours.indices.size());
    }
    out.row_local.reserve(rows.size());
    for (int i : rows) {
        // Binary search in the increasing local_to_global.
        const auto it = std::lower_bound(out.local_to_global.begin(), out.local_to_global.end(), i);
        out.row_local.push_back(static_cast<int>(it - out.local_to_global.begin()));
    }
    return out;
}

}  // namespace sphheat
