#pragma once
/// \file surface_mesh.hpp
/// A closed triangulated surface read from STL (binary or ASCII), OBJ, PLY (ASCII or binary) or
/// OFF, with its named groups; vertices welded within a tolerance.

#include <array>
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
    /// F: index of each triangle in the file (polygons counted after their fan split), for messages.
    std::vector<int> source_face;
    int n_zero_area_dropped = 0;   ///< triangles dropped for zero area (after welding)
    int n_duplicate_dropped = 0;   ///< triangles dropped as repeats of another (same three vertices)
    /// Pairs of triangles on the same three vertices wound in opposite senses, dropped together
    /// (a face shared by two touching solids, or a zero-thickness sheet): the corners of the
    /// first of each pair (3 rows per pair), and the pair's triangle indices in the file.
    std::vector<Eigen::Vector3d> cancelled_corners;
    std::vector<std::array<int, 2>> cancelled_faces;
    int n_welded = 0;              ///< corners merged into a vertex at a different position (within the tolerance)
    double weld_distance = 0.0;    ///< the absolute weld tolerance used (length)
    std::vector<std::string> warnings;  ///< reading notes (e.g. bytes after a binary STL's triangles)

    /// \returns F, the number of triangles.
    int n_triangles() const { return static_cast<int>(triangles.rows()); }
};

/// \returns the surface in `path`: ".stl" (binary or ASCII; each `solid NAME` block a group; a
/// binary file is recognised by its triangle count even when its header begins with "solid" or
/// bytes follow the triangles), ".obj" (`v`, `f` with polygons fanned into triangles, `g`/`o`
/// groups), ".ply" (ASCII, binary little or big endian; `vertex` x, y, z and `face` lists fanned
/// into triangles) or ".off". Vertices closer than weld_tolerance times the bounding-box diagonal
/// are merged (see make_surface_mesh). Coordinates are multiplied by `scale` (> 0), so a file in
/// mm with scale = 1e-3 gives metres.
/// \throws std::invalid_argument naming the file (and line or record, for each format) for an
/// unreadable file, an unknown extension, a malformed or truncated record, a vertex id out of
/// range, a non-finite coordinate or an empty surface.
SurfaceMesh read_surface(const std::string& path, double scale = 1.0, double weld_tolerance = 1e-7);

/// \returns the mesh of the given triangle corners (3 rows per triangle), validating ids and
/// coordinates; used by the readers and by tests. Corners closer than weld_tolerance (>= 0)
/// times the corners' bounding-box diagonal become one vertex (the first one met; a spatial hash,
/// deterministic, O(number of corners)); 0 merges exactly equal corners only. Triangles of zero
/// area after welding are dropped, and so are repeats of a triangle (same three vertices): a
/// repeat wound the same way is dropped, a pair wound in opposite senses (a face shared by two
/// touching shells) is dropped whole. The counts go into the mesh.
SurfaceMesh make_surface_mesh(const Points& corners, const std::vector<int>& group,
                              std::vector<std::string> group_names, std::string source, double weld_tolerance = 1e-7);

/// \returns the enclosed volume sum over triangles of (a x b) . c / 6 (positive when the
/// triangles are wound counter-clockwise seen from outside).
double signed_volume(const SurfaceMesh& mesh);

}  // namespace sphheat
