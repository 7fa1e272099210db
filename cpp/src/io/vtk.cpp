#include "sphheat/io/vtk.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "sphheat/io/atomic.hpp"

namespace sphheat {

namespace {

// Text for an XML attribute value.
std::string xml_escape(const std::string& text) {
    std::string out;
    for (char ch : text) {
        switch (ch) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += ch;
        }
    }
    return out;
}

// Appends the base64 of n bytes to `out`, written through a pointer into storage sized once (a
// character at a time through += was most of an output's cost: 8 MB a field file at dx = 0.05).
void base64_append(const unsigned char* data, size_t n, std::string& out) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const size_t at = out.size();
    out.resize(at + 4 * ((n + 2) / 3));
    char* o = &out[at];
    size_t i = 0;
    for (; i + 3 <= n; i += 3, o += 4) {
        const unsigned v = (unsigned(data[i]) << 16) | (unsigned(data[i + 1]) << 8) | unsigned(data[i + 2]);
        o[0] = table[(v >> 18) & 63];
        o[1] = table[(v >> 12) & 63];
        o[2] = table[(v >> 6) & 63];
        o[3] = table[v & 63];
    }
    if (i < n) {
        const unsigned v = (unsigned(data[i]) << 16) | (i + 1 < n ? unsigned(data[i + 1]) << 8 : 0u);
        o[0] = table[(v >> 18) & 63];
        o[1] = table[(v >> 12) & 63];
        o[2] = i + 1 < n ? table[(v >> 6) & 63] : '=';
        o[3] = '=';
    }
}

// VTK's inline binary: base64 of a UInt32 byte count followed by the raw little-endian data.
template <class T>
void encode_append(const T* v, size_t count, std::string& out) {
    const std::uint32_t bytes = static_cast<std::uint32_t>(count * sizeof(T));
    std::vector<unsigned char> buf(sizeof(bytes) + bytes);
    std::memcpy(buf.data(), &bytes, sizeof(bytes));
    if (bytes) std::memcpy(buf.data() + sizeof(bytes), v, bytes);
    base64_append(buf.data(), buf.size(), out);
}

template <class T>
void array(std::string& s, const char* type, const std::string& name, int comps, const T* v, size_t count) {
    s += "        <DataArray type=\"";
    s += type;
    s += "\" Name=\"" + name + "\"";
    if (comps > 1) s += " NumberOfComponents=\"" + std::to_string(comps) + "\"";
    s += " format=\"binary\">\n          ";
    encode_append(v, count, s);
    s += "\n        </DataArray>\n";
}


std::vector<unsigned char> unbase64(const std::string& text) {
    std::vector<unsigned char> out;
    unsigned v = 0;
    int bits = 0;
    for (char ch : text) {
        int d;
        if (ch >= 'A' && ch <= 'Z') d = ch - 'A';
        else if (ch >= 'a' && ch <= 'z') d = ch - 'a' + 26;
        else if (ch >= '0' && ch <= '9') d = ch - '0' + 52;
        else if (ch == '+') d = 62;
        else if (ch == '/') d = 63;
        else continue;  // whitespace and '=' padding
        v = (v << 6) | static_cast<unsigned>(d);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<unsigned char>((v >> bits) & 0xFF));
        }
    }
    return out;
}

std::string attribute(const std::string& tag, const std::string& name) {
    for (size_t at = tag.find(name + "=\""); at != std::string::npos; at = tag.find(name + "=\"", at + 1)) {
        if (at > 0 && !std::isspace(static_cast<unsigned char>(tag[at - 1]))) continue;  // e.g. "xName=" for "Name"
        const size_t start = at + name.size() + 2;
        return tag.substr(start, tag.find('"', start) - start);
    }
    return std::string();
}

// The <DataArray ...>body</DataArray> elements of `xml`, as (attributes, body) pairs. Plain
// searches: std::regex recurses per character and overflows the stack on megabyte arrays.
std::vector<std::pair<std::string, std::string>> data_arrays(const std::string& xml) {
    std::vector<std::pair<std::string, std::string>> out;
    for (size_t at = xml.find("<DataArray"); at != std::string::npos; at = xml.find("<DataArray", at + 1)) {
        const size_t close = xml.find('>', at);
        if (close == std::string::npos) break;
        if (xml[close - 1] == '/') {  // <DataArray .../>: appended, no body
            out.emplace_back(xml.substr(at, close - 1 - at), std::string());
            at = close;
            continue;
        }
        const size_t end = xml.find("</DataArray>", close);
        if (end == std::string::npos) break;
        out.emplace_back(xml.substr(at, close - at), xml.substr(close + 1, end - close - 1));
        at = end;
    }
    return out;
}

