#pragma once
/// \file io_vtk.hpp
/// ParaView output: VTK XML unstructured points (.vtu, inline base64 binary) and a .pvd series.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sphheat/types.hpp"

namespace sphheat {

/// Point data of one .vtu file.
struct VtuFields {
    std::vector<std::pair<std::string, const Eigen::VectorXd*>> scalars;  ///< N values each
    std::vector<std::pair<std::string, const Points*>> vectors;           ///< N x 3 each
    std::vector<std::pair<std::string, std::vector<std::uint8_t>>> labels; ///< N codes each (UInt8)
};

/// \returns the .vtu document of N points (one VTK_VERTEX cell each, so ParaView draws them)
/// carrying `fields`, with the simulated time as field data "TimeValue".
std::string vtu_document(const Points& positions, const VtuFields& fields, double time);

/// \returns the <Points> and <Cells> sections of a .vtu for these N x 3 positions, encoded once so
/// that a series of outputs on fixed particles need not encode them again.
std::string vtu_geometry(const Points& positions);

/// \returns the .vtu document as vtu_document(positions, ...) does, with the geometry sections
/// given pre-encoded (vtu_geometry of the same `n_points` positions).
std::string vtu_document(const std::string& geometry, long n_points, const VtuFields& fields, double time);

/// \returns the .pvd collection listing (time, file name) pairs.
std::string pvd_document(const std::vector<std::pair<double, std::string>>& steps);

/// Points and scalar point data read from a .vtu file.
struct VtuPoints {
    Points positions;                                        ///< N x 3
    std::vector<std::pair<std::string, Eigen::VectorXd>> scalars;  ///< one-component point data
    /// \returns the scalar point data called `name`, or nullptr.
    const Eigen::VectorXd* scalar(const std::string& name) const;
};

/// \returns the points and one-component point data of a VTK XML UnstructuredGrid file whose
/// arrays are "ascii" or inline "binary" (base64, UInt32 or UInt64 header, uncompressed), as
/// ParaView and meshio write them. \throws std::invalid_argument naming the file and the problem
/// (appended or compressed data, a missing Points array, a bad array size).
VtuPoints read_vtu_points(const std::string& path);

}  // namespace sphheat
