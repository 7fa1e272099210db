#include "sphheat/discretisation/positive_rows.hpp"

#include <optional>
#include <stdexcept>
#include <string>

#include "sphheat/discretisation/neighbours.hpp"
#include "sphheat/discretisation/operators.hpp"
#include "sphheat/discretisation/row_halo.hpp"

namespace sphheat {

PositiveRows assemble_positive_rows(const PositiveRowInputs& in, const std::vector<int>& rows, int threads,
                                    const PositiveLaplacianOptions& options) {
    const ParticleSet& all = in.particles;
    const int n = all.size();
    const Eigen::Index m = static_cast<Eigen::Index>(all.member_patch().size());
    if (in.conductivity.rows() != n || in.inv_rho_c.size() != n || static_cast<int>(in.fixed.size()) != n ||
        in.ghost_normal.rows() != m || in.ghost_c0.size() != m || in.ghost_c1.size() != m) {
        throw std::invalid_argument("assemble_positive_rows: conductivity, 1/(rho c) and Dirichlet flags need " +
                                    std::to_string(n) + " rows (one per particle), the ghost normals and c0, c1 " +
                                    std::to_string(m) + " (one per boundary membership)");
    }
    // The rows' halo covers 2h; where a row's stencil needs a support grown past 2h (the fallbacks of
    // positive_laplacian), the halo is rebuilt over grow_limit x 2h and the rows solved again, so
    // that every row sees the neighbours it has in the whole cloud.
    const double radius = in.kernel.support_factor() * in.h;
    RowHalo halo;
    std::optional<ParticleSet> local_set;
    Points lambda;
    Eigen::VectorXd inv_rho_c, c0, c1;
    std::vector<char> skip;
    PositiveLaplacian stencils;
    PositiveBoundaryTerms terms;
    SparseRowMatrix a;
    for (int pass = 0; pass < 2; ++pass) {
        halo = find_row_halo(all.positions(), rows, pass == 0 ? radius : options.grow_limit * radius, threads);
        if (pass == 1) {
            // The 2h lists of the rows within the wider halo: the same neighbours, in increasing id.
            const Points lx = all.positions()(halo.local_to_global, Eigen::all);
            std::vector<char> query(halo.is_row.begin(), halo.is_row.end());
            halo.neighbours = find_neighbours_of(lx, query, radius, threads);
        }
        const std::vector<int>& ids = halo.local_to_global;
        const int nl = static_cast<int>(ids.size());

        // The local arrays: the rows and their halo, in increasing global id, so that every neighbour
        // list and every membership keeps the order of the whole-cloud assembly (and with it the bits).
        local_set.emplace(all.subset(ids));
        const ParticleSet& local = *local_set;
        lambda.resize(nl, 3);
        inv_rho_c.resize(nl);
        skip.assign(static_cast<size_t>(nl), 0);
        const Eigen::Index ml = static_cast<Eigen::Index>(local.member_patch().size());
        Points ghost(ml, 3);
        c0.resize(ml);
        c1.resize(ml);
        for (int l = 0; l < nl; ++l) {
            const int i = ids[static_cast<size_t>(l)];
            lambda.row(l) = in.conductivity.row(i);
            inv_rho_c[l] = in.inv_rho_c[i];
            // Halo particles get no stencil: their own neighbourhoods are incomplete.
            skip[static_cast<size_t>(l)] = in.fixed[static_cast<size_t>(i)] || !halo.is_row[static_cast<size_t>(l)];
            for (int k = all.patch_begin(i), q = local.patch_begin(l); k < all.patch_begin(i + 1); ++k, ++q) {
                ghost.row(q) = in.ghost_normal.row(k);
                c0[q] = in.ghost_c0[k];
                c1[q] = in.ghost_c1[k];
            }
        }
        const StencilContext ctx{local, halo.neighbours, in.kernel, in.h};
        const Points div_lambda = plain_axis_derivatives(ctx, lambda, halo.is_row, threads);
        if (pass == 0) {
            // A row that fails within the 2h halo may still have a (grown) stencil in the whole cloud.
            try {
                stencils = positive_laplacian(ctx, lambda, div_lambda, skip, ghost, threads, options);
            } catch (const std::invalid_argument&) {
                continue;
            }
        } else {
            stencils = positive_laplacian(ctx, lambda, div_lambda, skip, ghost, threads, options);
        }
        terms = positive_boundary_terms(local, stencils, skip, c0, c1);
        a = assemble_positive_operator(stencils.weights, terms.diagonal, inv_rho_c, skip, threads);

        bool grown = false;
        for (int l = 0; l < nl; ++l) grown = grown || (halo.is_row[static_cast<size_t>(l)] && stencils.support[l] > in.h);
        if (!grown) break;
    }
    const std::vector<int>& ids = halo.local_to_global;
    const int nl = static_cast<int>(ids.size());

    // The rows, in the order given, with global column ids (the map is increasing: columns stay sorted).
    auto extract = [&](const SparseRowMatrix& s) {
        const int r = static_cast<int>(halo.row_local.size());
        SparseRowMatrix out(r, n);
        int* outer = out.outerIndexPtr();
        outer[0] = 0;
        for (int k = 0; k < r; ++k) {
            const int l = halo.row_local[static_cast<size_t>(k)];
            outer[k + 1] = outer[k] + (s.outerIndexPtr()[l + 1] - s.outerIndexPtr()[l]);
        }
        out.resizeNonZeros(outer[r]);
        for (int k = 0; k < r; ++k) {
            const int l = halo.row_local[static_cast<size_t>(k)];
            int at = outer[k];
            for (int p = s.outerIndexPtr()[l]; p < s.outerIndexPtr()[l + 1]; ++p, ++at) {
                out.innerIndexPtr()[at] = ids[static_cast<size_t>(s.innerIndexPtr()[p])];
                out.valuePtr()[at] = s.valuePtr()[p];
            }
        }
        return out;
    };
    PositiveRows out;
    out.rows = rows;
    out.weights = extract(stencils.weights);
    out.a = extract(a);
    out.b.resize(static_cast<Eigen::Index>(rows.size()));
    for (size_t k = 0; k < rows.size(); ++k) {
        const int l = halo.row_local[k];
        out.b[static_cast<Eigen::Index>(k)] = inv_rho_c[l] * terms.rhs[l];
    }
    out.halo = nl - static_cast<int>(rows.size());
    return out;
}

}  // namespace sphheat
