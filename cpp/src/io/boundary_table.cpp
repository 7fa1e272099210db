#include "sphheat/io/boundary_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <sstream>

#include "sphheat/geometry/particles.hpp"

namespace sphheat {

namespace {

// 17 digits (a double read back exactly); JSON has no NaN or infinity: null.
std::string num(double v) { return std::isfinite(v) ? format_number(v, 17) : std::string("null"); }

std::string json_text(const std::string& s) {
    std::string out = "\"";
    for (char ch : s) {
        if (ch == '"' || ch == '\\') {
            out += '\\';
            out += ch;
        } else if (static_cast<unsigned char>(ch) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", ch);
            out += buf;
        } else {
            out += ch;
        }
    }
    return out + "\"";
}

// A patch name as a CSV cell: quoted where it holds a comma or a quote.
std::string csv_cell(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string out = "\"";
    for (char ch : s) {
        if (ch == '"') out += '"';
        out += ch;
    }
    return out + "\"";
}

}  // namespace

BoundaryTable::BoundaryTable(Solver& s, bool rates) {
    const ParticleSet& cloud = s.particles();
    patches_ = cloud.patch_names();
    for (const std::string& p : patches_) members_.push_back(s.patch_particles(p));
    if (s.options().scheme != Scheme::positive) {
        unavailable_ = "scheme '" + to_string(s.options().scheme) +
                       "' has no boundary areas or conserved volumes (only the positive scheme has): boundaries.csv gives the "
                       "patch temperatures only";
        return;
    }
    if (!rates) {
        unavailable_ = "output.heat_rates = false (the conserved volumes, which the rates need, were not solved): boundaries.csv "
                       "gives the patch temperatures only";
        return;
    }
    try {
        const Eigen::VectorXd& a = s.boundary_areas();
        areas_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(patches_.size()));
        const auto& patch = cloud.member_patch();
        for (size_t k = 0; k < patch.size(); ++k) areas_[patch[k]] += a[static_cast<Eigen::Index>(k)];
    } catch (const std::exception& e) {
        areas_ = Eigen::VectorXd();
        unavailable_ = std::string("the conserved volumes could not be found (") + e.what() +
                       "): boundaries.csv gives the patch temperatures only";
    }
}

std::string BoundaryTable::header() const {
    std::ostringstream h;
    h << "# sphheat boundaries: per output time and patch";
    if (has_rates())
        h << ", heat_rate_W = heat into the body through the patch (W; > 0 heats the body, the positive scheme's own boundary "
             "terms, Solver::boundary_heat_rate), area_m2 = the patch's area in the scheme's balance (sum of its boundary areas "
             "a_k, m^2)";
    h << ", T_min / T_mean / T_max = temperature of the patch's particles (the mean unweighted)\n";
    if (!has_rates()) h << "# no heat rates: " << unavailable_ << "\n";
    h << (has_rates() ? "t,patch,heat_rate_W,area_m2,T_min,T_mean,T_max\n" : "t,patch,T_min,T_mean,T_max\n");
    return h.str();
}

std::string BoundaryTable::rows(Solver& s, double t) const {
    Eigen::VectorXd rate;
    if (has_rates()) rate = s.boundary_heat_rate(patches_).rate;
    const Eigen::VectorXd& temp = s.temperature();
    std::string out;
    for (size_t p = 0; p < patches_.size(); ++p) {
        double lo = std::numeric_limits<double>::quiet_NaN(), hi = lo, mean = lo;
        if (!members_[p].empty()) {
            lo = std::numeric_limits<double>::infinity();
            hi = -lo;
            double sum = 0.0;
            for (int i : members_[p]) {
                lo = std::min(lo, temp[i]);
                hi = std::max(hi, temp[i]);
                sum += temp[i];
            }
            mean = sum / static_cast<double>(members_[p].size());
        }
        out += format_number(t, 17) + "," + csv_cell(patches_[p]);
        if (has_rates())
            out += "," + format_number(rate[static_cast<Eigen::Index>(p)], 17) + "," + format_number(areas_[static_cast<Eigen::Index>(p)], 17);
        out += "," + format_number(lo, 17) + "," + format_number(mean, 17) + "," + format_number(hi, 17) + "\n";
    }
    return out;
}

