#include "sphheat/geometry/csg.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

#include "sphheat/geometry/point_grid.hpp"

namespace sphheat {

namespace {

std::string fmt_point(const Eigen::Vector3d& p) {
    std::ostringstream s;
    s.precision(10);
    s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
    return s.str();
}

class CsgShape final : public Shape {
public:
    CsgShape(CsgOp op, ShapePtr a, ShapePtr b) : op_(op), a_(std::move(a)), b_(std::move(b)) {
        if (!a_ || !b_) throw std::invalid_argument("CSG: both operands must be shapes");
        names_ = a_->patch_names();
        offset_ = static_cast<int>(names_.size());
        std::set<std::string> seen(names_.begin(), names_.end());
        for (const auto& n : b_->patch_names()) {
            if (!seen.insert(n).second)
                throw std::invalid_argument("CSG: both operands have a patch '" + n +
                                            "'; give one a prefix or new names (renamed) so that every patch name is unique");
            names_.push_back(n);
        }
    }
    double distance(const Eigen::Vector3d& p) const override {
        const double da = a_->distance(p), db = b_->distance(p);
        switch (op_) {
            case CsgOp::unite: return std::min(da, db);
            case CsgOp::intersect: return std::max(da, db);
            case CsgOp::subtract: return std::max(da, -db);
        }
        return da;
    }
    Eigen::Vector3d normal(const Eigen::Vector3d& p) const override {
        const double da = a_->distance(p), db = b_->distance(p);
        switch (op_) {
            case CsgOp::unite: return da <= db ? a_->normal(p) : b_->normal(p);
            case CsgOp::intersect: return da >= db ? a_->normal(p) : b_->normal(p);
            case CsgOp::subtract: return da >= -db ? a_->normal(p) : Eigen::Vector3d(-b_->normal(p));
        }
        return a_->normal(p);
    }
    void bounds(Eigen::Vector3d& lower, Eigen::Vector3d& upper) const override {
        Eigen::Vector3d la, ua, lb, ub;
        a_->bounds(la, ua);
        b_->bounds(lb, ub);
        if (op_ == CsgOp::unite) {
            lower = la.cwiseMin(lb);
            upper = ua.cwiseMax(ub);
        } else if (op_ == CsgOp::intersect) {
            lower = la.cwiseMax(lb);
            upper = ua.cwiseMin(ub);
        } else {
            lower = la;
            upper = ua;
        }
    }
    double volume(double resolution) const override {
        Eigen::Vector3d lower, upper;
        bounds(lower, upper);
        if ((upper - lower).minCoeff() <= 0.0) return 0.0;
        return integrate_volume([this](const Eigen::Vector3d& p) { return distance(p); }, lower, upper, resolution);
    }
    bool volume_is_exact() const override { return false; }
    std::vector<std::string> patch_names() const override { return names_; }
    void patches_at(const Eigen::Vector3d& p, double tol, std::vector<Membership>& out) const override {
        const double da = a_->distance(p), db = b_->distance(p);
        const bool take_a = op_ == CsgOp::intersect ? db < tol : db > -tol;
        const bool take_b = op_ == CsgOp::unite ? da > -tol : da < tol;
        if (take_a) a_->patches_at(p, tol, out);
        if (take_b) {
            const size_t first = out.size();
            b_->patches_at(p, tol, out);
            for (size_t k = first; k < out.size(); ++k) {
                out[k].patch += offset_;
                if (op_ == CsgOp::subtract) out[k].normal = -out[k].normal;
            }
        }
    }
    std::vector<SurfaceSample> sample_surface(double dx) const override;
    Lattice lattice(double dx) const override {
        // The left operand's lattice (a box keeps its face-aligned nodes), extended by whole
        // steps to cover the result.
        Lattice l = a_->lattice(dx);
        Eigen::Vector3d lower, upper;
        bounds(lower, upper);
        for (int a = 0; a < 3; ++a) {
            const double before = std::max(0.0, std::ceil((l.origin[a] - lower[a]) / l.step[a]) + 1.0);
            l.origin[a] -= before * l.step[a];
            const double last = l.origin[a] + (l.count[a] - 1 + before) * l.step[a];
            const double after = std::max(0.0, std::ceil((upper[a] - last) / l.step[a]) + 1.0);
            l.count[a] += static_cast<int>(before + after);
        }
        return l;
    }
    std::string describe() const override {
        const char* sym = op_ == CsgOp::unite ? " | " : op_ == CsgOp::subtract ? " - " : " & ";
        return "(" + a_->describe() + sym + b_->describe() + ")";
    }

private:
    // Patch ids at p from both operands (b's offset), as a signature of where p lies.
    std::vector<int> signature(const Eigen::Vector3d& p, double tol) const {
        std::vector<Membership> m;
        a_->patches_at(p, tol, m);
        const size_t na = m.size();
        b_->patches_at(p, tol, m);
        std::vector<int> ids;
        for (size_t k = 0; k < m.size(); ++k) ids.push_back(m[k].patch + (k >= na ? offset_ : 0));
        std::sort(ids.begin(), ids.end());
        return ids;
    }
    // Gauss-Newton onto {d_a = 0, d_b = 0}; false when the surfaces are (nearly) tangent or the
    // iteration wanders off.
    bool project(Eigen::Vector3d& p, double dx) const {
        const Eigen::Vector3d start = p;
        for (int it = 0; it < 60; ++it) {
            const double fa = a_->distance(p), fb = b_->distance(p);
            if (std::abs(fa) < 1e-13 * dx && std::abs(fb) < 1e-13 * dx) return true;
            const Eigen::Vector3d ga = a_->normal(p), gb = b_->normal(p);
            const double c = ga.dot(gb), det = 1.0 - c * c;
            if (det < 1e-8) return false;
            const double la = (fa - c * fb) / det, lb = (fb - c * fa) / det;
            p -= la * ga + lb * gb;
            if ((p - start).norm() > 2.0 * dx) return false;
        }
        return std::abs(a_->distance(p)) < 1e-9 * dx && std::abs(b_->distance(p)) < 1e-9 * dx;
    }
    Eigen::Vector3d tangent(const Eigen::Vector3d& p) const { return a_->normal(p).cross(b_->normal(p)).normalized(); }
    SurfaceSample curve_sample(const Eigen::Vector3d& x, double tol) const {
        SurfaceSample s;
        s.x = x;
        patches_at(x, tol, s.members);
        std::sort(s.members.begin(), s.members.end(), [](const Membership& p, const Membership& q) { return p.patch < q.patch; });
        s.kind = s.members.size() >= 3 ? FeatureKind::corner : FeatureKind::edge;
        return s;
    }

