#include "sphheat/geometry/surface_mesh.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "sphheat/geometry/particles.hpp"

namespace sphheat {

namespace {

struct Key {
    std::uint64_t a, b, c;
    bool operator==(const Key& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct KeyHash {
    size_t operator()(const Key& k) const {
        std::uint64_t h = k.a * 0x9E3779B97F4A7C15ULL;
        h ^= k.b + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
        h ^= k.c + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
        return static_cast<size_t>(h);
    }
};
std::uint64_t bits(double v) {
    if (v == 0.0) v = 0.0;  // -0 and +0 are the same point
    std::uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    return u;
}

std::string lower_ext(const std::string& path) {
    const size_t dot = path.find_last_of('.');
    std::string e = dot == std::string::npos ? "" : path.substr(dot + 1);
    for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return e;
}

std::string trim(const std::string& s) {
    size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
    return s.substr(b, e - b);
}

int group_id(std::vector<std::string>& names, const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it != names.end()) return static_cast<int>(it - names.begin());
    names.push_back(name);
    return static_cast<int>(names.size()) - 1;
}

SurfaceMesh read_stl(const std::string& path, const std::string& data, double scale) {
    std::vector<Eigen::Vector3d> corners;
    std::vector<int> group;
    std::vector<std::string> names;
    // A binary STL has an 80-byte header (which may begin with "solid", so the size decides).
    bool binary = data.size() >= 84;
    std::uint32_t count = 0;
    if (binary) {
        std::memcpy(&count, data.data() + 80, 4);
        binary = data.size() == 84 + 50ULL * count;
    }
    if (binary) {
        const int g = group_id(names, "surface");
        for (std::uint32_t t = 0; t < count; ++t) {
            const char* rec = data.data() + 84 + 50ULL * t + 12;
            for (int k = 0; k < 3; ++k) {
                float f[3];
                std::memcpy(f, rec + 12 * k, 12);
                corners.emplace_back(f[0] * scale, f[1] * scale, f[2] * scale);
            }
            group.push_back(g);
        }
    } else {
        std::istringstream in(data);
        std::string line, word;
        int lineno = 0, g = -1, in_facet_vertices = 0;
        auto fail = [&](const std::string& msg) {
            throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": " + msg);
        };
        while (std::getline(in, line)) {
            ++lineno;
            std::istringstream ls(line);
            if (!(ls >> word)) continue;
            for (char& ch : word) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
            if (word == "solid") {
                std::string rest;
                std::getline(ls, rest);
                rest = trim(rest);
                g = group_id(names, rest.empty() ? "surface" : rest);
            } else if (word == "endsolid") {
                g = -1;
            } else if (word == "facet") {
                if (g < 0) fail("'facet' outside a 'solid' block");
                in_facet_vertices = 0;
            } else if (word == "vertex") {
                if (g < 0) fail("'vertex' outside a 'solid' block");
                Eigen::Vector3d p;
                if (!(ls >> p[0] >> p[1] >> p[2])) fail("expected 'vertex x y z'");
                if (++in_facet_vertices > 3) fail("a facet with more than 3 vertices");
                corners.push_back(p * scale);
            } else if (word == "endfacet") {
                if (in_facet_vertices != 3) fail("a facet with " + std::to_string(in_facet_vertices) + " vertices, expected 3");
                group.push_back(g);
            } else if (word != "outer" && word != "endloop") {
                fail("unexpected '" + word + "' in an ASCII STL");
            }
        }
    }
    Points c(static_cast<Eigen::Index>(corners.size()), 3);
    for (size_t k = 0; k < corners.size(); ++k) c.row(static_cast<Eigen::Index>(k)) = corners[k].transpose();
    return make_surface_mesh(c, group, names, path);
}

SurfaceMesh read_obj(const std::string& path, const std::string& data, double scale) {
    std::vector<Eigen::Vector3d> verts, corners;
    std::vector<int> group;
    std::vector<std::string> names;
    std::istringstream in(data);
    std::string line, word;
    int lineno = 0, g = -1;
    auto fail = [&](const std::string& msg) { throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": " + msg); };
    while (std::getline(in, line)) {
        ++lineno;
        std::istringstream ls(line);
        if (!(ls >> word) || word[0] == '#') continue;
        if (word == "v") {
            Eigen::Vector3d p;
            if (!(ls >> p[0] >> p[1] >> p[2])) fail("expected 'v x y z'");
            verts.push_back(p * scale);
        } else if (word == "g" || word == "o") {
            std::string rest;
            std::getline(ls, rest);
            rest = trim(rest);
            g = group_id(names, rest.empty() ? "surface" : rest);
        } else if (word == "f") {
            std::vector<int> ids;
            std::string tok;
            while (ls >> tok) {
                long id = 0;
                try {
                    id = std::stol(tok.substr(0, tok.find('/')));
                } catch (const std::exception&) {
                    fail("bad vertex reference '" + tok + "'");
                }
                if (id < 0) id += static_cast<long>(verts.size()) + 1;  // relative reference
                if (id < 1 || id > static_cast<long>(verts.size()))
                    fail("vertex reference " + tok + " outside 1.." + std::to_string(verts.size()));
                ids.push_back(static_cast<int>(id - 1));
            }
            if (ids.size() < 3) fail("a face with fewer than 3 vertices");
            if (g < 0) g = group_id(names, "surface");
            for (size_t k = 1; k + 1 < ids.size(); ++k) {  // fan: the polygon is assumed convex and planar
                corners.push_back(verts[static_cast<size_t>(ids[0])]);
                corners.push_back(verts[static_cast<size_t>(ids[k])]);
                corners.push_back(verts[static_cast<size_t>(ids[k + 1])]);
                group.push_back(g);
            }
        }
        // vt, vn, s, usemtl, mtllib, l: not needed for the solid
    }
    Points c(static_cast<Eigen::Index>(corners.size()), 3);
    for (size_t k = 0; k < corners.size(); ++k) c.row(static_cast<Eigen::Index>(k)) = corners[k].transpose();
    return make_surface_mesh(c, group, names, path);
}

}  // namespace

