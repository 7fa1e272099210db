#include "sphheat/io/fields.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "sphheat/io/atomic.hpp"
#include "sphheat/io/vtk.hpp"
#include "sphheat/solver.hpp"

namespace sphheat {

std::string solver_fields_document(Solver& s) {
    const ParticleSet& particles = s.particles();
    const int n = particles.size();
    const Eigen::VectorXd t = s.temperature();
    const Points q = s.flux();
    VtuFields f;
    f.scalars.emplace_back("T", &t);
    f.vectors.emplace_back("q", &q);
    std::vector<std::uint8_t> cls;
    cls.reserve(static_cast<size_t>(n));
    for (auto c : s.classification().cls) cls.push_back(static_cast<std::uint8_t>(c));
    f.labels.emplace_back("class", std::move(cls));
    const auto& names = particles.patch_names();
    std::vector<std::vector<std::uint8_t>> on(names.size(), std::vector<std::uint8_t>(static_cast<size_t>(n), 0));
    for (int i = 0; i < n; ++i)
        for (int k = particles.patch_begin(i); k < particles.patch_begin(i + 1); ++k)
            on[static_cast<size_t>(particles.member_patch()[static_cast<size_t>(k)])][static_cast<size_t>(i)] = 1;
    for (size_t p = 0; p < names.size(); ++p) f.labels.emplace_back("patch:" + names[p], std::move(on[p]));
    return vtu_document(particles.positions(), f, s.time());
}

void write_solver_fields(const std::string& path, Solver& s) { write_file_atomically(path, solver_fields_document(s)); }

FieldSeries::FieldSeries(std::string directory, long every) : directory_(std::move(directory)), every_(every) {
    if (every < 0) throw std::invalid_argument("every = " + std::to_string(every) + " must be a whole number of steps >= 0");
    std::error_code ec;
    std::filesystem::create_directories(directory_, ec);
    if (ec) throw std::runtime_error("cannot make the directory " + directory_ + ": " + ec.message());
}

void FieldSeries::write(Solver& s, long step) {
    if (step == last_step_ && !entries_.empty()) return;  // written already (an advance that took no step)
    char name[64];
    std::snprintf(name, sizeof name, "fields_%06ld.vtu", step);
    const std::filesystem::path dir(directory_);
    write_solver_fields((dir / name).string(), s);
    entries_.emplace_back(s.time(), name);
    last_step_ = step;
    write_file_atomically((dir / "series.pvd").string(), pvd_document(entries_));
}

}  // namespace sphheat