template <class T>
void append_values(const unsigned char* p, size_t count, std::vector<double>& out) {
    for (size_t k = 0; k < count; ++k) {
        T v;
        std::memcpy(&v, p + k * sizeof(T), sizeof(T));
        out.push_back(static_cast<double>(v));
    }
}

// The raw <AppendedData> block of a document: where its data start (after the '_'), or npos.
struct Appended {
    const std::string* doc = nullptr;
    size_t base = std::string::npos;
};

// Values of one <DataArray ...>body</DataArray>, as doubles.
std::vector<double> decode_array(const std::string& path, const std::string& tag, const std::string& body, bool header64,
                                 const Appended& appended = Appended()) {
    const std::string type = attribute(tag, "type"), format = attribute(tag, "format");
    std::vector<double> out;
    if (format == "ascii") {
        std::istringstream in(body);
        double v;
        while (in >> v) out.push_back(v);
        return out;
    }
    const size_t head = header64 ? 8 : 4;
    std::vector<unsigned char> raw;
    const unsigned char* start = nullptr;
    size_t available = 0;
    if (format == "appended") {
        if (appended.base == std::string::npos)
            throw std::invalid_argument(path + ": DataArray '" + attribute(tag, "Name") +
                                        "' is appended, but the file has no <AppendedData encoding=\"raw\"> block");
        const std::string off = attribute(tag, "offset");
        size_t used = 0;
        unsigned long long offset = 0;
        try {
            offset = std::stoull(off, &used);
        } catch (...) {
            used = 0;
        }
        if (off.empty() || used != off.size() || appended.base + offset > appended.doc->size())
            throw std::invalid_argument(path + ": DataArray '" + attribute(tag, "Name") + "' has offset '" + off +
                                        "', not within the appended data");
        start = reinterpret_cast<const unsigned char*>(appended.doc->data()) + appended.base + offset;
        available = appended.doc->size() - appended.base - offset;
    } else if (format == "binary") {
        raw = unbase64(body);
        start = raw.data();
        available = raw.size();
    } else {
        throw std::invalid_argument(path + ": DataArray format '" + format + "' is not supported (use ascii, binary or appended)");
    }
    if (available < head) throw std::invalid_argument(path + ": truncated " + format + " DataArray");
    std::uint64_t bytes = 0;
    std::memcpy(&bytes, start, head);
    if (available - head < bytes) throw std::invalid_argument(path + ": truncated " + format + " DataArray");
    const unsigned char* p = start + head;
    if (type == "Float64") append_values<double>(p, bytes / 8, out);
    else if (type == "Float32") append_values<float>(p, bytes / 4, out);
    else if (type == "Int64") append_values<std::int64_t>(p, bytes / 8, out);
    else if (type == "Int32") append_values<std::int32_t>(p, bytes / 4, out);
    else if (type == "UInt8") append_values<std::uint8_t>(p, bytes, out);
    else throw std::invalid_argument(path + ": DataArray type '" + type + "' is not supported");
    return out;
}

}  // namespace

const Points* VtuPoints::vector(const std::string& name) const {
    for (const auto& [n, v] : vectors)
        if (n == name) return &v;
    return nullptr;
}

const Eigen::VectorXd* VtuPoints::scalar(const std::string& name) const {
    for (const auto& [n, v] : scalars)
        if (n == name) return &v;
    return nullptr;
}

const std::vector<std::string>* VtuPoints::field_value(const std::string& name) const {
    for (const auto& [n, v] : field_values)
        if (n == name) return &v;
    return nullptr;
}

