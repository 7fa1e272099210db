#include "sphheat/io/vtk.hpp"

#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sphheat {

namespace {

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
        const size_t end = xml.find("</DataArray>", close);
        if (close == std::string::npos || end == std::string::npos) break;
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

// Values of one <DataArray ...>body</DataArray>, as doubles.
std::vector<double> decode_array(const std::string& path, const std::string& tag, const std::string& body, bool header64) {
    const std::string type = attribute(tag, "type"), format = attribute(tag, "format");
    std::vector<double> out;
    if (format == "ascii") {
        std::istringstream in(body);
        double v;
        while (in >> v) out.push_back(v);
        return out;
    }
    if (format != "binary") throw std::invalid_argument(path + ": DataArray format '" + format + "' is not supported (use ascii or binary)");
    const std::vector<unsigned char> raw = unbase64(body);
    const size_t head = header64 ? 8 : 4;
    if (raw.size() < head) throw std::invalid_argument(path + ": truncated binary DataArray");
    std::uint64_t bytes = 0;
    std::memcpy(&bytes, raw.data(), head);
    if (raw.size() < head + bytes) throw std::invalid_argument(path + ": truncated binary DataArray");
    const unsigned char* p = raw.data() + head;
    if (type == "Float64") append_values<double>(p, bytes / 8, out);
    else if (type == "Float32") append_values<float>(p, bytes / 4, out);
    else if (type == "Int64") append_values<std::int64_t>(p, bytes / 8, out);
    else if (type == "Int32") append_values<std::int32_t>(p, bytes / 4, out);
    else if (type == "UInt8") append_values<std::uint8_t>(p, bytes, out);
    else throw std::invalid_argument(path + ": DataArray type '" + type + "' is not supported");
    return out;
}

}  // namespace

const Eigen::VectorXd* VtuPoints::scalar(const std::string& name) const {
    for (const auto& [n, v] : scalars)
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
    const std::vector<double> xyz = decode_array(path, points[0].first, points[0].second, header64);
    if (static_cast<long>(xyz.size()) != 3 * n) {
        throw std::invalid_argument(path + ": Points has " + std::to_string(xyz.size()) + " values for " + std::to_string(n) + " points");
    }
    out.positions = Eigen::Map<const Points>(xyz.data(), n, 3);
    for (const auto& [tag, body] : data_arrays(section("PointData"))) {
        const std::string comps = attribute(tag, "NumberOfComponents");
        if (!comps.empty() && comps != "1") continue;
        const std::vector<double> v = decode_array(path, tag, body, header64);
        if (static_cast<long>(v.size()) != n) {
            throw std::invalid_argument(path + ": point data '" + attribute(tag, "Name") + "' has " + std::to_string(v.size()) +
                                        " values for " + std::to_string(n) + " points");
        }
        out.scalars.emplace_back(attribute(tag, "Name"), Eigen::Map<const Eigen::VectorXd>(v.data(), n));
    }
    return out;
}

std::string vtu_geometry(const Points& positions) {
    const auto n = static_cast<size_t>(positions.rows());
    std::string s;
    s.reserve(4 * (24 * n + 17 * n) / 3 + 1024);
    s += "      <Points>\n";
    array(s, "Float64", "Points", 3, positions.data(), 3 * n);
    s += "      </Points>\n      <Cells>\n";
    std::vector<std::int64_t> conn(n), offs(n);
    for (size_t i = 0; i < n; ++i) {
        conn[i] = static_cast<std::int64_t>(i);
        offs[i] = static_cast<std::int64_t>(i + 1);
    }
    array(s, "Int64", "connectivity", 1, conn.data(), n);
    array(s, "Int64", "offsets", 1, offs.data(), n);
    const std::vector<std::uint8_t> types(n, 1);  // VTK_VERTEX
    array(s, "UInt8", "types", 1, types.data(), n);
    s += "      </Cells>\n";
    return s;
}

std::string vtu_document(const std::string& geometry, long n_points, const VtuFields& fields, double time) {
    const size_t n = static_cast<size_t>(n_points);
    std::ostringstream head;
    head.precision(17);
    head << "<?xml version=\"1.0\"?>\n"
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
            "  <UnstructuredGrid>\n"
            "    <FieldData>\n"
            "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">"
         << time << "</DataArray>\n    </FieldData>\n"
         << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n      <PointData>\n";
    const size_t bytes = fields.scalars.size() * (8 * n + 200) + fields.vectors.size() * (24 * n + 200) +
                         fields.labels.size() * (n + 200);
    std::string s = head.str();
    s.reserve(s.size() + 4 * bytes / 3 + geometry.size() + 256);
    for (const auto& [name, v] : fields.scalars) array(s, "Float64", name, 1, v->data(), static_cast<size_t>(v->size()));
    for (const auto& [name, v] : fields.vectors) array(s, "Float64", name, 3, v->data(), static_cast<size_t>(v->size()));
    for (const auto& [name, v] : fields.labels) array(s, "UInt8", name, 1, v.data(), v.size());
    s += "      </PointData>\n";
    s += geometry;
    s += "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    return s;
}

std::string vtu_document(const Points& positions, const VtuFields& fields, double time) {
    return vtu_document(vtu_geometry(positions), static_cast<long>(positions.rows()), fields, time);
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
