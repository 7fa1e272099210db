#include "sphheat/io/probes.hpp"

#include <stdexcept>

#include <Eigen/Dense>

namespace sphheat {

double Probe::interpolate(const Eigen::VectorXd& f) const {
    double s = 0.0;
    for (size_t k = 0; k < index.size(); ++k) s += weight[k] * f[index[k]];
    return s;
}

std::vector<Probe> make_probes(const ParticleSet& particles, const Kernel& kernel, double h, const Points& points) {
    const Points& x = particles.positions();
    const double radius = kernel.support_factor() * h;
    std::vector<Probe> out;
    for (Eigen::Index p = 0; p < points.rows(); ++p) {
        Probe pr;
        pr.point = points.row(p).transpose();
        const std::string name = "probe " + std::to_string(p) + " at " + format_point(pr.point);
        if (!pr.point.allFinite()) throw std::invalid_argument(name + " is not finite");
        // A handful of probes: a linear scan is cheaper than a search structure.
        (x.rowwise() - pr.point.transpose()).rowwise().squaredNorm().minCoeff(&pr.nearest);
        Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
        for (int j = 0; j < particles.size(); ++j) {
            const Eigen::Vector3d r = x.row(j).transpose() - pr.point;
            const double d = r.norm();
            if (d >= radius) continue;
            Eigen::Vector4d q;
            q << 1.0, r / h;
            m.noalias() += kernel.value(d, h) * particles.volumes()[j] * q * q.transpose();
            pr.index.push_back(j);
        }
        if (pr.index.empty()) throw std::invalid_argument(name + " is outside the domain: no particle within 2h = " + std::to_string(radius));
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(m, Eigen::EigenvaluesOnly);
        // Same bound as the operators' moment matrices (operators.cpp).
        if (!(es.eigenvalues().minCoeff() >= 1e-8 * es.eigenvalues().cwiseAbs().maxCoeff())) {
            throw std::invalid_argument(name + ": its " + std::to_string(pr.index.size()) +
                                        " particles within 2h do not surround it (degenerate moment matrix); is it outside the domain?");
        }
        const Eigen::Vector4d first = m.inverse().row(0).transpose();
        for (int j : pr.index) {
            const Eigen::Vector3d r = x.row(j).transpose() - pr.point;
            Eigen::Vector4d q;
            q << 1.0, r / h;
            pr.weight.push_back(kernel.value(r.norm(), h) * particles.volumes()[j] * first.dot(q));
        }
        out.push_back(std::move(pr));
    }
    return out;
}

}  // namespace sphheat
