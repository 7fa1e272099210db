#include "sphheat/io/restart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "sphheat/io/vtk.hpp"

namespace sphheat {

std::uint64_t case_hash(const std::string& text) {
    std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64-bit offset basis and prime
    for (unsigned char ch : text) {
        h ^= ch;
        h *= 1099511628211ull;
    }
    return h;
}

std::string case_hash_hex(std::uint64_t hash) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
    return buf;
}

std::vector<std::pair<std::string, long>> field_files_latest_first(const std::string& dir) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw std::invalid_argument("--resume " + dir + ": no such folder (give the output folder of the run to continue)");
    static const std::regex name_re("fields_([0-9]+)\\.vtu");
    std::vector<std::pair<std::string, long>> out;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        std::smatch m;
        if (e.is_regular_file() && std::regex_match(name, m, name_re)) out.emplace_back(e.path().string(), std::stol(m[1].str()));
    }
    if (out.empty())
        throw std::invalid_argument("--resume " + dir + ": no field output (fields_NNNNNN.vtu) to continue from; "
                                    "the run needs output.fields = true and one field output written");
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    return out;
}

RestartPoint read_restart_point(const std::string& path, long n_particles) {
    const VtuPoints v = read_vtu_points(path);
    RestartPoint r;
    r.file = path;
    const auto* step = v.field_value(kRestartStep);
    const auto* time = v.field_value(kRestartTime);
    const auto* hash = v.field_value(kRestartCaseHash);
    if (!step || !time || !hash || step->size() != 1 || time->size() != 1 || hash->size() != 1)
        throw std::invalid_argument(path + ": no restart state (field data " + kRestartStep + ", " + kRestartTime + ", " +
                                    kRestartCaseHash + "); it was not written by an sphheat run that supports --resume");
    try {
        size_t used = 0;
        r.step = std::stol((*step)[0], &used);
        if (used != (*step)[0].size() || r.step < 0) throw std::invalid_argument("step");
        r.time = std::stod((*time)[0], &used);
        if (used != (*time)[0].size() || !std::isfinite(r.time)) throw std::invalid_argument("time");
        r.case_hash = std::stoull((*hash)[0], &used);
        if (used != (*hash)[0].size()) throw std::invalid_argument("hash");
    } catch (const std::exception&) {
        throw std::invalid_argument(path + ": unreadable restart state (" + (*step)[0] + ", " + (*time)[0] + ", " + (*hash)[0] + ")");
    }
    if (const auto* h = v.field_value(kRestartH); h && h->size() == 1) {
        try {
            size_t used = 0;
            r.h = std::stod((*h)[0], &used);
            if (used != (*h)[0].size() || !(r.h > 0.0) || !std::isfinite(r.h)) throw std::invalid_argument("h");
        } catch (const std::exception&) {
            throw std::invalid_argument(path + ": unreadable smoothing length " + kRestartH + " (" + (*h)[0] + ")");
        }
        r.has_h = true;
    }
    const auto* next_dt = v.field_value(kRestartNextDt);
    const auto* rejected = v.field_value(kRestartRejected);
    if (next_dt && rejected && next_dt->size() == 1 && rejected->size() == 1) {
        try {
            size_t used = 0;
            r.next_dt = std::stod((*next_dt)[0], &used);
            if (used != (*next_dt)[0].size() || !(r.next_dt >= 0.0) || !std::isfinite(r.next_dt)) throw std::invalid_argument("dt");
            r.rejected = std::stol((*rejected)[0], &used);
            if (used != (*rejected)[0].size() || r.rejected < 0) throw std::invalid_argument("rejected");
        } catch (const std::exception&) {
            throw std::invalid_argument(path + ": unreadable adaptive-step state (" + (*next_dt)[0] + ", " + (*rejected)[0] + ")");
        }
        r.has_adaptive_state = true;
    }
    const Eigen::VectorXd* t = v.scalar("T");
    if (!t || t->size() != n_particles)
        throw std::invalid_argument(path + ": " + (t ? "point data 'T' has " + std::to_string(t->size()) + " values" : std::string("no point data 'T'")) +
                                    " for the case's " + std::to_string(n_particles) + " particles");
    r.temperature = *t;
    return r;
}

namespace {

// Calls keep(line, data_row_index) for every line; comments and the header get index -1.
template <class F>
std::string filter_csv(const std::string& text, F keep) {
    std::istringstream in(text);
    std::string line, out;
    bool header = false;
    long row = 0;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        if (line[0] == '#' || !header) {
            if (line[0] != '#') header = true;
            out += line + "\n";
            continue;
        }
        if (!keep(line, row++)) break;
        out += line + "\n";
    }
    return out;
}

}  // namespace

std::string keep_csv_rows(const std::string& text, size_t rows, const std::string& path) {
    size_t kept = 0;
    std::string out = filter_csv(text, [&](const std::string&, long row) {
        if (static_cast<size_t>(row) >= rows) return false;
        ++kept;
        return true;
    });
    if (kept < rows)
        throw std::invalid_argument(path + ": " + std::to_string(kept) + " data rows, the restart needs " + std::to_string(rows));
    return out;
}

std::string keep_csv_rows_until(const std::string& text, double t) {
    return filter_csv(text, [&](const std::string& line, long) { return std::stod(line.substr(0, line.find(','))) <= t; });
}

std::vector<std::pair<double, std::string>> read_pvd_until(const std::string& text, double t) {
    static const std::regex row("timestep=\"([^\"]+)\"[^>]*file=\"([^\"]+)\"");
    std::vector<std::pair<double, std::string>> out;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), row); it != std::sregex_iterator(); ++it) {
        const double ti = std::stod((*it)[1].str());
        if (ti <= t) out.emplace_back(ti, (*it)[2].str());
    }
    return out;
}

}  // namespace sphheat