VtuPoints read_vtu_points(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::invalid_argument(path + ": cannot read the particle file");
    std::ostringstream ss;
    ss << in.rdbuf();
    const std::string doc = ss.str();
    const size_t file_tag = doc.find("<VTKFile");
    if (file_tag == std::string::npos) throw std::invalid_argument(path + ": not a VTK XML file");
    const std::string vtkfile = doc.substr(file_tag, doc.find('>', file_tag) - file_tag);
    if (!attribute(vtkfile, "compressor").empty()) throw std::invalid_argument(path + ": compressed .vtu files are not supported");
    const bool header64 = attribute(vtkfile, "header_type") == "UInt64";
    Appended appended;
    appended.doc = &doc;
    if (const size_t ad = doc.find("<AppendedData"); ad != std::string::npos) {
        const size_t close = doc.find('>', ad);
        const std::string encoding = attribute(doc.substr(ad, close - ad), "encoding");
        if (encoding != "raw")
            throw std::invalid_argument(path + ": <AppendedData encoding=\"" + encoding + "\"> is not supported (use raw)");
        const size_t underscore = close == std::string::npos ? close : doc.find('_', close);
        if (underscore == std::string::npos) throw std::invalid_argument(path + ": <AppendedData> without its leading '_'");
        appended.base = underscore + 1;
    }
    const size_t piece = doc.find("<Piece");
    if (piece == std::string::npos) throw std::invalid_argument(path + ": no <Piece>");
    const long n = std::stol("0" + attribute(doc.substr(piece, doc.find('>', piece) - piece), "NumberOfPoints"));
    VtuPoints out;
    auto section = [&](const std::string& name) {
        const size_t a = doc.find("<" + name + ">", piece), a2 = doc.find("<" + name + " ", piece);
        const size_t start = std::min(a, a2);
        if (start == std::string::npos) return std::string();
        const size_t end = doc.find("</" + name + ">", start);
        return end == std::string::npos ? std::string() : doc.substr(start, end - start);
    };
    const auto points = data_arrays(section("Points"));
    if (points.empty()) throw std::invalid_argument(path + ": no Points array");
    const std::vector<double> xyz = decode_array(path, points[0].first, points[0].second, header64, appended);
    if (static_cast<long>(xyz.size()) != 3 * n) {
        throw std::invalid_argument(path + ": Points has " + std::to_string(xyz.size()) + " values for " + std::to_string(n) + " points");
    }
    out.positions = Eigen::Map<const Points>(xyz.data(), n, 3);
    {
        // Field data (before the Piece): String arrays, as VTK writes them (ascii character codes,
        // each string ended by a 0).
        const size_t fd = doc.find("<FieldData");
        const size_t fd_end = fd == std::string::npos ? fd : doc.find("</FieldData>", fd);
        if (fd != std::string::npos && fd_end != std::string::npos && fd < piece) {
            for (const auto& [tag, body] : data_arrays(doc.substr(fd, fd_end - fd))) {
                if (attribute(tag, "type") != "String") {
                    if (attribute(tag, "format") != "ascii") continue;
                    std::vector<std::string> tokens;
                    std::istringstream in(body);
                    std::string token;
                    while (in >> token) tokens.push_back(token);
                    out.field_values.emplace_back(attribute(tag, "Name"), tokens);
                    continue;
                }
                std::vector<std::string> names(1);
                std::istringstream in(body);
                int ch;
                while (in >> ch) {
                    if (ch == 0) names.emplace_back();
                    else names.back() += static_cast<char>(ch);
                }
                if (names.back().empty()) names.pop_back();
                out.strings.emplace_back(attribute(tag, "Name"), names);
            }
        }
    }
    for (const auto& [tag, body] : data_arrays(section("PointData"))) {
        const std::string comps = attribute(tag, "NumberOfComponents");
        if (comps == "3") {
            const std::vector<double> v = decode_array(path, tag, body, header64, appended);
            if (static_cast<long>(v.size()) != 3 * n) {
                throw std::invalid_argument(path + ": point data '" + attribute(tag, "Name") + "' has " + std::to_string(v.size()) +
                                            " values for " + std::to_string(n) + " points of 3 components");
            }
            out.vectors.emplace_back(attribute(tag, "Name"), Eigen::Map<const Points>(v.data(), n, 3));
            continue;
        }
        if (!comps.empty() && comps != "1") continue;
        const std::vector<double> v = decode_array(path, tag, body, header64, appended);
        if (static_cast<long>(v.size()) != n) {
            throw std::invalid_argument(path + ": point data '" + attribute(tag, "Name") + "' has " + std::to_string(v.size()) +
                                        " values for " + std::to_string(n) + " points");
        }
        out.scalars.emplace_back(attribute(tag, "Name"), Eigen::Map<const Eigen::VectorXd>(v.data(), n));
    }
    return out;
}

