#include "sphheat/io_vtk.hpp"

#include <cstdint>
#include <cstring>
#include <sstream>

namespace sphheat {

namespace {

std::string base64(const unsigned char* data, size_t n) {
    static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve(4 * ((n + 2) / 3));
    for (size_t i = 0; i < n; i += 3) {
        const unsigned v = (unsigned(data[i]) << 16) | (i + 1 < n ? unsigned(data[i + 1]) << 8 : 0u) | (i + 2 < n ? unsigned(data[i + 2]) : 0u);
        out += table[(v >> 18) & 63];
        out += table[(v >> 12) & 63];
        out += i + 1 < n ? table[(v >> 6) & 63] : '=';
        out += i + 2 < n ? table[v & 63] : '=';
    }
    return out;
}

// VTK's inline binary: base64 of a UInt32 byte count followed by the raw little-endian data.
template <class T>
std::string encode(const std::vector<T>& v) {
    const std::uint32_t bytes = static_cast<std::uint32_t>(v.size() * sizeof(T));
    std::vector<unsigned char> buf(sizeof(bytes) + bytes);
    std::memcpy(buf.data(), &bytes, sizeof(bytes));
    if (bytes) std::memcpy(buf.data() + sizeof(bytes), v.data(), bytes);
    return base64(buf.data(), buf.size());
}

template <class T>
void array(std::ostringstream& s, const char* type, const std::string& name, int comps, const std::vector<T>& v) {
    s << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\"";
    if (comps > 1) s << " NumberOfComponents=\"" << comps << "\"";
    s << " format=\"binary\">\n          " << encode(v) << "\n        </DataArray>\n";
}

std::vector<double> flat(const Points& p) { return std::vector<double>(p.data(), p.data() + p.size()); }

}  // namespace

std::string vtu_document(const Points& positions, const VtuFields& fields, double time) {
    const auto n = static_cast<size_t>(positions.rows());
    std::ostringstream s;
    s.precision(17);
    s << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <UnstructuredGrid>\n"
         "    <FieldData>\n"
         "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">"
      << time << "</DataArray>\n    </FieldData>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n      <PointData>\n";
    for (const auto& [name, v] : fields.scalars) array(s, "Float64", name, 1, std::vector<double>(v->data(), v->data() + v->size()));
    for (const auto& [name, v] : fields.vectors) array(s, "Float64", name, 3, flat(*v));
    for (const auto& [name, v] : fields.labels) array(s, "UInt8", name, 1, v);
    s << "      </PointData>\n      <Points>\n";
    array(s, "Float64", "Points", 3, flat(positions));
    s << "      </Points>\n      <Cells>\n";
    std::vector<std::int64_t> conn(n), offs(n);
    for (size_t i = 0; i < n; ++i) {
        conn[i] = static_cast<std::int64_t>(i);
        offs[i] = static_cast<std::int64_t>(i + 1);
    }
    array(s, "Int64", "connectivity", 1, conn);
    array(s, "Int64", "offsets", 1, offs);
    array(s, "UInt8", "types", 1, std::vector<std::uint8_t>(n, 1));  // VTK_VERTEX
    s << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
    return s.str();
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
