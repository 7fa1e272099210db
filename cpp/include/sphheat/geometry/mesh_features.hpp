#pragma once
/// \file mesh_features.hpp
/// Checks of a triangle surface (closed, manifold, consistently wound, outward, non-zero volume),
/// its feature edges and corners, and its patches: the named groups split by feature edges.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sphheat/geometry/surface_mesh.hpp"

namespace sphheat {

/// The edges of a closed manifold surface: each edge is shared by exactly two triangles.
struct MeshEdges {
    std::vector<std::array<int, 2>> vertex;  ///< E vertex pairs (smaller id first)
    std::vector<std::array<int, 2>> face;    ///< E triangle pairs
    /// F x 3: edge id of triangle side k, from corner k to corner k+1 (mod 3).
    Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> triangle_edge;
};

/// \returns the edges of `mesh`, checking that it is closed and manifold and consistently wound:
/// an edge used by one triangle (open surface), by more than two (non-manifold), or by two
/// triangles that run along it in the same direction (inconsistent winding) is an error giving
/// the count of such edges and up to three of them, each with its end points and the file's
/// triangle numbers (SurfaceMesh::source_face).
/// \throws std::invalid_argument as described, naming mesh.source.
MeshEdges mesh_edges(const SurfaceMesh& mesh);

/// The shells of a checked surface (connected components across its edges) and the solids they make.
struct MeshShells {
    std::vector<int> triangle_shell;  ///< F shell ids; shells are numbered by their first triangle
    std::vector<double> volume;       ///< S signed volumes after orientation (< 0: a cavity)
    std::vector<int> depth;           ///< S: how many other shells enclose the shell (odd: a cavity)
    std::vector<int> parent;          ///< S: the innermost shell enclosing it, or -1
    std::vector<int> body;            ///< S body ids (a cavity is in its parent's body)
    int n_bodies = 0;
    /// Pairs of shells (smaller id first) whose triangles intersect or touch.
    std::vector<std::array<int, 2>> overlapping;
};

/// Checks that `mesh` bounds a solid (mesh_edges), finds its shells and orients each outward.
/// A shell whose triangles intersect each other (pairs that share no vertex, found through a BVH
/// of the triangle boxes) is an error naming two such triangles and a point of each. A shell
/// enclosed by an odd number of others (one vertex tested by ray parity) is a cavity and is wound
/// inward, the others outward; a shell wound the other way is flipped in place, with a message in
/// `warnings`. A shell enclosing a volume below 1e-12 of its bounding box's is an error. Shells
/// whose triangles intersect or touch one another are recorded in shells->overlapping and united
/// into one body unless `keep_bodies`; disjoint shells are separate bodies.
/// \returns the edges of the oriented surface.
/// \throws std::invalid_argument as described, naming mesh.source.
MeshEdges check_and_orient(SurfaceMesh& mesh, std::vector<std::string>& warnings, MeshShells* shells = nullptr,
                           bool keep_bodies = false);

/// The patches of a surface and the features between them.
struct SurfacePatches {
    Points face_normal;                  ///< F x 3 outward unit normals
    Eigen::VectorXd face_area;           ///< F areas
    std::vector<int> face_patch;         ///< F patch ids
    std::vector<std::string> names;      ///< P names: "GROUP" or "GROUP_1", "GROUP_2", ...
    std::vector<int> patch_group;        ///< P group ids
    std::vector<char> patch_planar;      ///< P: 1 when all its triangles share one normal
    std::vector<char> edge_boundary;     ///< E: 1 when the two triangles lie on different patches
    std::vector<char> edge_feature;      ///< E: 1 when the dihedral angle exceeds feature_angle
    std::vector<char> vertex_corner;     ///< V: 1 at corners (see find_patches)
    /// Outward normal of patch p at vertex v (angle-weighted over the patch's triangles at v);
    /// the entries of vertex v are [normal_begin[v], normal_begin[v+1]).
    std::vector<int> normal_begin, normal_patch;
    Points normal;
    /// \returns the normal of patch p at vertex v (throws std::logic_error when p is not at v).
    Eigen::Vector3d vertex_normal(int v, int p) const;
};

/// Finds feature edges (angle between the two triangles' normals above feature_angle, in
/// degrees), splits each named group into the regions they separate, and marks corners:
/// vertices where three or more patch-boundary edges meet, where a patch boundary turns by more
/// than feature_angle, or cone points (incident normals spanning more than 2 feature_angle with
/// no patch boundary through the vertex). A feature edge that separates nothing (a crease that
/// ends inside a region) leaves the region whole and is not sampled as an edge.
SurfacePatches find_patches(const SurfaceMesh& mesh, const MeshEdges& edges, double feature_angle);

}  // namespace sphheat