HeatBalance::HeatBalance(const BoundaryTable& table, const Datum& source, const std::string& integrator, double theta)
    : available_(table.has_rates()), unavailable_(table.unavailable()), source_(source) {
    if (integrator == "euler") {
        weight_ = 0.0;
        rule_ = "left point per step (forward Euler's own rule: exact)";
    } else if (integrator == "theta") {
        weight_ = theta;
        rule_ = "theta-weighted ends per step (the theta method's own rule: exact to the linear solver's tolerance)";
    } else {
        weight_ = 0.5;
        rule_ = "trapezoidal per step (second order in dt; " + integrator + " weighs its stages otherwise)";
    }
}

double HeatBalance::sources(Solver& s) const {
    const Eigen::VectorXd& y = s.conserved_volumes();
    double q = 0.0;
    for (Eigen::Index i = 0; i < y.size(); ++i) q += y[i] * source_.at(s.time(), i);
    return q;
}

double HeatBalance::conserved_heat_content(Solver& s) {
    const Eigen::VectorXd& y = s.conserved_volumes();
    const Material& m = s.material();
    const Eigen::VectorXd& t = s.temperature();
    double h = 0.0;
    for (Eigen::Index i = 0; i < y.size(); ++i) h += y[i] * m.rho[i] * m.c[i] * t[i];
    return h;
}

void HeatBalance::start(Solver& s) {
    if (!available_) return;
    t0_ = t_ = s.time();
    h0_ = conserved_heat_content(s);
    plain0_ = s.heat_content();
    last_ = sources(s) + s.boundary_heat_rate({"all"}).total;
    integral_ = 0.0;
    steps_ = 0;
}

void HeatBalance::after_step(Solver& s) {
    if (!available_) return;
    const double now = sources(s) + s.boundary_heat_rate({"all"}).total;
    integral_ += (s.time() - t_) * ((1.0 - weight_) * last_ + weight_ * now);
    last_ = now;
    t_ = s.time();
    ++steps_;
}

std::string HeatBalance::json(Solver& s) const {
    if (!available_) return "{\"available\": false, \"reason\": " + json_text(unavailable_) + "}";
    const double h1 = conserved_heat_content(s), q = sources(s), b = s.boundary_heat_rate({"all"}).total;
    const double change = h1 - h0_;
    std::ostringstream j;
    j << "{\"available\": true, \"weights\": \"conserved_volumes\", \"t_start\": " << num(t0_) << ", \"t_end\": " << num(t_)
      << ", \"steps\": " << steps_ << ", \"quadrature\": " << json_text(rule_) << ",\n    \"heat_in_J\": " << num(integral_)
      << ", \"conserved_heat_change_J\": " << num(change) << ", \"difference_J\": " << num(integral_ - change)
      << ",\n    \"conserved_heat_content_J\": {\"start\": " << num(h0_) << ", \"end\": " << num(h1) << "}"
      << ", \"heat_content_change_J\": " << num(s.heat_content() - plain0_)
      << ",\n    \"at_end\": {\"sources_W\": " << num(q) << ", \"boundaries_W\": " << num(b) << ", \"net_heat_input_W\": " << num(q + b)
      << "}}";
    return j.str();
}

std::string HeatBalance::steady_json(const BoundaryTable& table, Solver& s, const SteadyReport& report, const Datum& source) {
    if (!table.has_rates()) return "{\"available\": false, \"reason\": " + json_text(table.unavailable()) + "}";
    if (!report.balance_unavailable.empty())
        return "{\"available\": false, \"reason\": " + json_text("the steady solve gave no balance: " + report.balance_unavailable) + "}";
    const HeatBalance hb(table, source, "euler", 0.0);
    const double q = hb.sources(s), b = s.boundary_heat_rate({"all"}).total;
    std::ostringstream j;
    j << "{\"available\": true, \"weights\": \"conserved_volumes\", \"t\": " << num(s.time()) << ", \"sources_W\": " << num(q)
      << ", \"boundaries_W\": " << num(b) << ", \"net_heat_input_W\": " << num(report.net_heat_input)
      << ", \"conserved_heat_rate_W\": " << num(report.heat_balance) << "}";
    return j.str();
}

}  // namespace sphheat
