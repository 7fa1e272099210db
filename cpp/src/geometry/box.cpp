#include "sphheat/geometry/box.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sphheat {

std::string to_string(BoxVolumes v) { return v == BoxVolumes::uniform ? "uniform" : "trapezoid"; }

BoxVolumes box_volumes_from_string(const std::string& name) {
    if (name == "uniform") return BoxVolumes::uniform;
    if (name == "trapezoid") return BoxVolumes::trapezoid;
    throw std::invalid_argument("unknown box volumes '" + name + "'; choose 'uniform' (the paper's) or 'trapezoid'");
}

ParticleSet make_box(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, double dx, BoxVolumes volume_rule) {
    if (!(dx > 0.0) || !std::isfinite(dx)) {
        std::ostringstream s;
        s << "box spacing dx = " << dx << " must be finite and positive";
        throw std::invalid_argument(s.str());
    }
    if (!lower.allFinite() || !upper.allFinite()) throw std::invalid_argument("box corners must be finite");
    const char* axis_name = "xyz";
    Eigen::Array3i count;
    Eigen::Array3d step;
    for (int a = 0; a < 3; ++a) {
        const double extent = upper[a] - lower[a];
        if (!(extent > 0.0)) {
            std::ostringstream s;
            s << "box upper " << axis_name[a] << " = " << upper[a] << " must exceed lower " << lower[a];
            throw std::invalid_argument(s.str());
        }
        const double cells = extent / dx;
        const double whole = std::round(cells);
        // A lattice that does not close on the far face would put no particle there.
        if (whole < 1.0 || std::abs(cells - whole) > 1e-9 * std::max(1.0, cells)) {
            std::ostringstream s;
            s.precision(12);
            s << "box edge along " << axis_name[a] << " (" << extent << ") is not a whole multiple of dx = " << dx;
            throw std::invalid_argument(s.str());
        }
        count[a] = static_cast<int>(whole) + 1;
        step[a] = extent / whole;
    }
    const long long total = static_cast<long long>(count[0]) * count[1] * count[2];
    if (total > 2000000000LL) throw std::invalid_argument("box lattice too large: " + std::to_string(total) + " particles");
    const int n = static_cast<int>(total);
    Points positions(n, 3);
    Eigen::VectorXd volumes(n);
    std::vector<int> member_particle, member_patch;
    std::vector<Eigen::Vector3d> normals;
    for (int k = 0; k < count[2]; ++k) {
        for (int j = 0; j < count[1]; ++j) {
            for (int i = 0; i < count[0]; ++i) {
                const int idx = i + count[0] * (j + count[1] * k);
                const int ijk[3] = {i, j, k};
                double vol = 1.0;
                for (int a = 0; a < 3; ++a) {
                    // The last lattice point is put on `upper` exactly, not lower + (n-1) step.
                    positions(idx, a) = ijk[a] == count[a] - 1 ? upper[a] : lower[a] + ijk[a] * step[a];
                    const bool on_face = ijk[a] == 0 || ijk[a] == count[a] - 1;
                    vol *= on_face && volume_rule == BoxVolumes::trapezoid ? 0.5 * step[a] : step[a];
                }
                volumes[idx] = vol;
                for (int a = 0; a < 3; ++a) {
                    for (int side = 0; side < 2; ++side) {
                        if (ijk[a] != (side == 0 ? 0 : count[a] - 1)) continue;
                        Eigen::Vector3d nrm = Eigen::Vector3d::Zero();
                        nrm[a] = side == 0 ? -1.0 : 1.0;
                        member_particle.push_back(idx);
                        member_patch.push_back(2 * a + side);
                        normals.push_back(nrm);
                    }
                }
            }
        }
    }
    Points member_normal(static_cast<Eigen::Index>(normals.size()), 3);
    for (size_t r = 0; r < normals.size(); ++r) member_normal.row(static_cast<Eigen::Index>(r)) = normals[r].transpose();
    ParticleSet set(std::move(positions), std::move(volumes), {"x-", "x+", "y-", "y+", "z-", "z+"}, member_particle,
                    member_patch, member_normal);
    set.mark_normals_oriented();
    return set;
}

}  // namespace sphheat