SurfaceMesh make_surface_mesh(const Points& corners, const std::vector<int>& group, std::vector<std::string> group_names,
                              std::string source) {
    const Eigen::Index nt = corners.rows() / 3;
    if (corners.rows() % 3 != 0 || static_cast<Eigen::Index>(group.size()) != nt)
        throw std::invalid_argument(source + ": expected 3 corners and one group per triangle");
    std::unordered_map<Key, int, KeyHash> ids;
    std::vector<Eigen::Vector3d> verts;
    std::vector<Eigen::Vector3i> tris;
    std::vector<int> tri_group;
    for (Eigen::Index t = 0; t < nt; ++t) {
        Eigen::Vector3i tri;
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3d p = corners.row(3 * t + k).transpose();
            if (!p.allFinite()) throw std::invalid_argument(source + ": triangle " + std::to_string(t) + " has a non-finite corner");
            const auto [it, inserted] = ids.emplace(Key{bits(p[0]), bits(p[1]), bits(p[2])}, static_cast<int>(verts.size()));
            if (inserted) verts.push_back(p);
            tri[k] = it->second;
        }
        const int g = group[static_cast<size_t>(t)];
        if (g < 0 || g >= static_cast<int>(group_names.size()))
            throw std::invalid_argument(source + ": triangle " + std::to_string(t) + " has group " + std::to_string(g) + " outside the names");
        const Eigen::Vector3d a = verts[static_cast<size_t>(tri[0])], b = verts[static_cast<size_t>(tri[1])],
                              c = verts[static_cast<size_t>(tri[2])];
        // Zero-area triangles carry no surface and no orientation.
        if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || (b - a).cross(c - a).norm() == 0.0) continue;
        tris.push_back(tri);
        tri_group.push_back(g);
    }
    if (tris.empty()) throw std::invalid_argument(source + ": the surface has no triangles of non-zero area");
    // Keep only the groups that are used, in their order of first appearance.
    std::vector<int> remap(group_names.size(), -1);
    std::vector<std::string> used;
    for (int& g : tri_group) {
        if (remap[static_cast<size_t>(g)] < 0) {
            remap[static_cast<size_t>(g)] = static_cast<int>(used.size());
            used.push_back(group_names[static_cast<size_t>(g)]);
        }
        g = remap[static_cast<size_t>(g)];
    }
    SurfaceMesh m;
    m.vertices.resize(static_cast<Eigen::Index>(verts.size()), 3);
    for (size_t k = 0; k < verts.size(); ++k) m.vertices.row(static_cast<Eigen::Index>(k)) = verts[k].transpose();
    m.triangles.resize(static_cast<Eigen::Index>(tris.size()), 3);
    for (size_t k = 0; k < tris.size(); ++k) m.triangles.row(static_cast<Eigen::Index>(k)) = tris[k].transpose();
    m.group = std::move(tri_group);
    m.group_names = std::move(used);
    m.source = std::move(source);
    return m;
}

SurfaceMesh read_surface(const std::string& path, double scale) {
    if (!(scale > 0.0) || !std::isfinite(scale)) {
        std::ostringstream s;
        s << path << ": scale = " << scale << " must be finite and positive";
        throw std::invalid_argument(s.str());
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::invalid_argument(path + ": cannot read the surface file");
    std::ostringstream s;
    s << in.rdbuf();
    const std::string data = s.str();
    const std::string ext = lower_ext(path);
    if (ext == "stl") return read_stl(path, data, scale);
    if (ext == "obj") return read_obj(path, data, scale);
    throw std::invalid_argument(path + ": unknown surface format '." + ext + "'; expected .stl or .obj");
}

double signed_volume(const SurfaceMesh& mesh) {
    // Summed in a fixed order (serial), so the result is deterministic.
    double v = 0.0;
    for (int t = 0; t < mesh.n_triangles(); ++t) {
        const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)).transpose();
        const Eigen::Vector3d b = mesh.vertices.row(mesh.triangles(t, 1)).transpose();
        const Eigen::Vector3d c = mesh.vertices.row(mesh.triangles(t, 2)).transpose();
        v += a.dot(b.cross(c));
    }
    return v / 6.0;
}

}  // namespace sphheat