namespace {

// One raw appended block: the UInt64 byte count, then the bytes.
void raw_block(std::string& raw, const void* data, size_t bytes) {
    const std::uint64_t count = bytes;
    const size_t at = raw.size();
    raw.resize(at + sizeof(count) + bytes);
    std::memcpy(&raw[at], &count, sizeof(count));
    if (bytes) std::memcpy(&raw[at + sizeof(count)], data, bytes);
}

// `count` doubles as a raw block of Float64, or of Float32 rounded to nearest.
const char* float_block(std::string& raw, const double* v, size_t count, bool single) {
    if (!single) {
        raw_block(raw, v, count * sizeof(double));
        return "Float64";
    }
    std::vector<float> f(count);
    for (size_t k = 0; k < count; ++k) f[k] = static_cast<float>(v[k]);
    raw_block(raw, f.data(), count * sizeof(float));
    return "Float32";
}

std::string appended_tag(const char* type, const std::string& name, int comps, size_t offset) {
    std::string s = "        <DataArray type=\"";
    s += type;
    s += "\" Name=\"" + name + "\"";
    if (comps > 1) s += " NumberOfComponents=\"" + std::to_string(comps) + "\"";
    s += " format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
    return s;
}

}  // namespace

VtuGeometry vtu_geometry(const Points& positions, VtuPrecision precision) {
    const auto n = static_cast<size_t>(positions.rows());
    VtuGeometry g;
    g.n_points = static_cast<long>(n);
    g.precision = precision;
    const bool single = precision == VtuPrecision::float32;
    const bool wide = n > static_cast<size_t>(std::numeric_limits<std::int32_t>::max());
    g.raw.reserve(3 * n * (single ? 4 : 8) + n * (wide ? 16 : 8) + n + 64);
    // Points is row-major: x0 y0 z0 x1 ..., the order VTK wants.
    std::string xml = "      <Points>\n";
    xml += appended_tag(float_block(g.raw, positions.data(), 3 * n, single), "Points", 3, 0);
    xml += "      </Points>\n      <Cells>\n";
    auto ints = [&](const char* name, size_t first) {
        const size_t at = g.raw.size();
        if (wide) {
            std::vector<std::int64_t> v(n);
            for (size_t i = 0; i < n; ++i) v[i] = static_cast<std::int64_t>(i + first);
            raw_block(g.raw, v.data(), n * sizeof(std::int64_t));
        } else {
            std::vector<std::int32_t> v(n);
            for (size_t i = 0; i < n; ++i) v[i] = static_cast<std::int32_t>(i + first);
            raw_block(g.raw, v.data(), n * sizeof(std::int32_t));
        }
        xml += appended_tag(wide ? "Int64" : "Int32", name, 1, at);
    };
    ints("connectivity", 0);
    ints("offsets", 1);
    {
        const size_t at = g.raw.size();
        const std::vector<std::uint8_t> types(n, 1);  // VTK_VERTEX
        raw_block(g.raw, types.data(), n);
        xml += appended_tag("UInt8", "types", 1, at);
    }
    xml += "      </Cells>\n";
    g.xml = std::move(xml);
    return g;
}

