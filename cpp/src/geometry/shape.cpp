#include "sphheat/geometry/shape.hpp"
#include "sphheat/geometry/particles.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace sphheat {

namespace {

constexpr double pi = 3.14159265358979323846;

void check_dx(double dx) {
    if (!(dx > 0.0) || !std::isfinite(dx)) {
        std::ostringstream s;
        s << "particle spacing dx = " << dx << " must be finite and positive";
        throw std::invalid_argument(s.str());
    }
}

// Number of equal segments of about dx that divide a length.
int segments(double length, double dx) { return std::max(1, static_cast<int>(std::lround(length / dx))); }

std::string num(double v) { return format_number(v, 10); }

SurfaceSample sample(const Eigen::Vector3d& x, std::vector<Membership> m) {
    SurfaceSample s;
    s.x = x;
    s.kind = m.size() >= 3 ? FeatureKind::corner : m.size() == 2 ? FeatureKind::edge : FeatureKind::face;
    s.members = std::move(m);
    return s;
}

// ---------------------------------------------------------------------------------------------
class BoxShape final : public Shape {
public:
    BoxShape(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) : lower_(lower), upper_(upper) {
        if (!lower.allFinite() || !upper.allFinite()) throw std::invalid_argument("box corners must be finite");
        for (int a = 0; a < 3; ++a)
            if (!(upper[a] > lower[a]))
                throw std::invalid_argument(std::string("box upper ") + "xyz"[a] + " = " + num(upper[a]) +
                                            " must exceed lower " + num(lower[a]));
    }
    double distance(const Eigen::Vector3d& p) const override {
        const Eigen::Vector3d q = (p - centre()).cwiseAbs() - half();
        return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    Eigen::Vector3d normal(const Eigen::Vector3d& p) const override {
        const Eigen::Vector3d r = p - centre();
        const Eigen::Vector3d q = r.cwiseAbs() - half();
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        if (q.maxCoeff() > 0.0) {
            for (int a = 0; a < 3; ++a) n[a] = q[a] > 0.0 ? std::copysign(q[a], r[a]) : 0.0;
            return n.normalized();
        }
        int a = 0;
        q.maxCoeff(&a);
        n[a] = r[a] >= 0.0 ? 1.0 : -1.0;
        return n;
    }
    void bounds(Eigen::Vector3d& lower, Eigen::Vector3d& upper) const override {
        lower = lower_;
        upper = upper_;
    }
    double volume(double) const override { return (upper_ - lower_).prod(); }
    std::vector<std::string> patch_names() const override { return {"x-", "x+", "y-", "y+", "z-", "z+"}; }
    void patches_at(const Eigen::Vector3d& p, double tol, std::vector<Membership>& out) const override {
        const size_t first = out.size();
        for (int a = 0; a < 3; ++a) {
            const int b = (a + 1) % 3, c = (a + 2) % 3;
            if (p[b] < lower_[b] - tol || p[b] > upper_[b] + tol || p[c] < lower_[c] - tol || p[c] > upper_[c] + tol) continue;
            for (int side = 0; side < 2; ++side) {
                const double wall = side == 0 ? lower_[a] : upper_[a];
                if (std::abs(p[a] - wall) > tol) continue;
                Membership m;
                m.patch = 2 * a + side;
                m.normal[a] = side == 0 ? -1.0 : 1.0;
                out.push_back(m);
            }
        }
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                  [](const Membership& x, const Membership& y) { return x.patch < y.patch; });
    }
    // The nodes of make_box's lattice that lie on a face, x fastest.
    std::vector<SurfaceSample> sample_surface(double dx) const override {
        check_dx(dx);
        const Lattice l = lattice(dx);
        std::vector<SurfaceSample> out;
        for (int k = 0; k < l.count[2]; ++k)
            for (int j = 0; j < l.count[1]; ++j)
                for (int i = 0; i < l.count[0]; ++i) {
                    const int ijk[3] = {i, j, k};
                    std::vector<Membership> m;
                    Eigen::Vector3d x;
                    for (int a = 0; a < 3; ++a) {
                        // The last node is put on `upper` exactly, as make_box does.
                        x[a] = ijk[a] == l.count[a] - 1 ? upper_[a] : lower_[a] + ijk[a] * l.step[a];
                        for (int side = 0; side < 2; ++side) {
                            if (ijk[a] != (side == 0 ? 0 : l.count[a] - 1)) continue;
                            Membership mm;
                            mm.patch = 2 * a + side;
                            mm.normal[a] = side == 0 ? -1.0 : 1.0;
                            m.push_back(mm);
                        }
                    }
                    if (m.empty()) continue;
                    std::sort(m.begin(), m.end(), [](const Membership& p, const Membership& q) { return p.patch < q.patch; });
                    out.push_back(sample(x, std::move(m)));
                }
        return out;
    }
    // make_box's lattice: steps of extent / round(extent / dx) from `lower`.
    Lattice lattice(double dx) const override {
        check_dx(dx);
        Lattice l;
        l.origin = lower_;
        for (int a = 0; a < 3; ++a) {
            const int n = segments(upper_[a] - lower_[a], dx);
            l.count[a] = n + 1;
            l.step[a] = (upper_[a] - lower_[a]) / n;
        }
        return l;
    }
    std::string describe() const override {
        return "box [" + num(lower_[0]) + ", " + num(upper_[0]) + "] x [" + num(lower_[1]) + ", " + num(upper_[1]) + "] x [" +
               num(lower_[2]) + ", " + num(upper_[2]) + "]";
    }

private:
    Eigen::Vector3d centre() const { return 0.5 * (lower_ + upper_); }
    Eigen::Vector3d half() const { return 0.5 * (upper_ - lower_); }
    Eigen::Vector3d lower_, upper_;
};

// ---------------------------------------------------------------------------------------------
class CylinderShape final : public Shape {
public:
    CylinderShape(const Eigen::Vector3d& centre, double radius, double length, const Eigen::Vector3d& axis)
        : c_(centre), r_(radius), len_(length) {
        if (!centre.allFinite()) throw std::invalid_argument("cylinder centre must be finite");
        if (!(radius > 0.0) || !std::isfinite(radius)) throw std::invalid_argument("cylinder radius = " + num(radius) + " must be finite and positive");
        if (!(length > 0.0) || !std::isfinite(length)) throw std::invalid_argument("cylinder length = " + num(length) + " must be finite and positive");
        if (!axis.allFinite() || axis.norm() < 1e-12) throw std::invalid_argument("cylinder axis must be a finite, non-zero vector");
        a_ = axis.normalized();
        // e1, e2: a right-handed frame across the axis; e1 from the world axis least aligned.
        int least = 0;
        a_.cwiseAbs().minCoeff(&least);
        e1_ = (Eigen::Vector3d::Unit(least) - a_[least] * a_).normalized();
        e2_ = a_.cross(e1_);
    }
    double distance(const Eigen::Vector3d& p) const override {
        const Eigen::Vector2d d = local(p);
        return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
    }
    Eigen::Vector3d normal(const Eigen::Vector3d& p) const override {
        const Eigen::Vector3d r = p - c_;
        const double z = r.dot(a_);
        Eigen::Vector3d radial = r - z * a_;
        const double rho = radial.norm();
        radial = rho > 1e-300 ? Eigen::Vector3d(radial / rho) : e1_;
        const Eigen::Vector3d axial = z >= 0.0 ? a_ : Eigen::Vector3d(-a_);
        const Eigen::Vector2d d = local(p);
        if (d.maxCoeff() > 0.0) return (std::max(d[0], 0.0) * radial + std::max(d[1], 0.0) * axial).normalized();
        return d[0] > d[1] ? radial : axial;
    }
    void bounds(Eigen::Vector3d& lower, Eigen::Vector3d& upper) const override {
        // Each cap is a disc: its extent along world axis k is r sqrt(1 - a_k^2).
        const Eigen::Vector3d disc = r_ * (Eigen::Vector3d::Ones() - a_.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
        const Eigen::Vector3d half_axis = 0.5 * len_ * a_.cwiseAbs();
        lower = c_ - half_axis - disc;
        upper = c_ + half_axis + disc;
    }
    double volume(double) const override { return pi * r_ * r_ * len_; }
    std::vector<std::string> patch_names() const override { return {"side", "bottom", "top"}; }
    void patches_at(const Eigen::Vector3d& p, double tol, std::vector<Membership>& out) const override {
        const Eigen::Vector3d r = p - c_;
        const double z = r.dot(a_);
        const Eigen::Vector3d radial = r - z * a_;
        const double rho = radial.norm();
        if (std::abs(rho - r_) <= tol && std::abs(z) <= 0.5 * len_ + tol) out.push_back({0, radial / rho});
        if (rho <= r_ + tol && std::abs(z + 0.5 * len_) <= tol) out.push_back({1, -a_});
        if (rho <= r_ + tol && std::abs(z - 0.5 * len_) <= tol) out.push_back({2, a_});
    }
    std::vector<SurfaceSample> sample_surface(double dx) const override {
        check_dx(dx);
        std::vector<SurfaceSample> out;
        const int nt = std::max(3, segments(2.0 * pi * r_, dx));
        const int nz = segments(len_, dx);
        // Rims (type II: side and cap), then the side's rows, then the caps' rings.
        for (int end = 0; end < 2; ++end)
            for (int k = 0; k < nt; ++k) {
                const double t = 2.0 * pi * k / nt;
                const Eigen::Vector3d radial = std::cos(t) * e1_ + std::sin(t) * e2_;
                const double z = end == 0 ? -0.5 * len_ : 0.5 * len_;
                out.push_back(sample(c_ + z * a_ + r_ * radial, {{0, radial}, {1 + end, end == 0 ? Eigen::Vector3d(-a_) : a_}}));
            }
        for (int j = 1; j < nz; ++j)
            for (int k = 0; k < nt; ++k) {
                const double t = 2.0 * pi * k / nt;
                const Eigen::Vector3d radial = std::cos(t) * e1_ + std::sin(t) * e2_;
                out.push_back(sample(c_ + (-0.5 * len_ + j * len_ / nz) * a_ + r_ * radial, {{0, radial}}));
            }
        // Rings at radii r (m / M) for m = M-1 .. 1, each with about 2 pi r_m / dx points and turned
        // by half a step against the previous one, and the centre.
        const int rings = segments(r_, dx);
        for (int end = 0; end < 2; ++end) {
            const double z = end == 0 ? -0.5 * len_ : 0.5 * len_;
            const Eigen::Vector3d n = end == 0 ? Eigen::Vector3d(-a_) : a_;
            for (int m = rings - 1; m >= 1; --m) {
                const double rm = r_ * m / rings;
                const int count = std::max(3, segments(2.0 * pi * rm, dx));
                const double turn = (rings - m) % 2 == 1 ? 0.5 : 0.0;
                for (int k = 0; k < count; ++k) {
                    const double t = 2.0 * pi * (k + turn) / count;
                    out.push_back(sample(c_ + z * a_ + rm * (std::cos(t) * e1_ + std::sin(t) * e2_), {{1 + end, n}}));
                }
            }
            out.push_back(sample(c_ + z * a_, {{1 + end, n}}));
        }
        return out;
    }
    std::string describe() const override {
        return "cylinder of radius " + num(r_) + " and length " + num(len_) + " about (" + num(c_[0]) + ", " + num(c_[1]) + ", " +
               num(c_[2]) + ") along (" + num(a_[0]) + ", " + num(a_[1]) + ", " + num(a_[2]) + ")";
    }

private:
    // (rho - r, |z| - length/2)
    Eigen::Vector2d local(const Eigen::Vector3d& p) const {
        const Eigen::Vector3d r = p - c_;
        const double z = r.dot(a_);
        return {(r - z * a_).norm() - r_, std::abs(z) - 0.5 * len_};
    }
    Eigen::Vector3d c_, a_, e1_, e2_;
    double r_, len_;
};

// ---------------------------------------------------------------------------------------------
class SphereShape final : public Shape {
public:
    SphereShape(const Eigen::Vector3d& centre, double radius) : c_(centre), r_(radius) {
        if (!centre.allFinite()) throw std::invalid_argument("sphere centre must be finite");
        if (!(radius > 0.0) || !std::isfinite(radius)) throw std::invalid_argument("sphere radius = " + num(radius) + " must be finite and positive");
    }
    double distance(const Eigen::Vector3d& p) const override { return (p - c_).norm() - r_; }
    Eigen::Vector3d normal(const Eigen::Vector3d& p) const override {
        const Eigen::Vector3d r = p - c_;
        return r.norm() > 1e-300 ? Eigen::Vector3d(r.normalized()) : Eigen::Vector3d::UnitZ();
    }
    void bounds(Eigen::Vector3d& lower, Eigen::Vector3d& upper) const override {
        lower = c_ - Eigen::Vector3d::Constant(r_);
        upper = c_ + Eigen::Vector3d::Constant(r_);
    }
    double volume(double) const override { return 4.0 / 3.0 * pi * r_ * r_ * r_; }
    std::vector<std::string> patch_names() const override { return {"surface"}; }
    void patches_at(const Eigen::Vector3d& p, double tol, std::vector<Membership>& out) const override {
        if (std::abs(distance(p)) <= tol) out.push_back({0, normal(p)});
    }
    // Fibonacci lattice: z uniform in (-1, 1) at the midpoints, longitude turning by the golden
    // angle; on a hexagonal-like lattice one point per sqrt(3)/2 d^2 gives neighbours d apart.
    std::vector<SurfaceSample> sample_surface(double dx) const override {
        check_dx(dx);
        const int n = std::max(4, static_cast<int>(std::lround(4.0 * pi * r_ * r_ / (0.5 * std::sqrt(3.0) * dx * dx))));
        const double golden = pi * (3.0 - std::sqrt(5.0));
        std::vector<SurfaceSample> out;
        out.reserve(static_cast<size_t>(n));
        for (int k = 0; k < n; ++k) {
            const double z = 1.0 - (2.0 * k + 1.0) / n;
            const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
            const Eigen::Vector3d u(rho * std::cos(golden * k), rho * std::sin(golden * k), z);
            out.push_back(sample(c_ + r_ * u, {{0, u}}));
        }
        return out;
    }
    Lattice lattice(double dx) const override { return centred_lattice(c_ - Eigen::Vector3d::Constant(r_), c_ + Eigen::Vector3d::Constant(r_), dx); }
    std::string describe() const override {
        return "sphere of radius " + num(r_) + " about (" + num(c_[0]) + ", " + num(c_[1]) + ", " + num(c_[2]) + ")";
    }

private:
    Eigen::Vector3d c_;
    double r_;
};

// ---------------------------------------------------------------------------------------------
class RenamedShape final : public Shape {
public:
    RenamedShape(ShapePtr inner, std::vector<std::string> names) : inner_(std::move(inner)), names_(std::move(names)) {}
    double distance(const Eigen::Vector3d& p) const override { return inner_->distance(p); }
    Eigen::Vector3d normal(const Eigen::Vector3d& p) const override { return inner_->normal(p); }
    void bounds(Eigen::Vector3d& lower, Eigen::Vector3d& upper) const override { inner_->bounds(lower, upper); }
    double volume(double resolution) const override { return inner_->volume(resolution); }
    bool volume_is_exact() const override { return inner_->volume_is_exact(); }
    std::vector<std::string> patch_names() const override { return names_; }
    void patches_at(const Eigen::Vector3d& p, double tol, std::vector<Membership>& out) const override {
        inner_->patches_at(p, tol, out);
    }
    std::vector<SurfaceSample> sample_surface(double dx) const override { return inner_->sample_surface(dx); }
    Lattice lattice(double dx) const override { return inner_->lattice(dx); }
    std::string describe() const override { return inner_->describe(); }

private:
    ShapePtr inner_;
    std::vector<std::string> names_;
};

}  // namespace

Lattice Shape::lattice(double dx) const {
    Eigen::Vector3d lower, upper;
    bounds(lower, upper);
    return centred_lattice(lower, upper, dx);
}

ShapePtr make_box_shape(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper) {
    return std::make_shared<BoxShape>(lower, upper);
}

ShapePtr make_cylinder(const Eigen::Vector3d& centre, double radius, double length, const Eigen::Vector3d& axis) {
    return std::make_shared<CylinderShape>(centre, radius, length, axis);
}

ShapePtr make_sphere(const Eigen::Vector3d& centre, double radius) { return std::make_shared<SphereShape>(centre, radius); }

ShapePtr make_renamed(ShapePtr shape, const std::string& prefix, const std::map<std::string, std::string>& names) {
    if (!shape) throw std::invalid_argument("renamed: no shape given");
    std::vector<std::string> old = shape->patch_names(), out;
    for (const auto& [from, to] : names) {
        if (std::find(old.begin(), old.end(), from) == old.end()) {
            std::string known;
            for (const auto& n : old) known += (known.empty() ? "" : ", ") + n;
            throw std::invalid_argument("renamed: '" + from + "' is not a patch of the " + shape->describe() + "; its patches are " + known);
        }
    }
    std::set<std::string> seen;
    for (const auto& n : old) {
        const auto it = names.find(n);
        out.push_back(it != names.end() ? it->second : prefix + n);
        if (out.back().empty()) throw std::invalid_argument("renamed: patch '" + n + "' would get an empty name");
        if (!seen.insert(out.back()).second) throw std::invalid_argument("renamed: two patches would both be called '" + out.back() + "'");
    }
    return std::make_shared<RenamedShape>(std::move(shape), std::move(out));
}

}  // namespace sphheat
