#include "sphheat/physics/datum.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sphheat/physics/material.hpp"

namespace sphheat {

namespace {

std::string num(double v) {
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
}

}  // namespace

Datum Datum::per_particle(Eigen::VectorXd values) {
    Datum d;
    d.kind_ = Kind::per_particle;
    d.values_ = std::move(values);
    return d;
}

Datum Datum::table(const std::vector<std::pair<double, double>>& points, const std::string& what) {
    if (points.empty()) throw std::invalid_argument(what + ": a table needs at least one (time, value) pair");
    Datum d;
    d.kind_ = Kind::table;
    for (size_t k = 0; k < points.size(); ++k) {
        const double t = points[k].first, v = points[k].second;
        if (!std::isfinite(t) || !std::isfinite(v)) {
            throw std::invalid_argument(what + ": table entry " + std::to_string(k) + " (t = " + num(t) + ", value = " + num(v) +
                                        ") is not finite");
        }
        if (k > 0 && !(t > points[k - 1].first)) {
            throw std::invalid_argument(what + ": table times must increase strictly, but entry " + std::to_string(k) + " has t = " +
                                        num(t) + " after t = " + num(points[k - 1].first));
        }
        d.times_.push_back(t);
        d.table_values_.push_back(v);
    }
    return d;
}

double Datum::interpolate(double time) const {
    // Held constant outside the table; linear inside. v0 + s (v1 - v0) returns v0 exactly when
    // v1 == v0, so a constant table gives the constant bit for bit.
    if (!(time > times_.front())) return table_values_.front();
    if (!(time < times_.back())) return table_values_.back();
    size_t lo = 0, hi = times_.size() - 1;
    while (hi - lo > 1) {
        const size_t mid = (lo + hi) / 2;
        if (times_[mid] <= time) lo = mid;
        else hi = mid;
    }
    const double s = (time - times_[lo]) / (times_[hi] - times_[lo]);
    return table_values_[lo] + s * (table_values_[hi] - table_values_[lo]);
}

Eigen::Index Datum::size() const {
    if (kind_ == Kind::per_particle) return values_.size();
    if (kind_ == Kind::table) return static_cast<Eigen::Index>(times_.size());
    return 1;
}

double Datum::entry(Eigen::Index k) const {
    if (kind_ == Kind::per_particle) return values_[k];
    if (kind_ == Kind::table) return table_values_[static_cast<size_t>(k)];
    return value_;
}

std::string Datum::describe_entry(Eigen::Index k) const {
    if (kind_ == Kind::per_particle) return "value " + std::to_string(k) + " (" + num(values_[k]) + ")";
    if (kind_ == Kind::table)
        return "table entry " + std::to_string(k) + " (t = " + num(times_[static_cast<size_t>(k)]) + ", value = " +
               num(table_values_[static_cast<size_t>(k)]) + ")";
    return "= " + num(value_);
}

Datum datum_from_array(const ArrayView& a, const std::string& what) {
    const auto& sh = a.shape;
    if (sh.empty() || (sh.size() == 1 && sh[0] == 1)) return Datum(a.data[0]);
    // Shape (0,): one value per particle of a patch that holds none (touching shells can leave
    // one); checked against the patch's size like any other per-particle array.
    if (sh.size() == 1 && sh[0] == 0) return Datum::per_particle(Eigen::VectorXd());
    if (sh.size() == 1 && sh[0] > 1) return Datum::per_particle(Eigen::Map<const Eigen::VectorXd>(a.data, sh[0]));
    if (sh.size() == 2 && sh[1] == 2 && sh[0] >= 1) {
        std::vector<std::pair<double, double>> pts;
        for (long k = 0; k < sh[0]; ++k) pts.emplace_back(a.data[2 * k], a.data[2 * k + 1]);
        return Datum::table(pts, what);
    }
    std::string s = "(";
    for (size_t d = 0; d < sh.size(); ++d) s += (d ? ", " : "") + std::to_string(sh[d]);
    throw std::invalid_argument(what + ": expected a number, one value per particle (shape (n,)) or a table of (time, value) "
                                "rows (shape (k, 2)), not an array of shape " + s + (sh.size() == 1 ? ",)" : ")"));
}

void check_datum(const Datum& d, const std::string& what, bool has_min, double min) {
    for (Eigen::Index k = 0; k < d.size(); ++k) {
        const double v = d.entry(k);
        if (!std::isfinite(v)) throw std::invalid_argument(what + " " + d.describe_entry(k) + " is non-finite");
        if (has_min && v < min) throw std::invalid_argument(what + " " + d.describe_entry(k) + " must be >= " + num(min));
    }
}

}  // namespace sphheat
