#include "sphheat/physics/material.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sphheat {

namespace {

std::string shape_str(const std::vector<long>& shape) {
    std::ostringstream s;
    s << "(";
    for (size_t k = 0; k < shape.size(); ++k) s << (k ? ", " : "") << shape[k];
    if (shape.size() == 1) s << ",";
    s << ")";
    return s.str();
}

void check_entry(double v, const std::string& what, long at, bool positive) {
    if (!std::isfinite(v) || (positive && !(v > 0.0))) {
        std::ostringstream s;
        s << what << " must be finite" << (positive ? " and positive" : "") << "; entry " << at << " is " << v;
        throw std::invalid_argument(s.str());
    }
}

}  // namespace

Material Material::unit(int n) {
    return {Eigen::VectorXd::Ones(n), Eigen::VectorXd::Ones(n), Points::Ones(n, 3)};
}

long ArrayView::size() const {
    long s = 1;
    for (long d : shape) s *= d;
    return s;
}

Eigen::VectorXd broadcast_scalar(const ArrayView& v, int n, const std::string& what, bool positive) {
    Eigen::VectorXd out(n);
    if (v.size() == 1 && v.shape.size() <= 1) {
        check_entry(v.data[0], what, 0, positive);
        out.setConstant(v.data[0]);
    } else if (v.shape.size() == 1 && v.shape[0] == n) {
        for (long i = 0; i < n; ++i) check_entry(v.data[i], what, i, positive);
        out = Eigen::Map<const Eigen::VectorXd>(v.data, n);
    } else {
        throw std::invalid_argument(what + " has shape " + shape_str(v.shape) + "; expected a scalar or (" +
                                    std::to_string(n) + ",), one value per particle");
    }
    return out;
}

Points broadcast_conductivity(const ArrayView& v, int n) {
    const std::string what = "conductivity";
    Points out(n, 3);
    for (long k = 0; k < v.size(); ++k) check_entry(v.data[k], what, k, true);
    if (v.size() == 1 && v.shape.size() <= 1) {
        out.setConstant(v.data[0]);
    } else if (v.shape.size() == 1 && v.shape[0] == 3) {
        for (int i = 0; i < n; ++i) out.row(i) = Eigen::Map<const Eigen::RowVector3d>(v.data);
    } else if (v.shape.size() == 1 && v.shape[0] == n) {
        for (int i = 0; i < n; ++i) out.row(i).setConstant(v.data[i]);
    } else if (v.shape.size() == 2 && v.shape[0] == n && v.shape[1] == 3) {
        out = Eigen::Map<const Points>(v.data, n, 3);
    } else {
        throw std::invalid_argument("conductivity has shape " + shape_str(v.shape) +
                                    "; expected a scalar, (3,) per axis, (" + std::to_string(n) + ",) or (" +
                                    std::to_string(n) + ", 3) per particle");
    }
    return out;
}

}  // namespace sphheat
