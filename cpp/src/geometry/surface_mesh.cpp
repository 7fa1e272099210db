#include "sphheat/geometry/surface_mesh.hpp"

#include <algorithm>
#include <array>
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

Points to_points(const std::vector<Eigen::Vector3d>& corners) {
    Points c(static_cast<Eigen::Index>(corners.size()), 3);
    for (size_t k = 0; k < corners.size(); ++k) c.row(static_cast<Eigen::Index>(k)) = corners[k].transpose();
    return c;
}

SurfaceMesh read_stl(const std::string& path, const std::string& data, double scale, double weld) {
    size_t trailing = 0;
    std::vector<Eigen::Vector3d> corners;
    std::vector<int> group;
    std::vector<std::string> names;
    // A binary STL has an 80-byte header, which may begin with "solid" like an ASCII file, then a
    // triangle count and 50 bytes per triangle; exporters sometimes append bytes. The file is
    // taken as ASCII when it begins with "solid" and its first 4 kB are printable text holding a
    // facet or the closing "endsolid"; else as binary when it holds the triangles it announces.
    std::uint32_t count = 0;
    if (data.size() >= 84) std::memcpy(&count, data.data() + 80, 4);
    const bool fits = data.size() >= 84 && data.size() >= 84 + 50ULL * count;
    bool ascii = false;
    {
        size_t b = 0;
        while (b < data.size() && std::isspace(static_cast<unsigned char>(data[b]))) ++b;
        if (data.compare(b, 5, "solid") == 0) {
            const size_t n = std::min<size_t>(data.size(), 4096);
            bool text = true;
            for (size_t q = 0; q < n && text; ++q) {
                const unsigned char ch = static_cast<unsigned char>(data[q]);
                text = ch == '\t' || ch == '\n' || ch == '\r' || (ch >= 32 && ch < 127);
            }
            const std::string head = data.substr(0, n);
            ascii = text && (head.find("facet") != std::string::npos || head.find("endsolid") != std::string::npos);
        }
    }
    const bool binary = !ascii && fits;
    if (!ascii && !fits) {
        std::ostringstream m;
        if (data.size() < 84)
            m << path << ": not an ASCII STL (no 'solid' with facets) and too short (" << data.size()
              << " bytes) for a binary STL's 84-byte header";
        else
            m << path << ": truncated binary STL: the header announces " << count << " triangles, which need "
              << 84 + 50ULL * count << " bytes, but the file has " << data.size();
        throw std::invalid_argument(m.str());
    }
    if (binary && data.size() > 84 + 50ULL * count)
        trailing = data.size() - (84 + 50ULL * count);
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
    SurfaceMesh m = make_surface_mesh(to_points(corners), group, names, path, weld);
    if (trailing) {
        m.warnings.push_back(path + ": " + std::to_string(trailing) + " bytes after the " + std::to_string(count) +
                             " triangles of the binary STL were ignored");
    }
    return m;
}

SurfaceMesh read_obj(const std::string& path, const std::string& data, double scale, double weld) {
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
    return make_surface_mesh(to_points(corners), group, names, path, weld);
}

// Fans polygon `ids` of `verts` into triangles appended to corners (the polygon is assumed convex
// and planar, as exporters write them).
void fan(const std::vector<Eigen::Vector3d>& verts, const std::vector<long>& ids, std::vector<Eigen::Vector3d>& corners,
         std::vector<int>& group, int g) {
    for (size_t k = 1; k + 1 < ids.size(); ++k) {
        corners.push_back(verts[static_cast<size_t>(ids[0])]);
        corners.push_back(verts[static_cast<size_t>(ids[k])]);
        corners.push_back(verts[static_cast<size_t>(ids[k + 1])]);
        group.push_back(g);
    }
}

