#pragma once
/// \file datum.hpp
/// One boundary or source datum: a constant, one value per particle, or a piecewise-linear table
/// in time.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace sphheat {

/// A value that is a constant, varies in space (one value per particle, in an order the owner
/// documents) or varies in time (a piecewise-linear table (t_k, v_k), t strictly increasing, held
/// at v_0 before t_0 and at the last value after the last time). Units are those of the quantity.
class Datum {
public:
    enum class Kind { constant, per_particle, table };

    /// A constant (implicit, so a double converts).
    Datum(double value = 0.0) : value_(value) {}  // NOLINT(google-explicit-constructor)
    /// One value per particle (the owner checks the length and defines the order).
    static Datum per_particle(Eigen::VectorXd values);
    /// A table of (time, value) pairs.
    /// \throws std::invalid_argument for no pair, a non-finite entry or times not strictly
    /// increasing, naming the entry (its index from 0) and `what`.
    static Datum table(const std::vector<std::pair<double, double>>& points, const std::string& what = "table");

    Kind kind() const { return kind_; }
    bool varies_in_time() const { return kind_ == Kind::table; }
    /// \returns the value at `time` for the particle at position `index` of the per-particle
    /// order (index ignored unless per_particle). Tables interpolate linearly in time.
    double at(double time, Eigen::Index index) const {
        if (kind_ == Kind::constant) return value_;
        if (kind_ == Kind::per_particle) return values_[index];
        return interpolate(time);
    }
    /// \returns the constant value (kind constant).
    double constant() const { return value_; }
    /// \returns the per-particle values (kind per_particle; empty otherwise).
    const Eigen::VectorXd& values() const { return values_; }
    /// \returns the table times and values (kind table; empty otherwise).
    const std::vector<double>& times() const { return times_; }
    const std::vector<double>& table_values() const { return table_values_; }
    /// \returns the number of values (1, the per-particle count, or the table length).
    Eigen::Index size() const;
    /// \returns value k of the datum (k < size()).
    double entry(Eigen::Index k) const;
    /// \returns a description of entry k for messages: "= 2", "value 3 (2)" or
    /// "table entry 3 (t = 1, value = 2)".
    std::string describe_entry(Eigen::Index k) const;

    bool operator==(const Datum& o) const {
        return kind_ == o.kind_ && value_ == o.value_ && values_.size() == o.values_.size() &&
               (values_.size() == 0 || values_ == o.values_) && times_ == o.times_ && table_values_ == o.table_values_;
    }

private:
    double interpolate(double time) const;

    Kind kind_ = Kind::constant;
    double value_ = 0.0;
    Eigen::VectorXd values_;
    std::vector<double> times_, table_values_;
};

struct ArrayView;  // material.hpp

/// \returns the datum an array describes: shape () or (1,) a constant, (k,) per-particle values
/// (k = 0 too: a patch without particles),
/// (k, 2) a table of (time, value) rows (checked as Datum::table).
/// \throws std::invalid_argument naming `what` for another shape.
Datum datum_from_array(const ArrayView& a, const std::string& what);

/// Throws std::invalid_argument "WHAT ENTRY is non-finite" (or "must be >= min" when `has_min` and
/// an entry lies below min), naming `what` and the entry (describe_entry).
void check_datum(const Datum& d, const std::string& what, bool has_min = false, double min = 0.0);

}  // namespace sphheat