    CsgOp op_;
    ShapePtr a_, b_;
    std::vector<std::string> names_;
    int offset_ = 0;
};

std::vector<SurfaceSample> CsgShape::sample_surface(double dx) const {
    std::vector<SurfaceSample> sa = a_->sample_surface(dx), sb = b_->sample_surface(dx);
    for (auto& s : sb)
        for (auto& m : s.members) {
            m.patch += offset_;
            if (op_ == CsgOp::subtract) m.normal = -m.normal;
        }
    const double tol = 1e-7 * dx;
    // Marching points are projected to 1e-13 dx: a tight signature tolerance puts corners found
    // by bisection within about that of the true corner.
    const double sig_tol = 1e-10 * dx;
    // Touching, coplanar faces would leave a sheet of doubled (union) or missing particles.
    auto check_coplanar = [&](const std::vector<SurfaceSample>& own, const Shape& other) {
        for (const auto& s : own) {
            if (s.kind != FeatureKind::face || std::abs(other.distance(s.x)) > tol) continue;
            if (std::abs(s.members[0].normal.dot(other.normal(s.x))) > 1.0 - 1e-9)
                throw std::invalid_argument("CSG " + describe() + ": the operands have coplanar touching faces at " + fmt_point(s.x) +
                                            " (patch '" + names_[static_cast<size_t>(s.members[0].patch)] +
                                            "'), which is not supported; let one operand reach past the other by a part of dx");
        }
    };
    check_coplanar(sa, *b_);
    check_coplanar(sb, *a_);

    // Seeds of the crossing curves: samples of either surface close to the other surface.
    std::vector<Eigen::Vector3d> seeds;
    for (const auto& s : sa)
        if (std::abs(b_->distance(s.x)) < 0.75 * dx) seeds.push_back(s.x);
    for (const auto& s : sb)
        if (std::abs(a_->distance(s.x)) < 0.75 * dx) seeds.push_back(s.x);
    std::vector<char> used(seeds.size(), 0);
    std::vector<SurfaceSample> curve;
    std::vector<Eigen::Vector3d> all_traced;  // every marched point so far
    std::unique_ptr<PointGrid> traced_grid;
    Points traced_pts(0, 3);
    const double step = dx / 8.0;
    const long max_steps = 1000000;
    for (size_t si = 0; si < seeds.size(); ++si) {
        if (used[si]) continue;
        used[si] = 1;
        Eigen::Vector3d p0 = seeds[si];
        if (!project(p0, dx)) continue;
        // A seed far from its curve (surfaces meeting at a shallow angle) may land on a curve
        // traced already.
        if (traced_grid) {
            const int nn = traced_grid->nearest(p0);
            if (nn >= 0 && (traced_pts.row(nn).transpose() - p0).norm() < 0.5 * dx) continue;
        }
        const std::vector<int> sig0 = signature(p0, sig_tol);
        if (sig0.size() != 2) continue;  // at an operand's own edge: reached by marching instead
        // March both ways at dx/8 until the patch signature changes (a corner) or the loop closes.
        std::vector<Eigen::Vector3d> branch[2];
        bool corner[2] = {false, false};
        bool closed = false;
        for (int dir = 0; dir < 2 && !closed; ++dir) {
            Eigen::Vector3d p = p0, t = tangent(p0) * (dir == 0 ? 1.0 : -1.0);
            double travelled = 0.0;
            for (long it = 0; it < max_steps; ++it) {
                Eigen::Vector3d q = p + step * t;
                const bool ok = project(q, dx);
                if (!ok || signature(q, sig_tol) != sig0) {
                    // Bisect on the step length for the last point with the same signature.
                    double lo = 0.0, hi = step;
                    Eigen::Vector3d best = p;
                    for (int b = 0; b < 50; ++b) {
                        const double mid = 0.5 * (lo + hi);
                        Eigen::Vector3d m = p + mid * t;
                        if (project(m, dx) && signature(m, sig_tol) == sig0) {
                            lo = mid;
                            best = m;
                        } else {
                            hi = mid;
                        }
                    }
                    if (ok || (best - p).norm() > 0.0) branch[dir].push_back(best);
                    corner[dir] = ok;
                    break;
                }
                travelled += (q - p).norm();
                if (dir == 0 && travelled > 4.0 * step && (q - p0).norm() < 0.75 * step) {
                    closed = true;
                    break;
                }
                Eigen::Vector3d tn = tangent(q);
                if (tn.dot(t) < 0.0) tn = -tn;
                t = tn;
                p = q;
                branch[dir].push_back(q);
            }
        }
        std::vector<Eigen::Vector3d> line;
        if (closed) {
            line.push_back(p0);
            line.insert(line.end(), branch[0].begin(), branch[0].end());
            line.push_back(p0);
        } else {
            line.assign(branch[1].rbegin(), branch[1].rend());
            line.push_back(p0);
            line.insert(line.end(), branch[0].begin(), branch[0].end());
        }
        // The seeds this curve accounts for.
        Points pts(static_cast<Eigen::Index>(line.size()), 3);
        for (size_t k = 0; k < line.size(); ++k) pts.row(static_cast<Eigen::Index>(k)) = line[k].transpose();
        const PointGrid grid(pts, dx);
        for (size_t sj = si + 1; sj < seeds.size(); ++sj) {
            if (used[sj]) continue;
            const int nn = grid.nearest(seeds[sj]);
            if ((pts.row(nn).transpose() - seeds[sj]).norm() < 0.75 * dx) used[sj] = 1;
        }
        all_traced.insert(all_traced.end(), line.begin(), line.end());
        traced_pts.resize(static_cast<Eigen::Index>(all_traced.size()), 3);
        for (size_t k = 0; k < all_traced.size(); ++k) traced_pts.row(static_cast<Eigen::Index>(k)) = all_traced[k].transpose();
        traced_grid = std::make_unique<PointGrid>(traced_pts, dx);
        // Resample at equal arc length.
        std::vector<double> arc(line.size(), 0.0);
        for (size_t k = 1; k < line.size(); ++k) arc[k] = arc[k - 1] + (line[k] - line[k - 1]).norm();
        const double length = arc.back();
        if (!(length > 0.0)) continue;
        const int n = closed ? std::max(3, static_cast<int>(std::lround(length / dx)))
                             : std::max(1, static_cast<int>(std::lround(length / dx)));
        auto at = [&](double s) {
            const size_t k = static_cast<size_t>(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin());
            const size_t hi = std::min(std::max<size_t>(k, 1), line.size() - 1), lo = hi - 1;
            const double w = arc[hi] > arc[lo] ? (s - arc[lo]) / (arc[hi] - arc[lo]) : 0.0;
            Eigen::Vector3d x = (1.0 - w) * line[lo] + w * line[hi];
            Eigen::Vector3d y = x;
            return project(y, dx) ? y : x;
        };
        const int first = closed ? 0 : 1, last = closed ? n - 1 : n - 1;
        for (int k = first; k <= last; ++k) curve.push_back(curve_sample(at(length * k / n), tol));
        if (!closed) {
            for (int end = 0; end < 2; ++end) {
                const Eigen::Vector3d x = end == 0 ? line.front() : line.back();
                // A corner is found by bisection to round-off: a looser tolerance collects all
                // three patches there.
                curve.push_back(curve_sample(x, corner[end == 0 ? 1 : 0] ? 1e3 * tol : tol));
            }
        }
    }
    // Corners shared by two curves are one particle, and so are samples that a bisection left
    // just short of a corner (an open curve ending on an operand's edge): keep corners first,
    // then edges, and drop any sample within dx/4 of one already kept (a spatial hash of cell
    // dx/4; the order is the curve order, so the result does not depend on the thread count).
    std::stable_sort(curve.begin(), curve.end(),
                     [](const SurfaceSample& a, const SurfaceSample& b) { return static_cast<int>(a.kind) > static_cast<int>(b.kind); });
    std::vector<SurfaceSample> merged;
    {
        const double cell = 0.25 * dx;
        std::map<std::array<long, 3>, std::vector<size_t>> hash;
        auto key = [&](const Eigen::Vector3d& x) {
            return std::array<long, 3>{static_cast<long>(std::floor(x[0] / cell)), static_cast<long>(std::floor(x[1] / cell)),
                                       static_cast<long>(std::floor(x[2] / cell))};
        };
        for (auto& s : curve) {
            const std::array<long, 3> k = key(s.x);
            bool dup = false;
            for (long i = -1; i <= 1 && !dup; ++i)
                for (long j = -1; j <= 1 && !dup; ++j)
                    for (long l = -1; l <= 1 && !dup; ++l) {
                        const auto it = hash.find({k[0] + i, k[1] + j, k[2] + l});
                        if (it == hash.end()) continue;
                        for (size_t m : it->second)
                            if ((merged[m].x - s.x).norm() < cell) {
                                dup = true;
                                break;
                            }
                    }
            if (dup) continue;
            hash[k].push_back(merged.size());
            merged.push_back(std::move(s));
        }
    }
    Points cp(static_cast<Eigen::Index>(merged.size()), 3);
    for (size_t k = 0; k < merged.size(); ++k) cp.row(static_cast<Eigen::Index>(k)) = merged[k].x.transpose();
    const PointGrid curve_grid(cp, dx);
    auto far_from_curves = [&](const Eigen::Vector3d& x) {
        if (merged.empty()) return true;
        const int nn = curve_grid.nearest(x);
        return (cp.row(nn).transpose() - x).norm() >= 0.6 * dx;
    };
    // Corners first, then edges, then faces; of each kind, a's samples before b's.
    std::vector<SurfaceSample> out;
    for (int kind = 2; kind >= 0; --kind) {
        for (const auto& s : merged)
            if (static_cast<int>(s.kind) == kind) out.push_back(s);
        for (int side = 0; side < 2; ++side) {
            const auto& own = side == 0 ? sa : sb;
            const Shape& other = side == 0 ? *b_ : *a_;
            for (const auto& s : own) {
                if (static_cast<int>(s.kind) != kind) continue;
                const double d = other.distance(s.x);
                const bool keep = op_ == CsgOp::unite ? d > tol : op_ == CsgOp::intersect ? d < -tol : (side == 0 ? d > tol : d < -tol);
                if (keep && far_from_curves(s.x)) out.push_back(s);
            }
        }
    }
    return out;
}

}  // namespace

ShapePtr make_csg(CsgOp op, ShapePtr a, ShapePtr b) { return std::make_shared<CsgShape>(op, std::move(a), std::move(b)); }

}  // namespace sphheat
