#pragma once
/// \file step_kernel.hpp
/// The explicit step's fused kernels on the positive scheme's matrix A (SemiDiscrete::direct):
/// one pass over the CSR rows computes each row's rate r_i = sum_j a_ij y_j + b_i and the stage
/// update that uses it, so the rate never goes to memory and is never read back. Fixed
/// (Dirichlet) rows are handled in the same pass (their rate is 0; Euler writes their imposed
/// value). Rows are split between threads by non-zeros; every row is written by one thread with
/// the serial order of its sum, so results are bit-identical for any thread count.
///
/// With float64 storage the arithmetic is exactly that of apply_direct followed by the stage
/// update (same operations in the same order), so the results are the same bits as the two-pass
/// form. With float32 storage (store_float_values) the step reads A's off-diagonal values as
/// float and forms r_i = s_i y_i + sum_{j != i} a_ij (y_j - y_i) + b_i in double, with s_i the
/// row sum of A in double: a constant field sees exactly its double-precision rate, and the
/// float rounding (relative 6e-8) touches only the differences.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "sphheat/time/semi_discrete.hpp"

namespace sphheat {

/// How the explicit step stores A's values.
enum class Storage : std::uint8_t {
    float64 = 0,  ///< the step reads A in double (the default)
    float32 = 1,  ///< the step reads A's off-diagonal values as float, accumulating in double
};

/// \returns "float64" or "float32"; storage_from_string is the inverse (throws
/// std::invalid_argument naming the accepted values on other names).
std::string to_string(Storage s);
Storage storage_from_string(const std::string& name);

/// \returns true when the fused kernels apply to p (the positive scheme's single matrix).
inline bool has_fused_kernel(const SemiDiscrete& p) { return p.direct.rows() > 0; }

/// Fills p.direct_f (A's values as float on A's pattern, 0 on the diagonal) and
/// p.direct_row_sum (N row sums of A in double) from p.direct.
/// \throws std::invalid_argument when p has no positive-scheme matrix.
void store_float_values(SemiDiscrete& p);

/// Clears the float copy (the step then reads A in double).
void clear_float_values(SemiDiscrete& p);

/// Recomputes the float copy of row i after its diagonal changed (forcing); no-op without a copy.
void refresh_float_row(SemiDiscrete& p, int i);

// Aliasing contract of the four kernels below. Their row loops read through __restrict
// pointers, so an output that shares storage with anything the kernel reads is undefined
// behaviour, not just a different answer. Every output (out; k and z; t; y2) must be storage of
// its own: it differs from every input vector and from p's arrays (direct's values, direct_f,
// direct_row_sum, direct_b, source, inv_rho_c, fixed_value), and two outputs differ from each
// other. Read-only inputs may share storage with each other (e.g. y0 and y1). The wrappers throw
// std::invalid_argument (once per call) when an output's data() equals an input's or one of p's.

/// Forward Euler in one pass: out_i = y_i + dt (sum_j a_ij y_j + b_i) at free rows, fixed_value
/// at fixed rows, b = direct_b + Q / (rho c). Aliasing: `out` must differ from `y` and from p's arrays.
/// \returns the first row whose new value is not finite, or -1.
int fused_euler(const SemiDiscrete& p, const Eigen::VectorXd& y, Eigen::VectorXd& out, double dt);

/// A rate and an update from it in one pass: k_i = (A y + b)_i (0 at fixed rows) and
/// z_i = y_i + c k_i (the first stage of Heun and of RKL2). Aliasing: `k` and `z` must differ
/// from `y`, from each other (k vs z) and from p's arrays.
void fused_rate_update(const SemiDiscrete& p, const Eigen::VectorXd& y, Eigen::VectorXd& k, double c,
                       Eigen::VectorXd& z);

/// Heun's second stage in one pass: t_i <- t_i + 0.5 dt (k1_i + (A y + b)_i) at free rows,
/// fixed_value at fixed rows. `t` is read and written in place. Aliasing: `t` must differ from
/// `y`, from `k1` (t vs k1) and from p's arrays; `y` and `k1` may share storage.
void fused_heun_finish(const SemiDiscrete& p, const Eigen::VectorXd& y, const Eigen::VectorXd& k1, double dt,
                       Eigen::VectorXd& t);

/// One RKL2 stage in one pass, with f = A y1 + b (0 at fixed rows):
/// y2_i <- mu y1_i + nu y2_i + (1 - mu - nu) y0_i + mut dt f_i + gat dt f0_i. `y2` is read and
/// written in place. Aliasing: `y2` must differ from `y1`, `y0` and `f0` (y2 vs y0/f0) and from
/// p's arrays; `y1`, `y0` and `f0` may share storage with each other.
void fused_rkl2_stage(const SemiDiscrete& p, const Eigen::VectorXd& y1, Eigen::VectorXd& y2, const Eigen::VectorXd& y0,
                      const Eigen::VectorXd& f0, double mu, double nu, double mut, double gat, double dt);

}  // namespace sphheat
