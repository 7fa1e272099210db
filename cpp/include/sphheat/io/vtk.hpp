#pragma once
/// \file io_vtk.hpp
/// ParaView output: VTK XML unstructured points (.vtu: field files with raw appended data, clouds
/// with inline base64) and a .pvd series.

#include <cstdint>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sphheat/geometry/particles.hpp"
#include "sphheat/types.hpp"

namespace sphheat {

/// Point data of one .vtu file.
struct VtuFields {
    std::vector<std::pair<std::string, const Eigen::VectorXd*>> scalars;  ///< N values each
    std::vector<std::pair<std::string, const Points*>> vectors;           ///< N x 3 each
    std::vector<std::pair<std::string, std::vector<std::uint8_t>>> labels; ///< N codes each (UInt8)
    /// Field data besides "TimeValue", one ascii tuple each: (name, VTK type such as "Int64",
    /// "UInt64" or "Float64", the value as text, e.g. written with 17 digits so it reads back exact).
    std::vector<std::tuple<std::string, std::string, std::string>> field_values;
    /// Names of scalars written as Float64 even when the document is float32 (e.g. "T", which a
    /// restart must read back exactly).
    std::vector<std::string> keep_double;
};

/// Precision of the floating-point arrays of a field document.
enum class VtuPrecision { float64, float32 };

/// The <Points> and <Cells> of N fixed particles (one VTK_VERTEX cell each, so ParaView draws
/// them), made once a run: their raw appended blocks and the XML that points at them.
struct VtuGeometry {
    long n_points = 0;
    VtuPrecision precision = VtuPrecision::float64;
    std::string raw;  ///< appended blocks (UInt64 byte count, then the bytes): points, connectivity, offsets, types
    std::string xml;  ///< the <Points> and <Cells> sections, offsets into `raw`
};

/// \returns the geometry of these N x 3 positions; Points in Float64 or Float32 as `precision`
/// says, connectivity and offsets as Int32 (Int64 past 2^31 - 1 points), types UInt8.
VtuGeometry vtu_geometry(const Points& positions, VtuPrecision precision = VtuPrecision::float64);

/// \returns the .vtu document of the geometry's N points carrying `fields`, with the simulated
/// time as field data "TimeValue": VTK XML version 1.0, header_type UInt64, every array in one
/// <AppendedData encoding="raw"> block (no base64, no per-value formatting), as ParaView, VTK and
/// meshio read it. The floating-point point data are Float64, or Float32 when the geometry is
/// VtuPrecision::float32 (rounded to nearest), except the scalars in fields.keep_double.
std::string vtu_document(const VtuGeometry& geometry, const VtuFields& fields, double time);

/// \returns vtu_document(vtu_geometry(positions), fields, time): Float64 throughout.
std::string vtu_document(const Points& positions, const VtuFields& fields, double time);

/// \returns the .pvd collection listing (time, file name) pairs.
std::string pvd_document(const std::vector<std::pair<double, std::string>>& steps);

/// Points and scalar point data read from a .vtu file.
struct VtuPoints {
    Points positions;                                        ///< N x 3
    std::vector<std::pair<std::string, Eigen::VectorXd>> scalars;  ///< one-component point data
    std::vector<std::pair<std::string, Points>> vectors;           ///< three-component point data
    std::vector<std::pair<std::string, std::vector<std::string>>> strings;  ///< String field data
    /// Numeric ascii field data (such as "TimeValue"), each as its whitespace-separated tokens,
    /// so that the caller parses them exactly.
    std::vector<std::pair<std::string, std::vector<std::string>>> field_values;
    /// \returns the tokens of the numeric ascii field data called `name`, or nullptr.
    const std::vector<std::string>* field_value(const std::string& name) const;
    /// \returns the scalar point data called `name`, or nullptr.
    const Eigen::VectorXd* scalar(const std::string& name) const;
    /// \returns the 3-component point data called `name`, or nullptr.
    const Points* vector(const std::string& name) const;
};

/// \returns the .vtu document of a whole cloud: point data "volume", "body" (Int32 body id: 0,
/// the cloud being one body), and for k = 0 .. K-1 (K the
/// most patches any particle lies on) "patch_k" (Int32 patch id, -1 for none) and "normal_k"
/// (its outward normal, zero for none); field data "patch_names" (a VTK String array). With
/// `areas` (M values, one per membership in ParticleSet order, e.g. Solver::boundary_areas) also
/// "area_k" (m^2, 0 for none).
std::string cloud_vtu_document(const ParticleSet& particles, const Eigen::VectorXd* areas = nullptr);

/// Writes cloud_vtu_document(particles, areas) to `path` atomically. \throws std::runtime_error
/// naming the path when it cannot be written, std::invalid_argument when `areas` has not M values.
void write_cloud_vtu(const std::string& path, const ParticleSet& particles, const Eigen::VectorXd* areas = nullptr);

/// \returns the cloud of a .vtu file: positions, point data "volume" and, when present, the
/// memberships written by cloud_vtu_document. \throws std::invalid_argument naming the file and
/// what is missing or wrong (a patch id outside the names, a membership with a zero normal).
ParticleSet read_cloud_vtu(const std::string& path);

/// \returns true when the .vtu file carries memberships ("patch_0" point data).
bool vtu_has_memberships(const VtuPoints& vtu);

/// \returns the points and one-component point data of a VTK XML UnstructuredGrid file whose
/// arrays are "ascii", inline "binary" (base64) or "appended" to an <AppendedData
/// encoding="raw"> block (UInt32 or UInt64 headers, uncompressed), as ParaView, meshio and
/// vtu_document write them. \throws std::invalid_argument naming the file and the problem
/// (base64-appended or compressed data, a missing Points array, a bad array size or offset).
VtuPoints read_vtu_points(const std::string& path);

}  // namespace sphheat
