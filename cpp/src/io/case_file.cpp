#include "sphheat/io/case_file.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

namespace sphheat {

namespace {

// Reads one TOML table, remembering which keys were used, so that unknown keys can be reported
// with their line.
class TableReader {
public:
    TableReader(const std::string& path, const toml::table& t, std::string name)
        : path_(path), t_(t), name_(std::move(name)) {}

    [[noreturn]] void fail(const toml::node* at, const std::string& key, const std::string& msg) const {
        const int line = at ? static_cast<int>(at->source().begin.line) : static_cast<int>(t_.source().begin.line);
        throw std::invalid_argument(path_ + ":" + std::to_string(line) + ": " + qualified(key) + ": " + msg);
    }
    std::string qualified(const std::string& key) const { return name_.empty() ? key : name_ + "." + key; }
    int line_of(const std::string& key) const {
        const toml::node* n = t_.get(key);
        return n ? static_cast<int>(n->source().begin.line) : static_cast<int>(t_.source().begin.line);
    }

    const toml::node* get(const std::string& key) {
        used_.insert(key);
        return t_.get(key);
    }
    bool has(const std::string& key) const { return t_.contains(key); }

    double number(const std::string& key, double fallback, bool required = false) {
        const toml::node* n = get(key);
        if (!n) {
            if (required) fail(nullptr, key, "required key is missing");
            return fallback;
        }
        if (!n->is_number()) fail(n, key, std::string("expected a number, found ") + type_name(*n));
        const double v = n->value<double>().value();
        if (!std::isfinite(v)) fail(n, key, "must be finite");
        return v;
    }
    double positive(const std::string& key, double fallback, bool required = false) {
        const double v = number(key, fallback, required);
        if (has(key) && !(v > 0.0)) fail(get(key), key, "must be > 0, is " + fmt(v));
        return v;
    }
    std::string string(const std::string& key, const std::string& fallback, bool required = false) {
        const toml::node* n = get(key);
        if (!n) {
            if (required) fail(nullptr, key, "required key is missing");
            return fallback;
        }
        if (!n->is_string()) fail(n, key, std::string("expected a string, found ") + type_name(*n));
        return n->value<std::string>().value();
    }
    bool boolean(const std::string& key, bool fallback) {
        const toml::node* n = get(key);
        if (!n) return fallback;
        if (!n->is_boolean()) fail(n, key, std::string("expected true or false, found ") + type_name(*n));
        return n->value<bool>().value();
    }
    Eigen::Vector3d vec3(const toml::node* n, const std::string& key) const {
        const toml::array* a = n->as_array();
        if (!a || a->size() != 3) fail(n, key, "expected an array of 3 numbers");
        Eigen::Vector3d v;
        for (size_t k = 0; k < 3; ++k) {
            const toml::node& e = *a->get(k);
            if (!e.is_number()) fail(&e, key, "expected an array of 3 numbers");
            v[static_cast<Eigen::Index>(k)] = e.value<double>().value();
        }
        if (!v.allFinite()) fail(n, key, "must be finite");
        return v;
    }
    Eigen::Vector3d vec3(const std::string& key, const Eigen::Vector3d& fallback) {
        const toml::node* n = get(key);
        return n ? vec3(n, key) : fallback;
    }
    std::vector<std::string> strings(const std::string& key) {
        const toml::node* n = get(key);
        if (!n) fail(nullptr, key, "required key is missing");
        if (n->is_string()) return {n->value<std::string>().value()};
        const toml::array* a = n->as_array();
        if (!a || a->empty()) fail(n, key, "expected a string or a non-empty array of strings");
        std::vector<std::string> out;
        for (const auto& e : *a) {
            if (!e.is_string()) fail(&e, key, "expected a string or a non-empty array of strings");
            out.push_back(e.value<std::string>().value());
        }
        return out;
    }
    // Reports the first key of this table that no accessor asked for.
    void finish() const {
        for (const auto& [k, v] : t_) {
            if (!used_.count(std::string(k.str()))) {
                throw std::invalid_argument(path_ + ":" + std::to_string(k.source().begin.line) + ": unknown key '" +
                                            qualified(std::string(k.str())) + "'");
            }
        }
    }
    static std::string fmt(double v) {
        std::ostringstream s;
        s << v;
        return s.str();
    }
    static const char* type_name(const toml::node& n) {
        if (n.is_string()) return "a string";
        if (n.is_boolean()) return "a boolean";
        if (n.is_array()) return "an array";
        if (n.is_table()) return "a table";
        if (n.is_number()) return "a number";
        return "a date or time";
    }

private:
    const std::string& path_;
    const toml::table& t_;
    std::string name_;
    std::set<std::string> used_;
};

const toml::table& subtable(TableReader& root, const std::string& path, const std::string& name, bool required) {
    static const toml::table empty;
    const toml::node* n = root.get(name);
    if (!n) {
        if (required) throw std::invalid_argument(path + ":1: required table [" + name + "] is missing");
        return empty;
    }
    if (!n->is_table()) root.fail(n, name, "expected a table [" + name + "]");
    return *n->as_table();
}

}  // namespace

CaseFile parse_case_file(const std::string& path) {
    CaseFile cf;
    cf.path = path;
    {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw std::invalid_argument(path + ": cannot read the case file");
        std::ostringstream s;
        s << in.rdbuf();
        cf.text = s.str();
    }
    toml::table top;
    try {
        top = toml::parse(cf.text, path);
    } catch (const toml::parse_error& e) {
        throw std::invalid_argument(path + ":" + std::to_string(e.source().begin.line) + ": TOML syntax error: " +
                                    std::string(e.description()));
    }
    TableReader root(path, top, "");

    {
        TableReader g(path, subtable(root, path, "geometry", true), "geometry");
        cf.geometry = g.string("type", "box");
        if (cf.geometry == "box") {
            cf.lower = g.vec3("lower", cf.lower);
            cf.upper = g.vec3("upper", cf.upper);
            cf.dx = g.positive("dx", 0.0, true);
            const std::string v = g.string("volumes", "uniform");
            if (v != "uniform" && v != "trapezoid") g.fail(g.get("volumes"), "volumes", "expected \"uniform\" or \"trapezoid\", found \"" + v + "\"");
            cf.volumes = box_volumes_from_string(v);
        } else if (cf.geometry == "particles") {
            cf.particles_file = g.string("particles", "", true);
            cf.boundary_file = g.string("boundary", "");
        } else if (cf.geometry == "surface") {
            cf.surface_file = g.string("file", "", true);
            cf.dx = g.positive("dx", 0.0, true);
            cf.feature_angle = g.positive("feature_angle", 30.0);
            if (cf.feature_angle >= 180.0) g.fail(g.get("feature_angle"), "feature_angle", "must be below 180 degrees");
            cf.surface_scale = g.positive("scale", 1.0);
        } else {
            g.fail(g.get("type"), "type", "expected \"box\", \"particles\" or \"surface\", found \"" + cf.geometry + "\"");
        }
        g.finish();
    }
    {
        TableReader m(path, subtable(root, path, "method", false), "method");
        cf.h = m.positive("h", 0.0);
        cf.h_over_dx = m.positive("h_over_dx", 1.5);
        if (cf.geometry == "particles" && cf.h == 0.0) m.fail(nullptr, "h", "required for geometry type \"particles\"");
        const std::string t = m.string("type_ii", "known");
        if (t != "known" && t != "all") m.fail(m.get("type_ii"), "type_ii", "expected \"known\" or \"all\", found \"" + t + "\"");
        cf.type_ii = type_ii_neighbours_from_string(t);
        cf.scheme = m.string("scheme", "positive");
        if (cf.scheme != "positive" && cf.scheme != "paper" && cf.scheme != "damped")
            m.fail(m.get("scheme"), "scheme",
                   "expected \"positive\", \"paper\" or \"damped\", found \"" + cf.scheme + "\"");
        cf.damping = m.number("damping", 0.005);
        if (cf.damping < 0.0) m.fail(m.get("damping"), "damping", "must be >= 0");
        m.finish();
    }
    {
        TableReader m(path, subtable(root, path, "material", false), "material");
        cf.rho = m.positive("rho", 1.0);
        cf.c = m.positive("c", 1.0);
        const toml::node* k = m.get("conductivity");
        if (k && k->is_number()) {
            cf.conductivity.setConstant(m.positive("conductivity", 1.0));
        } else if (k) {
            cf.conductivity = m.vec3(k, "conductivity");
            if ((cf.conductivity.array() <= 0.0).any()) m.fail(k, "conductivity", "every component must be > 0");
        }
        m.finish();
    }
    {
        TableReader m(path, subtable(root, path, "initial", false), "initial");
        cf.initial_temperature = m.number("temperature", 0.0);
        m.finish();
    }
    {
        TableReader m(path, subtable(root, path, "source", false), "source");
        cf.source = m.number("Q", 0.0);
        m.finish();
    }
    if (const toml::node* b = root.get("boundary")) {
        const toml::array* arr = b->as_array();
        if (!arr) root.fail(b, "boundary", "expected [[boundary]] entries");
        for (const auto& e : *arr) {
            if (!e.is_table()) root.fail(&e, "boundary", "expected [[boundary]] entries");
            TableReader r(path, *e.as_table(), "boundary");
            BoundarySpec spec;
            spec.line = static_cast<int>(e.source().begin.line);
            spec.patches = r.strings("patches");
            const std::string kind = r.string("kind", "", true);
            if (kind == "temperature") {
                spec.bc = BoundaryCondition::temperature(r.number("value", 0.0, true));
            } else if (kind == "flux") {
                spec.bc = BoundaryCondition::flux(r.number("q", 0.0, true));
            } else if (kind == "convection") {
                const double alpha = r.number("alpha", 0.0, true);
                if (alpha < 0.0) r.fail(r.get("alpha"), "alpha", "must be >= 0");
                spec.bc = BoundaryCondition::convection(alpha, r.number("ambient", 0.0, true));
            } else {
                r.fail(r.get("kind"), "kind", "expected \"temperature\", \"flux\" or \"convection\", found \"" + kind + "\"");
            }
            r.finish();
            cf.boundaries.push_back(spec);
        }
    }
    {
        TableReader t(path, subtable(root, path, "time", true), "time");
        cf.t_end = t.positive("t_end", 0.0, true);
        cf.dt = t.positive("dt", 0.0, true);
        t.finish();
    }
    {
        TableReader o(path, subtable(root, path, "output", false), "output");
        const double every = o.number("every", 0.0);
        if (every < 0.0 || every != std::floor(every)) o.fail(o.get("every"), "every", "expected a whole number of steps >= 0");
        cf.every = static_cast<long>(every);
        if (const toml::node* n = o.get("times")) {
            const toml::array* a = n->as_array();
            if (!a) o.fail(n, "times", "expected an array of numbers");
            for (const auto& e : *a) {
                if (!e.is_number()) o.fail(&e, "times", "expected an array of numbers");
                const double v = e.value<double>().value();
                if (!(v >= 0.0) || !std::isfinite(v)) o.fail(&e, "times", "times must be finite and >= 0");
                cf.times.push_back(v);
            }
        }
        if (const toml::node* n = o.get("probes")) {
            cf.probes_line = static_cast<int>(n->source().begin.line);
            const toml::array* a = n->as_array();
            if (!a) o.fail(n, "probes", "expected an array of [x, y, z] points");
            for (const auto& e : *a) cf.probes.push_back(o.vec3(&e, "probes"));
        }
        cf.exact = o.string("exact", "none");
        cf.exact_line = o.line_of("exact");
        if (cf.exact != "none" && cf.exact != "paper_r" && cf.exact != "paper_n")
            o.fail(o.get("exact"), "exact", "expected \"none\", \"paper_r\" or \"paper_n\", found \"" + cf.exact + "\"");
        cf.fields = o.boolean("fields", true);
        o.finish();
    }
    root.finish();
    return cf;
}

}  // namespace sphheat