std::string vtu_document(const VtuGeometry& geometry, const VtuFields& fields, double time) {
    const size_t n = static_cast<size_t>(geometry.n_points);
    const bool single = geometry.precision == VtuPrecision::float32;
    std::ostringstream head;
    head.precision(17);
    head << "<?xml version=\"1.0\"?>\n"
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
            "  <UnstructuredGrid>\n"
            "    <FieldData>\n"
            "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">"
         << time << "</DataArray>\n";
    for (const auto& [name, type, value] : fields.field_values)
        head << "      <DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfTuples=\"1\" format=\"ascii\">" << value
             << "</DataArray>\n";
    head << "    </FieldData>\n"
         << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n      <PointData>\n";
    // The point data follow the geometry's blocks in the appended section.
    std::string raw;
    raw.reserve(fields.scalars.size() * (8 * n + 8) + fields.vectors.size() * (24 * n + 8) + fields.labels.size() * (n + 8));
    std::string xml = head.str();
    const size_t base = geometry.raw.size();
    for (const auto& [name, v] : fields.scalars) {
        if (static_cast<size_t>(v->size()) != n) throw std::invalid_argument("vtu_document: point data '" + name + "' has " + std::to_string(v->size()) + " values for " + std::to_string(n) + " points");
        const bool keep = std::find(fields.keep_double.begin(), fields.keep_double.end(), name) != fields.keep_double.end();
        const size_t at = base + raw.size();
        xml += appended_tag(float_block(raw, v->data(), n, single && !keep), name, 1, at);
    }
    for (const auto& [name, v] : fields.vectors) {
        if (static_cast<size_t>(v->rows()) != n) throw std::invalid_argument("vtu_document: point data '" + name + "' has " + std::to_string(v->rows()) + " rows for " + std::to_string(n) + " points");
        const size_t at = base + raw.size();
        xml += appended_tag(float_block(raw, v->data(), 3 * n, single), name, 3, at);
    }
    for (const auto& [name, v] : fields.labels) {
        const size_t at = base + raw.size();
        raw_block(raw, v.data(), v.size());
        xml += appended_tag("UInt8", name, 1, at);
    }
    xml += "      </PointData>\n";
    xml += geometry.xml;
    xml += "    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";
    static const std::string tail = "\n  </AppendedData>\n</VTKFile>\n";
    std::string doc;
    doc.reserve(xml.size() + geometry.raw.size() + raw.size() + tail.size());
    doc += xml;
    doc += geometry.raw;
    doc += raw;
    doc += tail;
    return doc;
}

std::string vtu_document(const Points& positions, const VtuFields& fields, double time) {
    return vtu_document(vtu_geometry(positions), fields, time);
}

std::string cloud_vtu_document(const ParticleSet& particles, const Eigen::VectorXd* areas) {
    const int n = particles.size();
    if (areas && areas->size() != static_cast<Eigen::Index>(particles.member_patch().size()))
        throw std::invalid_argument("cloud VTU: " + std::to_string(areas->size()) + " areas for " +
                                    std::to_string(particles.member_patch().size()) + " boundary memberships");
    int most = 0;
    for (int i = 0; i < n; ++i) most = std::max(most, particles.patch_count(i));
    std::ostringstream head;
    head << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <UnstructuredGrid>\n    <FieldData>\n";
    // The names as UInt8 character codes, each ended by a 0 (the bytes of VTK's String array,
    // whose type meshio refuses): bytes(field_data["patch_names"]).decode().split("\0")[:-1].
    // ParaView lists field arrays by name, so each patch also gets one Int32 array named
    // "patch_id:NAME" holding its id, the value of the patch_k point arrays.
    size_t chars = 0;
    for (const auto& name : particles.patch_names()) chars += name.size() + 1;
    head << "      <DataArray type=\"UInt8\" Name=\"patch_names\" NumberOfTuples=\"" << chars << "\" format=\"ascii\">";
    for (const auto& name : particles.patch_names()) {
        for (char ch : name) head << static_cast<int>(static_cast<unsigned char>(ch)) << " ";
        head << "0 ";
    }
    head << "</DataArray>\n";
    for (size_t p = 0; p < particles.patch_names().size(); ++p)
        head << "      <DataArray type=\"Int32\" Name=\"patch_id:" << xml_escape(particles.patch_names()[p])
             << "\" NumberOfTuples=\"1\" format=\"ascii\">" << p << "</DataArray>\n";
    head << "    </FieldData>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n      <PointData>\n";
    std::string s = head.str();
    array(s, "Float64", "volume", 1, particles.volumes().data(), static_cast<size_t>(n));
    // The cloud holds one body: ParticleSet carries no body ids yet.
    const std::vector<std::int32_t> body(static_cast<size_t>(n), 0);
    array(s, "Int32", "body", 1, body.data(), body.size());
    for (int k = 0; k < most; ++k) {
        std::vector<std::int32_t> patch(static_cast<size_t>(n), -1);
        Points normal = Points::Zero(n, 3);
        std::vector<double> area(static_cast<size_t>(n), 0.0);
        for (int i = 0; i < n; ++i) {
            if (k >= particles.patch_count(i)) continue;
            const int m = particles.patch_begin(i) + k;
            patch[static_cast<size_t>(i)] = particles.member_patch()[static_cast<size_t>(m)];
            normal.row(i) = particles.member_normal().row(m);
            if (areas) area[static_cast<size_t>(i)] = (*areas)[m];
        }
        array(s, "Int32", "patch_" + std::to_string(k), 1, patch.data(), patch.size());
        array(s, "Float64", "normal_" + std::to_string(k), 3, normal.data(), static_cast<size_t>(3 * n));
        if (areas) array(s, "Float64", "area_" + std::to_string(k), 1, area.data(), area.size());
    }
    s += "      </PointData>\n      <Points>\n";
    array(s, "Float64", "Points", 3, particles.positions().data(), static_cast<size_t>(3 * n));
    s += "      </Points>\n      <Cells>\n";
    std::vector<std::int64_t> conn(static_cast<size_t>(n)), offs(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
        conn[static_cast<size_t>(i)] = i;
        offs[static_cast<size_t>(i)] = i + 1;
    }
    const std::vector<std::uint8_t> types(static_cast<size_t>(n), 1);
    array(s, "Int64", "connectivity", 1, conn.data(), conn.size());
    array(s, "Int64", "offsets", 1, offs.data(), offs.size());
    array(s, "UInt8", "types", 1, types.data(), types.size());
    s += "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    return s;
}

