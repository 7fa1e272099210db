#pragma once
/// \file types.hpp
/// Array and matrix aliases shared by the whole library.

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace sphheat {

/// N x 3 row-major matrix: one particle (or one vector) per row, bindable to a C-ordered NumPy array.
using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Row-major sparse matrix with 32-bit indices: the storage of every precomputed operator.
using SparseRowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

}  // namespace sphheat