// PLY (Turk's polygon file format): a text header naming elements and their typed properties,
// then the records in ASCII or binary (either byte order).
SurfaceMesh read_ply(const std::string& path, const std::string& data, double scale, double weld) {
    enum class Type { i8, u8, i16, u16, i32, u32, f32, f64 };
    struct Property {
        std::string name;
        Type type = Type::f32;
        bool list = false;
        Type count_type = Type::u8;
    };
    struct Element {
        std::string name;
        long count = 0;
        std::vector<Property> props;
    };
    auto type_of = [&](const std::string& t, int line) {
        static const std::pair<const char*, Type> table[] = {
            {"char", Type::i8},   {"int8", Type::i8},     {"uchar", Type::u8},   {"uint8", Type::u8},    {"short", Type::i16},
            {"int16", Type::i16}, {"ushort", Type::u16},  {"uint16", Type::u16}, {"int", Type::i32},     {"int32", Type::i32},
            {"uint", Type::u32},  {"uint32", Type::u32},  {"float", Type::f32},  {"float32", Type::f32}, {"double", Type::f64},
            {"float64", Type::f64}};
        for (const auto& [n, ty] : table)
            if (t == n) return ty;
        throw std::invalid_argument(path + ":" + std::to_string(line) + ": unknown PLY property type '" + t + "'");
    };
    std::vector<Element> elements;
    int format = -1;  // 0 ascii, 1 little endian, 2 big endian
    size_t pos = 0;
    int lineno = 0;
    auto next_line = [&](std::string& line) {
        if (pos >= data.size()) return false;
        size_t e = data.find('\n', pos);
        if (e == std::string::npos) e = data.size();
        line = data.substr(pos, e - pos);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        pos = e + 1;
        ++lineno;
        return true;
    };
    std::string line, word;
    if (!next_line(line) || trim(line) != "ply") throw std::invalid_argument(path + ":1: a PLY file must begin with 'ply'");
    for (;;) {
        if (!next_line(line)) throw std::invalid_argument(path + ": the PLY header has no 'end_header'");
        std::istringstream ls(line);
        if (!(ls >> word)) continue;
        if (word == "end_header") break;
        if (word == "comment" || word == "obj_info") continue;
        if (word == "format") {
            std::string f;
            ls >> f;
            format = f == "ascii" ? 0 : f == "binary_little_endian" ? 1 : f == "binary_big_endian" ? 2 : -1;
            if (format < 0) throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": unknown PLY format '" + f + "'");
        } else if (word == "element") {
            Element el;
            if (!(ls >> el.name >> el.count) || el.count < 0)
                throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": expected 'element NAME COUNT'");
            elements.push_back(el);
        } else if (word == "property") {
            if (elements.empty()) throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": 'property' before any 'element'");
            Property pr;
            std::string t;
            ls >> t;
            if (t == "list") {
                std::string ct, it;
                ls >> ct >> it >> pr.name;
                pr.list = true;
                pr.count_type = type_of(ct, lineno);
                pr.type = type_of(it, lineno);
            } else {
                pr.type = type_of(t, lineno);
                ls >> pr.name;
            }
            if (pr.name.empty()) throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": a property without a name");
            elements.back().props.push_back(pr);
        } else {
            throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": unexpected '" + word + "' in the PLY header");
        }
    }
    if (format < 0) throw std::invalid_argument(path + ": the PLY header has no 'format' line");
    const bool swap = format == 2;
    auto size_of = [](Type t) { return t == Type::i8 || t == Type::u8 ? 1 : t == Type::i16 || t == Type::u16 ? 2 : t == Type::f64 ? 8 : 4; };
    // Binary scalar at data[pos], advancing pos.
    auto read_binary = [&](Type t, const std::string& where) -> double {
        const int n = size_of(t);
        if (pos + static_cast<size_t>(n) > data.size())
            throw std::invalid_argument(path + ": the PLY file ends inside " + where);
        unsigned char b[8];
        std::memcpy(b, data.data() + pos, static_cast<size_t>(n));
        pos += static_cast<size_t>(n);
        if (swap) std::reverse(b, b + n);
        switch (t) {
            case Type::i8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
            case Type::u8: return b[0];
            case Type::i16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
            case Type::u16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
            case Type::i32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
            case Type::u32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
            case Type::f32: { float v; std::memcpy(&v, b, 4); return v; }
            case Type::f64: { double v; std::memcpy(&v, b, 8); return v; }
        }
        return 0.0;
    };
    std::vector<Eigen::Vector3d> verts, corners;
    std::vector<int> group;
    std::vector<std::string> names{"surface"};
    bool have_faces = false;
    for (const Element& el : elements) {
        int ix = -1, iy = -1, iz = -1, iface = -1;
        for (size_t q = 0; q < el.props.size(); ++q) {
            const std::string& n = el.props[q].name;
            if (n == "x") ix = static_cast<int>(q);
            if (n == "y") iy = static_cast<int>(q);
            if (n == "z") iz = static_cast<int>(q);
            if (el.props[q].list && (n == "vertex_indices" || n == "vertex_index")) iface = static_cast<int>(q);
        }
        const bool is_vertex = el.name == "vertex", is_face = el.name == "face";
        if (is_vertex && (ix < 0 || iy < 0 || iz < 0)) throw std::invalid_argument(path + ": the PLY vertex element has no x, y and z");
        if (is_face && iface < 0) throw std::invalid_argument(path + ": the PLY face element has no vertex_indices list");
        have_faces = have_faces || is_face;
        std::vector<double> scalars(el.props.size());
        std::vector<long> ids;
        for (long r = 0; r < el.count; ++r) {
            const std::string where = "record " + std::to_string(r) + " of element '" + el.name + "'";
            ids.clear();
            if (format == 0) {
                if (!next_line(line)) throw std::invalid_argument(path + ": the PLY file ends before " + where);
                std::istringstream ls(line);
                for (size_t q = 0; q < el.props.size(); ++q) {
                    const Property& pr = el.props[q];
                    double v;
                    if (!(ls >> v)) throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": expected a number for '" + pr.name + "' (" + where + ")");
                    if (!pr.list) { scalars[q] = v; continue; }
                    for (long k = 0; k < static_cast<long>(v); ++k) {
                        double id;
                        if (!(ls >> id)) throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": the list '" + pr.name + "' is short (" + where + ")");
                        if (static_cast<int>(q) == iface) ids.push_back(static_cast<long>(id));
                    }
                }
            } else {
                for (size_t q = 0; q < el.props.size(); ++q) {
                    const Property& pr = el.props[q];
                    if (!pr.list) { scalars[q] = read_binary(pr.type, where); continue; }
                    const long n = static_cast<long>(read_binary(pr.count_type, where));
                    for (long k = 0; k < n; ++k) {
                        const double id = read_binary(pr.type, where);
                        if (static_cast<int>(q) == iface) ids.push_back(static_cast<long>(id));
                    }
                }
            }
            if (is_vertex) {
                verts.emplace_back(scalars[static_cast<size_t>(ix)] * scale, scalars[static_cast<size_t>(iy)] * scale,
                                   scalars[static_cast<size_t>(iz)] * scale);
            } else if (is_face) {
                const std::string at = format == 0 ? path + ":" + std::to_string(lineno) : path + ": face " + std::to_string(r);
                if (ids.size() < 3) throw std::invalid_argument(at + ": a face with fewer than 3 vertices");
                for (long id : ids)
                    if (id < 0 || id >= static_cast<long>(verts.size()))
                        throw std::invalid_argument(at + ": vertex id " + std::to_string(id) + " outside 0.." + std::to_string(static_cast<long>(verts.size()) - 1) +
                                                    (verts.empty() ? " (faces must follow the vertices)" : ""));
                fan(verts, ids, corners, group, 0);
            }
        }
    }
    if (!have_faces) throw std::invalid_argument(path + ": the PLY file has no face element");
    return make_surface_mesh(to_points(corners), group, names, path, weld);
}