void write_cloud_vtu(const std::string& path, const ParticleSet& particles, const Eigen::VectorXd* areas) {
    write_file_atomically(path, cloud_vtu_document(particles, areas));
}

bool vtu_has_memberships(const VtuPoints& vtu) { return vtu.scalar("patch_0") != nullptr; }

ParticleSet read_cloud_vtu(const std::string& path) {
    const VtuPoints vtu = read_vtu_points(path);
    const Eigen::VectorXd* vol = vtu.scalar("volume");
    if (!vol) throw std::invalid_argument(path + ": no point data 'volume' (one value per particle, length^3)");
    std::vector<std::string> names;
    for (const auto& [name, list] : vtu.strings)
        if (name == "patch_names") names = list;
    // Field data 'patch_names' as character codes (UInt8, each name ended by a 0), as written now.
    for (const auto& [name, tokens] : vtu.field_values) {
        if (name != "patch_names") continue;
        names.assign(1, std::string());
        for (const auto& t : tokens) {
            char* end = nullptr;
            const long ch = std::strtol(t.c_str(), &end, 10);
            if (end == t.c_str() || *end != '\0' || ch < 0 || ch > 255)
                throw std::invalid_argument(path + ": field data 'patch_names' has " + t + ", not a character code (0 ends a name)");
            if (ch == 0) names.emplace_back();
            else names.back() += static_cast<char>(ch);
        }
        if (names.back().empty()) names.pop_back();
    }
    std::vector<int> mp, mpatch;
    std::vector<Eigen::Vector3d> nrm;
    for (int k = 0;; ++k) {
        const Eigen::VectorXd* patch = vtu.scalar("patch_" + std::to_string(k));
        if (!patch) break;
        const Points* normal = vtu.vector("normal_" + std::to_string(k));
        if (!normal) throw std::invalid_argument(path + ": point data 'patch_" + std::to_string(k) + "' has no 'normal_" + std::to_string(k) + "'");
        for (Eigen::Index i = 0; i < patch->size(); ++i) {
            const double id = (*patch)[i];
            if (id < 0) continue;
            if (id != std::floor(id) || id >= static_cast<double>(names.size())) {
                throw std::invalid_argument(path + ": particle " + std::to_string(i) + " has patch_" + std::to_string(k) + " = " +
                                            std::to_string(id) + ", not an index into the " + std::to_string(names.size()) +
                                            " names of field data 'patch_names'");
            }
            mp.push_back(static_cast<int>(i));
            mpatch.push_back(static_cast<int>(id));
            nrm.push_back(normal->row(i).transpose());
        }
    }
    Points normals(static_cast<Eigen::Index>(nrm.size()), 3);
    for (size_t k = 0; k < nrm.size(); ++k) normals.row(static_cast<Eigen::Index>(k)) = nrm[k].transpose();
    try {
        return ParticleSet(vtu.positions, *vol, names, mp, mpatch, normals);
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(path + ": " + e.what());
    }
}

std::string pvd_document(const std::vector<std::pair<double, std::string>>& steps) {
    std::ostringstream s;
    s.precision(17);
    s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (const auto& [t, file] : steps) s << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\"" << file << "\"/>\n";
    s << "  </Collection>\n</VTKFile>\n";
    return s.str();
}

}  // namespace sphheat
