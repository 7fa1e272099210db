#pragma once
/// \file surface_mesh.hpp
/// A closed triangulated surface read from STL (binary or ASCII) or OBJ, with its named groups.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sphheat/types.hpp"

namespace sphheat {

/// A triangle surface: V vertices, F triangles (three vertex ids each, counter-clockwise seen from
/// outside once oriented), and the named group of each triangle.
struct SurfaceMesh {
    Points vertices;                              ///< V x 3, in the file's length unit (times scale)
    Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> triangles;  ///< F x 3 vertex ids
    std::vector<int> group;                       ///< F group ids into group_names
    std::vector<std::string> group_names;         ///< G distinct names ("surface" when the file has none)
    std::string source;                           ///< the file it came from, for messages

    /// \returns F, the number of triangles.
    int n_triangles() const { return static_cast<int>(triangles.rows()); }
};

/// \returns the surface in `path`: ".stl" (binary or ASCII; each `solid NAME` block a group),
/// ".obj" (`v`, `f` with polygons fanned into triangles, `g`/`o` groups). Vertices that coincide
/// exactly are merged (STL stores each triangle's corners separately). Coordinates are multiplied
/// by `scale` (> 0), so a file in mm with scale = 1e-3 gives metres.
/// \throws std::invalid_argument naming the file (and line, for text formats) for an unreadable
/// file, an unknown extension, a malformed record, a non-finite coordinate or an empty surface.
/// Degenerate (zero-area) triangles are dropped.
SurfaceMesh read_surface(const std::string& path, double scale = 1.0);

/// \returns the mesh in the given in-memory form (merging exactly coincident vertices, dropping
/// zero-area triangles), validating ids and coordinates; used by the readers and by tests.
SurfaceMesh make_surface_mesh(const Points& corners, const std::vector<int>& group,
                              std::vector<std::string> group_names, std::string source);

/// \returns the enclosed volume sum over triangles of (a x b) . c / 6 (positive when the
/// triangles are wound counter-clockwise seen from outside).
double signed_volume(const SurfaceMesh& mesh);

}  // namespace sphheat