// OFF (Geomview): "OFF", then "nv nf ne", nv lines "x y z", nf lines "n i0 ... i(n-1)"; '#' comments.
SurfaceMesh read_off(const std::string& path, const std::string& data, double scale, double weld) {
    std::istringstream in(data);
    std::string line;
    int lineno = 0;
    // The next line with content (comments stripped), as a stream.
    auto next = [&](std::istringstream& ls, const char* what) {
        while (std::getline(in, line)) {
            ++lineno;
            const size_t hash = line.find('#');
            if (hash != std::string::npos) line.erase(hash);
            if (trim(line).empty()) continue;
            ls.clear();
            ls.str(line);
            return;
        }
        throw std::invalid_argument(path + ": the OFF file ends before " + what);
    };
    auto fail = [&](const std::string& msg) { throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": " + msg); };
    std::istringstream ls;
    next(ls, "its header");
    std::string word;
    ls >> word;
    if (word.size() < 3 || word.compare(word.size() - 3, 3, "OFF") != 0) fail("an OFF file must begin with 'OFF'");
    if (word.find("4") != std::string::npos || word.find("n") == 0) fail("only 3-D OFF files are read ('" + word + "')");
    long nv = -1, nf = -1, ne = 0;
    if (!(ls >> nv)) {
        next(ls, "the counts");
        if (!(ls >> nv)) fail("expected 'nv nf ne'");
    }
    if (!(ls >> nf) || nv < 0 || nf < 0) fail("expected 'nv nf ne'");
    (void)ne;
    std::vector<Eigen::Vector3d> verts, corners;
    std::vector<int> group;
    for (long v = 0; v < nv; ++v) {
        next(ls, "its vertices");
        Eigen::Vector3d p;
        if (!(ls >> p[0] >> p[1] >> p[2])) fail("expected 'x y z' for vertex " + std::to_string(v));
        verts.push_back(p * scale);
    }
    std::vector<long> ids;
    for (long f = 0; f < nf; ++f) {
        next(ls, "its faces");
        long n = 0;
        if (!(ls >> n) || n < 3) fail("face " + std::to_string(f) + ": expected a vertex count >= 3");
        ids.assign(static_cast<size_t>(n), 0);
        for (long k = 0; k < n; ++k) {
            if (!(ls >> ids[static_cast<size_t>(k)])) fail("face " + std::to_string(f) + ": expected " + std::to_string(n) + " vertex ids");
            if (ids[static_cast<size_t>(k)] < 0 || ids[static_cast<size_t>(k)] >= nv)
                fail("face " + std::to_string(f) + ": vertex id " + std::to_string(ids[static_cast<size_t>(k)]) + " outside 0.." + std::to_string(nv - 1));
        }
        fan(verts, ids, corners, group, 0);
    }
    return make_surface_mesh(to_points(corners), group, {"surface"}, path, weld);
}

}  // namespace

SurfaceMesh make_surface_mesh(const Points& corners, const std::vector<int>& group, std::vector<std::string> group_names,
                              std::string source, double weld_tolerance) {
    const Eigen::Index nt = corners.rows() / 3;
    if (corners.rows() % 3 != 0 || static_cast<Eigen::Index>(group.size()) != nt)
        throw std::invalid_argument(source + ": expected 3 corners and one group per triangle");
    if (!(weld_tolerance >= 0.0) || !std::isfinite(weld_tolerance)) {
        std::ostringstream s;
        s << source << ": weld_tolerance = " << weld_tolerance << " must be finite and >= 0";
        throw std::invalid_argument(s.str());
    }
    for (Eigen::Index r = 0; r < corners.rows(); ++r)
        if (!corners.row(r).allFinite())
            throw std::invalid_argument(source + ": triangle " + std::to_string(r / 3) + " has a non-finite corner " +
                                        format_point(corners.row(r).transpose()));
    double diag = 0.0;
    if (corners.rows() > 0) diag = (corners.colwise().maxCoeff() - corners.colwise().minCoeff()).norm();
    const double tol = weld_tolerance * diag;
    SurfaceMesh m;
    m.weld_distance = tol;
    // A spatial hash of cells of size >= tol (and >= diag / 2^20, so that a cell index fits in
    // 21 bits per axis): a point joins the first earlier vertex within tol, searched in its own
    // cell first (where the exact repeats STL writes for every triangle are) and then in the 26
    // around it, so the result depends only on the corners' order. tol = 0: bit-equal only.
    const Eigen::Vector3d cmin = corners.rows() > 0 ? Eigen::Vector3d(corners.colwise().minCoeff().transpose()) : Eigen::Vector3d::Zero();
    const double cell = std::max(tol, diag * std::ldexp(1.0, -20));
    auto cell_of = [&](const Eigen::Vector3d& p, int axis) {
        return cell > 0.0 ? static_cast<std::int64_t>(std::floor((p[axis] - cmin[axis]) / cell)) : 0;
    };
    auto pack = [](std::int64_t i, std::int64_t j, std::int64_t k) {
        return static_cast<std::uint64_t>(i + 1) << 42 | static_cast<std::uint64_t>(j + 1) << 21 | static_cast<std::uint64_t>(k + 1);
    };
    std::unordered_map<std::uint64_t, int> cells;  // cell -> last vertex in it (chained by next)
    std::unordered_map<Key, int, KeyHash> exact;   // tol = 0 (or a zero-size box): bit-equal points
    cells.reserve(static_cast<size_t>(corners.rows() / 2 + 1));
    std::vector<int> next;
    std::vector<Eigen::Vector3d> verts;
    std::vector<int> corner_vertex(static_cast<size_t>(corners.rows()));
    for (Eigen::Index r = 0; r < corners.rows(); ++r) {
        const Eigen::Vector3d p = corners.row(r).transpose();
        int found = -1;
        if (!(cell > 0.0) || tol == 0.0) {
            const auto [it, inserted] = exact.emplace(Key{bits(p[0]), bits(p[1]), bits(p[2])}, static_cast<int>(verts.size()));
            if (!inserted) found = it->second;
        } else {
            const std::int64_t ci = cell_of(p, 0), cj = cell_of(p, 1), ck = cell_of(p, 2);
            auto scan = [&](std::int64_t i, std::int64_t j, std::int64_t k) {
                const auto c = cells.find(pack(i, j, k));
                if (c == cells.end()) return;
                int best = -1;
                for (int v = c->second; v >= 0; v = next[static_cast<size_t>(v)])
                    if ((verts[static_cast<size_t>(v)] - p).norm() <= tol) best = v;  // the chain runs newest first
                if (best >= 0 && (found < 0 || best < found)) found = best;
            };
            scan(ci, cj, ck);
            if (found < 0 || (verts[static_cast<size_t>(found)] - p).squaredNorm() > 0.0) {
                for (int di = -1; di <= 1; ++di)
                    for (int dj = -1; dj <= 1; ++dj)
                        for (int dk = -1; dk <= 1; ++dk)
                            if (di || dj || dk) scan(ci + di, cj + dj, ck + dk);
            }
            if (found >= 0 && (verts[static_cast<size_t>(found)] - p).squaredNorm() > 0.0) ++m.n_welded;
        }
        if (found < 0) {
            found = static_cast<int>(verts.size());
            verts.push_back(p);
            next.push_back(-1);
            if (cell > 0.0 && tol > 0.0) {
                const auto [c, fresh] = cells.emplace(pack(cell_of(p, 0), cell_of(p, 1), cell_of(p, 2)), found);
                if (!fresh) {
                    next[static_cast<size_t>(found)] = c->second;
                    c->second = found;
                }
            }
        }
        corner_vertex[static_cast<size_t>(r)] = found;
    }
    std::vector<Eigen::Vector3i> tris;
    std::vector<int> tri_group, tri_source;
    // Repeats: the sorted vertex triple -> the kept triangle (or -1 once a pair cancelled).
    std::unordered_map<Key, int, KeyHash> seen;
    std::vector<char> alive;
    for (Eigen::Index t = 0; t < nt; ++t) {
        const Eigen::Vector3i tri(corner_vertex[static_cast<size_t>(3 * t)], corner_vertex[static_cast<size_t>(3 * t + 1)],
                                  corner_vertex[static_cast<size_t>(3 * t + 2)]);
        const int g = group[static_cast<size_t>(t)];
        if (g < 0 || g >= static_cast<int>(group_names.size()))
            throw std::invalid_argument(source + ": triangle " + std::to_string(t) + " has group " + std::to_string(g) + " outside the names");
        const Eigen::Vector3d a = verts[static_cast<size_t>(tri[0])], b = verts[static_cast<size_t>(tri[1])],
                              c = verts[static_cast<size_t>(tri[2])];
        // Zero-area triangles carry no surface and no orientation.
        if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || (b - a).cross(c - a).norm() == 0.0) {
            ++m.n_zero_area_dropped;
            continue;
        }
        std::array<int, 3> sorted{tri[0], tri[1], tri[2]};
        std::sort(sorted.begin(), sorted.end());
        const Key key{static_cast<std::uint64_t>(sorted[0]), static_cast<std::uint64_t>(sorted[1]), static_cast<std::uint64_t>(sorted[2])};
        const auto [it, fresh] = seen.emplace(key, static_cast<int>(tris.size()));
        if (!fresh) {
            const int k = it->second;
            if (k >= 0 && alive[static_cast<size_t>(k)]) {
                // Same sense: a cyclic rotation of the kept triangle's vertices.
                const Eigen::Vector3i& o = tris[static_cast<size_t>(k)];
                const int s0 = o[0] == tri[0] ? 0 : o[1] == tri[0] ? 1 : 2;
                const bool same = o[(s0 + 1) % 3] == tri[1];
                if (same) {
                    ++m.n_duplicate_dropped;
                } else {
                    alive[static_cast<size_t>(k)] = 0;
                    m.n_duplicate_dropped += 2;
                    it->second = -1;
                    for (int q = 0; q < 3; ++q) m.cancelled_corners.push_back(verts[static_cast<size_t>(o[q])]);
                    m.cancelled_faces.push_back({tri_source[static_cast<size_t>(k)], static_cast<int>(t)});
                }
            } else {
                ++m.n_duplicate_dropped;
            }
            continue;
        }
        tris.push_back(tri);
        alive.push_back(1);
        tri_group.push_back(g);
        tri_source.push_back(static_cast<int>(t));
    }
    {
        size_t w = 0;
        for (size_t k = 0; k < tris.size(); ++k) {
            if (!alive[k]) continue;
            tris[w] = tris[k];
            tri_group[w] = tri_group[k];
            tri_source[w] = tri_source[k];
            ++w;
        }
        tris.resize(w);
        tri_group.resize(w);
        tri_source.resize(w);
    }
    if (tris.empty()) throw std::invalid_argument(source + ": the surface has no triangles of non-zero area (" + std::to_string(nt) + " read)");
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
    // Keep only the vertices that are used, in their order.
    std::vector<int> vmap(verts.size(), -1);
    int nv = 0;
    for (auto& tri : tris)
        for (int k = 0; k < 3; ++k) {
            int& id = vmap[static_cast<size_t>(tri[k])];
            if (id < 0) id = -2;
        }
    for (size_t v = 0; v < verts.size(); ++v)
        if (vmap[v] == -2) vmap[v] = nv++;
    for (auto& tri : tris)
        for (int k = 0; k < 3; ++k) tri[k] = vmap[static_cast<size_t>(tri[k])];
    {
        size_t w = 0;
        for (size_t v = 0; v < verts.size(); ++v)
            if (vmap[v] >= 0) verts[w++] = verts[v];
        verts.resize(w);
    }
    m.vertices.resize(static_cast<Eigen::Index>(verts.size()), 3);
    for (size_t k = 0; k < verts.size(); ++k) m.vertices.row(static_cast<Eigen::Index>(k)) = verts[k].transpose();
    m.triangles.resize(static_cast<Eigen::Index>(tris.size()), 3);
    for (size_t k = 0; k < tris.size(); ++k) m.triangles.row(static_cast<Eigen::Index>(k)) = tris[k].transpose();
    m.group = std::move(tri_group);
    m.source_face = std::move(tri_source);
    m.group_names = std::move(used);
    m.source = std::move(source);
    return m;
}

SurfaceMesh read_surface(const std::string& path, double scale, double weld_tolerance) {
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
    if (ext == "stl") return read_stl(path, data, scale, weld_tolerance);
    if (ext == "obj") return read_obj(path, data, scale, weld_tolerance);
    if (ext == "ply") return read_ply(path, data, scale, weld_tolerance);
    if (ext == "off") return read_off(path, data, scale, weld_tolerance);
    throw std::invalid_argument(path + ": unknown surface format '." + ext + "'; expected .stl, .obj, .ply or .off");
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
