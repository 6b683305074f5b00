// Model files (TOML) -> Model definition -> MechanicalSystem at given parameter values.

#include <dlfcn.h>
#include <toml++/toml.h>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/Polynomials>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include "expression.hpp"
#include "matrix_files.hpp"
#include "whirl/model.hpp"
#include "whirl/sparse_system.hpp"

namespace whirl {

using detail::Expression;

namespace {

enum class Matrix { Stiffness, Damping };

struct MatrixEntry {
  Matrix matrix;
  Eigen::Index row, col;
  Expression value;
  double sign;
  int line;
};

struct RodDef {
  Expression stiffness;
  std::vector<std::pair<Eigen::Index, Expression>> elongation;
  int line;
};

struct LoadDef {
  Eigen::Index dof;
  Expression value;
  int line;
};

struct ContactDef {
  std::string name;
  int line = 0;
  Expression inner_radius, outer_radius, friction, unilateral;
  std::vector<Expression> law;
  Eigen::Index xs = -1, ths = -1, pss = -1, phis = -1, xr = -1, thr = -1, psr = -1;
};

/// [matrices]: the linear part from files (docs/fe-models.md); its DOFs are the model's
/// first `dofs` (the typed [[dofs]] follow).
struct MatrixDef {
  bool present = false;
  int line = 0;
  SparseMatrix mass, stiffness, damping, friction_stiffness;  // damping, friction_stiffness: empty if not given
  Eigen::VectorXd load;                                       // per unit load_scale; empty if not given
  std::vector<detail::DofLabel> labels;                       // node.direction per row
  bool rayleigh = false;
  Expression alpha, beta, friction, load_scale;
};

/// [[contact_pairs]]: contact on a meshed interface; per pair the gap g = a . q (a = wa_j n
/// on the nodes a_j of body a, -w_i n on the nodes b_i of body b: one node of weight 1, or a
/// face's nodes with their shape-function weights) and the force area N(g) (normal + mu
/// friction).
struct PairContactDef {
  std::string name;
  int line = 0;
  std::vector<Expression> law;
  Expression friction, unilateral;
  struct Pair {
    double area = 0.0;
    SparseVector gap, normal, friction;  // a; -a; wa_j t on the nodes a_j and -w_i t on the nodes b_i
  };
  std::vector<Pair> pairs;
};

struct SpringLawDef {
  std::string name;
  int line = 0;
  Eigen::Index i = -1, j = -1;
  std::vector<Expression> law;
  Expression unilateral;
};

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

/// Optimal string alignment distance (Levenshtein with adjacent transpositions): "dampign" -> "damping" is 1.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

}  // namespace

struct Model::Definition {
  std::string name, description, origin;
  std::uint64_t source_hash = 0;  // FNV-1a 64 of the model text
  std::vector<Parameter> parameters;  // base then derived (metadata; values live in Model)
  std::size_t base_count = 0;
  std::vector<std::size_t> derived_order;  // indices into parameters, dependencies first
  std::vector<Expression> derived_expressions;  // parallel to parameters[base_count..]
  std::vector<Dof> dofs;
  std::vector<Expression> inertia;
  std::vector<int> dof_lines;
  std::vector<MatrixEntry> entries;
  std::vector<RodDef> rods;
  std::vector<LoadDef> loads;
  std::vector<ContactDef> contacts;
  std::vector<SpringLawDef> springs;
  MatrixDef matrices;
  std::vector<PairContactDef> pair_contacts;

  [[nodiscard]] int symbol(std::string_view n) const {
    for (std::size_t i = 0; i < parameters.size(); ++i)
      if (parameters[i].name == n) return static_cast<int>(i);
    return -1;
  }
};

namespace {

// ---------------------------------------------------------------- parsing helpers

class Reader {
 public:
  explicit Reader(Model::Definition& def) : def_(def) {}

  [[noreturn]] void fail(const toml::node* node, const std::string& what) const {
    std::ostringstream os;
    os << def_.origin;
    if (node && node->source().begin.line > 0) os << ':' << node->source().begin.line;
    os << ": " << what;
    throw ModelError(os.str());
  }

  std::string string_field(const toml::table& t, std::string_view key, const std::string& where,
                           bool required = true, std::string fallback = {}) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (required) fail(&t, where + ": missing key '" + std::string(key) + "'");
      return fallback;
    }
    if (!n->is_string()) fail(n, where + ": '" + std::string(key) + "' must be a string");
    return std::string(*n->value<std::string>());
  }

  /// A number, or a string holding an expression of the parameters.
  Expression expression(const toml::node* n, const std::string& where) const {
    if (!n) fail(nullptr, where + ": missing value");
    if (auto v = n->value<double>(); v && !n->is_string()) return Expression::constant(*v);
    if (n->is_string()) {
      try {
        return Expression::compile(*n->value<std::string>(), [&](std::string_view s) { return def_.symbol(s); });
      } catch (const std::invalid_argument& e) {
        fail(n, where + ": " + e.what());
      }
    }
    fail(n, where + ": expected a number or an expression string");
  }

  Expression expression_field(const toml::table& t, std::string_view key, const std::string& where) const {
    const toml::node* n = t.get(key);
    if (!n) fail(&t, where + ": missing key '" + std::string(key) + "'");
    return expression(n, where + " '" + std::string(key) + "'");
  }

  Eigen::Index dof(const toml::node* n, const std::string& where) const {
    if (!n || !n->is_string()) fail(n, where + ": expected a DOF name");
    const std::string name(*n->value<std::string>());
    for (std::size_t i = 0; i < def_.dofs.size(); ++i)
      if (def_.dofs[i].name == name) return static_cast<Eigen::Index>(i);
    std::string list;
    for (const auto& d : def_.dofs) list += (list.empty() ? "" : ", ") + d.name;
    fail(n, where + ": unknown DOF '" + name + "' (DOFs: " + list + ")");
  }

  /// "dofs = ["a"]" (to ground) or "dofs = ["a", "b"]" (between two DOFs).
  std::pair<Eigen::Index, Eigen::Index> dof_pair(const toml::table& t, const std::string& where,
                                                 bool allow_ground = true) const {
    const toml::array* a = t["dofs"].as_array();
    if (!a || a->empty() || a->size() > 2) fail(&t, where + ": 'dofs' must list one or two DOF names");
    if (!allow_ground && a->size() != 2) fail(&t, where + ": 'dofs' must list exactly two DOF names");
    const Eigen::Index i = dof(a->get(0), where);
    const Eigen::Index j = a->size() == 2 ? dof(a->get(1), where) : -1;
    if (i == j) fail(&t, where + ": the two DOFs must differ");
    return {i, j};
  }

  std::vector<Expression> law(const toml::table& t, const std::string& where) const {
    const toml::array* a = t["law"].as_array();
    if (!a || a->empty()) fail(&t, where + ": 'law' must be a non-empty array of coefficients of g, g^2, ...");
    std::vector<Expression> out;
    for (std::size_t k = 0; k < a->size(); ++k)
      out.push_back(expression(a->get(k), where + " law[" + std::to_string(k) + "]"));
    return out;
  }

  /// Every key of `t` is one of `known`, else "unknown key 'frition' in [[contact]]: did you mean
  /// 'friction'?" (the nearest known key, when it is within a third of the key's length plus one
  /// edit) or the list of known keys.
  void check_keys(const toml::table& t, const std::string& where, std::initializer_list<std::string_view> known,
                  std::string_view noun = "key") const {
    for (const auto& [key, node] : t) {
      const std::string_view k = key.str();
      if (std::find(known.begin(), known.end(), k) != known.end()) continue;
      const auto nearest = std::min_element(known.begin(), known.end(), [&](std::string_view a, std::string_view b) {
        return edit_distance(k, a) < edit_distance(k, b);
      });
      std::string what = "unknown " + std::string(noun) + " '" + std::string(k) + "' in " + where;
      if (edit_distance(k, *nearest) <= 1 + k.size() / 3) {
        what += ": did you mean '" + std::string(*nearest) + "'?";
      } else {
        std::string list;
        for (std::string_view n : known) list += (list.empty() ? "" : ", ") + std::string(n);
        what += " (known: " + list + ")";
      }
      fail(&node, what);
    }
  }

  Model::Definition& def_;
};

/// A file named by the model: relative paths are relative to the model file's folder.
std::filesystem::path beside(const Model::Definition& def, const std::string& file) {
  const std::filesystem::path p(file);
  return p.is_absolute() ? p : std::filesystem::path(def.origin).parent_path() / p;
}

/// [matrices]: M, K (and C or Rayleigh coefficients, a friction stiffness, a load vector) from
/// CalculiX or Matrix Market files; their rows become the model's first DOFs, named node.direction.
void parse_matrices(const Reader& rd, const toml::table& t, Model::Definition& def) {
  rd.check_keys(t, "[matrices]",
                {"format", "dofs", "mass", "stiffness", "damping", "rayleigh", "friction_stiffness", "friction", "load",
                 "load_scale"});
  MatrixDef& m = def.matrices;
  m.present = true;
  m.line = line_of(t);
  const std::string format = rd.string_field(t, "format", "[matrices]");
  if (format != "calculix" && format != "matrix-market")
    rd.fail(t.get("format"), "[matrices]: unknown format '" + format + "' (supported: calculix, matrix-market)");
  m.labels = detail::read_calculix_dofs(beside(def, rd.string_field(t, "dofs", "[matrices]")));
  const auto n = static_cast<Eigen::Index>(m.labels.size());
  auto matrix = [&](std::string_view key) {
    const auto file = beside(def, rd.string_field(t, key, "[matrices]"));
    SparseMatrix a = format == "calculix" ? detail::read_calculix_matrix(file, n) : detail::read_matrix_market(file);
    if (a.rows() != n || a.cols() != n)
      rd.fail(t.get(key), "[matrices] " + std::string(key) + ": " + std::to_string(a.rows()) + " x " +
                              std::to_string(a.cols()) + ", the DOF file has " + std::to_string(n) + " rows");
    return a;
  };
  m.mass = matrix("mass");
  // A mass matrix is symmetric, and every path takes it so (the reduction's M-orthonormal
  // basis, its Lanczos). A `general` Matrix Market file that holds one triangle only would
  // otherwise be read as a different matrix.
  const double asymmetry = SparseMatrix(m.mass - SparseMatrix(m.mass.transpose())).cwiseAbs().sum();
  if (!(asymmetry <= 1e-12 * m.mass.cwiseAbs().sum()))
    rd.fail(t.get("mass"), "[matrices] mass: the matrix is not symmetric (the entry-wise sum of |M - M^T| is " +
                               std::to_string(asymmetry) + ", of |M| " + std::to_string(m.mass.cwiseAbs().sum()) +
                               "); a file with one triangle is 'symmetric' in Matrix Market (docs/fe-models.md)");
  m.stiffness = matrix("stiffness");
  if (t.get("damping") && t.get("rayleigh")) rd.fail(t.get("rayleigh"), "[matrices]: give 'damping' or 'rayleigh', not both");
  if (t.get("damping")) m.damping = matrix("damping");
  if (const toml::node* r = t.get("rayleigh")) {
    const toml::array* a = r->as_array();
    if (!a || a->size() != 2) rd.fail(r, "[matrices]: 'rayleigh' must be [alpha, beta] (C = alpha M + beta K)");
    m.rayleigh = true;
    m.alpha = rd.expression(a->get(0), "[matrices] rayleigh alpha");
    m.beta = rd.expression(a->get(1), "[matrices] rayleigh beta");
  }
  if (t.get("friction_stiffness") && !t.get("friction"))
    rd.fail(&t, "[matrices]: 'friction_stiffness' needs 'friction', the coefficient it is multiplied by (K = K0 + mu Kf)");
  if (t.get("friction_stiffness")) {
    m.friction_stiffness = matrix("friction_stiffness");
    m.friction = rd.expression_field(t, "friction", "[matrices]");
  }
  if (t.get("load")) {
    const auto file = beside(def, rd.string_field(t, "load", "[matrices]"));
    const SparseMatrix v = detail::read_matrix_market(file);
    if (v.rows() != n || v.cols() != 1)
      rd.fail(t.get("load"), "[matrices] load: " + std::to_string(v.rows()) + " x " + std::to_string(v.cols()) +
                                 ", expected a vector of the " + std::to_string(n) + " DOFs");
    m.load = Eigen::VectorXd(v.col(0));
  }
  m.load_scale = t.get("load_scale") ? rd.expression_field(t, "load_scale", "[matrices]") : Expression::constant(1.0);
  for (const auto& l : m.labels) {
    Dof d;
    d.name = std::to_string(l.node) + "." + std::to_string(l.direction);
    d.unit = l.direction <= 3 ? "m" : "rad";
    def.dofs.push_back(d);
    def.inertia.push_back(Expression::constant(0.0));  // in the mass matrix
    def.dof_lines.push_back(m.line);
  }
}

/// [[contact_pairs]]: the pairs of a CSV file, on the DOFs node.1-3 of [matrices] (a fixed
/// direction, absent from the DOF file, does not move).
void parse_contact_pairs(const Reader& rd, const toml::table& t, Model::Definition& def) {
  rd.check_keys(t, "[[contact_pairs]]", {"name", "file", "law", "friction", "unilateral"});
  if (!def.matrices.present) rd.fail(&t, "[[contact_pairs]] needs [matrices] (the pairs name its nodes)");
  PairContactDef c;
  c.name = rd.string_field(t, "name", "[[contact_pairs]]", false, "contact pairs");
  c.line = line_of(t);
  const std::string where = "contact_pairs '" + c.name + "'";
  c.law = rd.law(t, where);
  c.friction = t.get("friction") ? rd.expression_field(t, "friction", where) : Expression::constant(0.0);
  c.unilateral = t.get("unilateral") ? rd.expression_field(t, "unilateral", where) : Expression::constant(0.0);
  std::map<std::pair<long, int>, Eigen::Index> row;
  for (std::size_t i = 0; i < def.matrices.labels.size(); ++i)
    row[{def.matrices.labels[i].node, def.matrices.labels[i].direction}] = static_cast<Eigen::Index>(i);
  const auto file = beside(def, rd.string_field(t, "file", where));
  for (const auto& r : detail::read_contact_pairs(file)) {
    PairContactDef::Pair p;
    p.area = r.area;
    // the nodes of a with their weights, those of b with minus theirs: g = n . (sum_j wa_j u_aj - sum_i w_i u_bi)
    std::vector<std::pair<long, double>> nodes = r.a;
    for (const auto& [node, w] : r.b) nodes.emplace_back(node, -w);
    bool any = false;
    for (int d = 0; d < 3; ++d)
      for (const auto& [node, sign] : nodes) {
        const auto it = row.find({node, d + 1});
        if (it == row.end()) continue;
        any = true;
        if (r.normal[d] != 0.0 && sign != 0.0) {
          p.gap.emplace_back(it->second, sign * r.normal[d]);
          p.normal.emplace_back(it->second, -sign * r.normal[d]);
        }
        if (r.sliding[d] != 0.0 && sign != 0.0) p.friction.emplace_back(it->second, sign * r.sliding[d]);
      }
    if (!any) {
      std::string list;
      for (const auto& [node, w] : nodes) list += (list.empty() ? "" : ", ") + std::to_string(node);
      throw ModelError(file.string() + ":" + std::to_string(r.line) + ": the pair's nodes (" + list +
                       ") have no DOF in the [matrices] DOF file");
    }
    c.pairs.push_back(std::move(p));
  }
  def.pair_contacts.push_back(std::move(c));
}

/// [parameters]: every name registered first, so that expressions may refer to any of them.
void parse_parameters(const Reader& rd, const toml::table& root, Model::Definition& def) {
  const toml::table* params = root["parameters"].as_table();
  if (!params) rd.fail(&root, "missing [parameters] table");
  for (const auto& [key, node] : *params) {
    Parameter p;
    p.name = std::string(key.str());
    if (const toml::table* t = node.as_table()) {
      rd.check_keys(*t, "parameter '" + p.name + "'", {"value", "unit", "description"});
      const toml::node* v = t->get("value");
      if (!v || !v->is_number()) rd.fail(&node, "parameter '" + p.name + "': 'value' must be a number");
      p.value = *v->value<double>();
      p.unit = rd.string_field(*t, "unit", "parameter '" + p.name + "'", false);
      p.description = rd.string_field(*t, "description", "parameter '" + p.name + "'", false);
    } else if (node.is_number()) {
      p.value = *node.value<double>();
    } else {
      rd.fail(&node, "parameter '" + p.name + "': expected a number or { value = ..., unit = ..., description = ... }");
    }
    if (!std::isfinite(p.value)) rd.fail(&node, "parameter '" + p.name + "' is not finite");
    def.parameters.push_back(p);
  }
  def.base_count = def.parameters.size();
}

/// [derived]: the derived quantities, compiled, in a topological order (depth-first, with
/// cycle detection).
void parse_derived(const Reader& rd, const toml::table& root, Model::Definition& def) {
  std::vector<const toml::node*> derived_nodes;
  if (const toml::table* derived = root["derived"].as_table()) {
    for (const auto& [key, node] : *derived) {
      Parameter p;
      p.name = std::string(key.str());
      p.derived = true;
      if (def.symbol(p.name) >= 0) rd.fail(&node, "derived quantity '" + p.name + "' is also a parameter");
      if (const toml::table* t = node.as_table()) {
        rd.check_keys(*t, "derived '" + p.name + "'", {"expression", "unit", "description"});
        p.expression = rd.string_field(*t, "expression", "derived '" + p.name + "'");
        p.unit = rd.string_field(*t, "unit", "derived '" + p.name + "'", false);
        p.description = rd.string_field(*t, "description", "derived '" + p.name + "'", false);
      } else if (node.is_string()) {
        p.expression = *node.value<std::string>();
      } else {
        rd.fail(&node, "derived '" + p.name + "': expected an expression string or { expression = ... }");
      }
      def.parameters.push_back(p);
      derived_nodes.push_back(&node);
    }
  }
  for (std::size_t i = def.base_count; i < def.parameters.size(); ++i) {
    try {
      def.derived_expressions.push_back(Expression::compile(
          def.parameters[i].expression, [&](std::string_view s) { return def.symbol(s); }));
    } catch (const std::invalid_argument& e) {
      rd.fail(derived_nodes[i - def.base_count], "derived '" + def.parameters[i].name + "': " + e.what());
    }
  }
  // Topological order of the derived quantities (depth-first, cycle detection).
  {
    const std::size_t nd = def.derived_expressions.size();
    std::vector<int> state(nd, 0);
    std::function<void(std::size_t)> visit = [&](std::size_t k) {
      if (state[k] == 2) return;
      if (state[k] == 1)
        rd.fail(derived_nodes[k], "derived '" + def.parameters[def.base_count + k].name + "' depends on itself");
      state[k] = 1;
      for (int d : def.derived_expressions[k].dependencies())
        if (static_cast<std::size_t>(d) >= def.base_count) visit(static_cast<std::size_t>(d) - def.base_count);
      state[k] = 2;
      def.derived_order.push_back(k);
    };
    for (std::size_t k = 0; k < nd; ++k) visit(k);
  }
}

/// The degrees of freedom: those of [matrices] first, then the typed ones of `dofs`.
void parse_dofs(const Reader& rd, const toml::table& root, Model::Definition& def) {
  if (const toml::node* m = root.get("matrices")) {
    if (!m->as_table()) rd.fail(m, "'matrices' must be a table ([matrices])");
    parse_matrices(rd, *m->as_table(), def);
  }
  const toml::array* dofs = root["dofs"].as_array();
  if (root.get("dofs") && !dofs) rd.fail(root.get("dofs"), "'dofs' must be an array of tables");
  if ((!dofs || dofs->empty()) && !def.matrices.present) rd.fail(&root, "missing 'dofs' array");
  static const toml::array no_dofs;
  for (const toml::node& node : dofs ? *dofs : no_dofs) {
    const toml::table* t = node.as_table();
    if (!t) rd.fail(&node, "each entry of 'dofs' must be a table { name = ..., inertia = ... }");
    rd.check_keys(*t, "dofs", {"name", "inertia", "unit", "description"});
    Dof d;
    d.name = rd.string_field(*t, "name", "dof");
    for (const auto& other : def.dofs)
      if (other.name == d.name) rd.fail(&node, "duplicate DOF '" + d.name + "'");
    d.unit = rd.string_field(*t, "unit", "dof '" + d.name + "'", false, "m");
    d.description = rd.string_field(*t, "description", "dof '" + d.name + "'", false);
    def.inertia.push_back(rd.expression_field(*t, "inertia", "dof '" + d.name + "'"));
    def.dof_lines.push_back(static_cast<int>(node.source().begin.line));
    def.dofs.push_back(d);
  }
}

/// The tables of the array `key` ([[key]]), none if absent.
std::vector<const toml::table*> element_tables(const Reader& rd, const toml::table& root, std::string_view key) {
  std::vector<const toml::table*> out;
  if (const toml::node* n = root.get(key)) {
    const toml::array* a = n->as_array();
    if (!a) rd.fail(n, "'" + std::string(key) + "' must be an array of tables ([[" + std::string(key) + "]])");
    for (const toml::node& e : *a) {
      if (!e.as_table()) rd.fail(&e, "each '" + std::string(key) + "' entry must be a table");
      out.push_back(e.as_table());
    }
  }
  return out;
}

/// [[spring]]: linear spring and/or damper to ground or between two DOFs.
void parse_springs(const Reader& rd, const toml::table& root, Model::Definition& def) {
  for (const toml::table* t : element_tables(rd, root, "spring")) {
    const std::string where = "spring";
    rd.check_keys(*t, "[[spring]]", {"dofs", "stiffness", "damping"});
    auto [i, j] = rd.dof_pair(*t, where);
    bool any = false;
    for (auto [key, matrix] : {std::pair{"stiffness", Matrix::Stiffness}, std::pair{"damping", Matrix::Damping}}) {
      if (!t->get(key)) continue;
      any = true;
      const Expression e = rd.expression_field(*t, key, where);
      const int line = line_of(*t->get(key));
      def.entries.push_back({matrix, i, i, e, 1.0, line});
      if (j >= 0) {
        def.entries.push_back({matrix, j, j, e, 1.0, line});
        def.entries.push_back({matrix, i, j, e, -1.0, line});
        def.entries.push_back({matrix, j, i, e, -1.0, line});
      }
    }
    if (!any) rd.fail(t, where + ": give 'stiffness' and/or 'damping'");
  }
}

/// [[block]]: a 2 x 2 stiffness (and optionally damping) block on two DOFs; may be non-symmetric.
void parse_blocks(const Reader& rd, const toml::table& root, Model::Definition& def) {
  for (const toml::table* t : element_tables(rd, root, "block")) {
    const std::string where = "block";
    rd.check_keys(*t, "[[block]]", {"dofs", "stiffness", "damping"});
    auto [i, j] = rd.dof_pair(*t, where, false);
    bool any = false;
    for (auto [key, matrix] : {std::pair{"stiffness", Matrix::Stiffness}, std::pair{"damping", Matrix::Damping}}) {
      const toml::node* n = t->get(key);
      if (!n) continue;
      any = true;
      const toml::array* rows = n->as_array();
      if (!rows || rows->size() != 2) rd.fail(n, where + ": '" + std::string(key) + "' must be [[a, b], [c, d]]");
      const Eigen::Index idx[2] = {i, j};
      for (std::size_t r = 0; r < 2; ++r) {
        const toml::array* row = rows->get(r)->as_array();
        if (!row || row->size() != 2) rd.fail(n, where + ": '" + std::string(key) + "' must be [[a, b], [c, d]]");
        for (std::size_t c = 0; c < 2; ++c)
          def.entries.push_back({matrix, idx[r], idx[c], rd.expression(row->get(c), where + " " + std::string(key)),
                                 1.0, line_of(*row->get(c))});
      }
    }
    if (!any) rd.fail(t, where + ": give 'stiffness' and/or 'damping'");
  }
}

/// [[rod]]: linear rod K_rod g g^T, elongation delta = g . q (from a potential, symmetric).
void parse_rods(const Reader& rd, const toml::table& root, Model::Definition& def) {
  for (const toml::table* t : element_tables(rd, root, "rod")) {
    rd.check_keys(*t, "[[rod]]", {"stiffness", "elongation"});
    RodDef rod{rd.expression_field(*t, "stiffness", "rod"), {}, line_of(*t)};
    const toml::table* el = (*t)["elongation"].as_table();
    if (!el || el->empty()) rd.fail(t, "rod: 'elongation' must be a table { dof = coefficient, ... }");
    for (const auto& [key, node] : *el) {
      Eigen::Index k = -1;
      for (std::size_t d = 0; d < def.dofs.size(); ++d)
        if (def.dofs[d].name == key.str()) k = static_cast<Eigen::Index>(d);
      if (k < 0) rd.fail(&node, "rod elongation: unknown DOF '" + std::string(key.str()) + "'");
      rod.elongation.emplace_back(k, rd.expression(&node, "rod elongation '" + std::string(key.str()) + "'"));
    }
    def.rods.push_back(std::move(rod));
  }
}

/// [[load]]: static generalised force on one DOF.
void parse_loads(const Reader& rd, const toml::table& root, Model::Definition& def) {
  for (const toml::table* t : element_tables(rd, root, "load")) {
    rd.check_keys(*t, "[[load]]", {"dof", "value"});
    def.loads.push_back({rd.dof(t->get("dof"), "load"), rd.expression_field(*t, "value", "load"), line_of(*t)});
  }
}

/// [[contact]]: annular polynomial friction contact between a stator and a rotor body.
void parse_contacts(const Reader& rd, const toml::table& root, Model::Definition& def) {
  for (const toml::table* t : element_tables(rd, root, "contact")) {
    rd.check_keys(*t, "[[contact]]",
                  {"name", "type", "inner_radius", "outer_radius", "friction", "law", "unilateral", "stator", "rotor"});
    ContactDef c;
    c.name = rd.string_field(*t, "name", "contact", false, "contact");
    const std::string where = "contact '" + c.name + "'";
    c.line = line_of(*t);
    const std::string type = rd.string_field(*t, "type", where, false, "annular");
    if (type != "annular") rd.fail(t, where + ": unknown type '" + type + "' (supported: annular)");
    c.inner_radius = rd.expression_field(*t, "inner_radius", where);
    c.outer_radius = rd.expression_field(*t, "outer_radius", where);
    c.friction = t->get("friction") ? rd.expression_field(*t, "friction", where) : Expression::constant(0.0);
    c.unilateral = t->get("unilateral") ? rd.expression_field(*t, "unilateral", where) : Expression::constant(0.0);
    c.law = rd.law(*t, where);
    const toml::table* s = (*t)["stator"].as_table();
    const toml::table* r = (*t)["rotor"].as_table();
    if (!s || !r) rd.fail(t, where + ": needs 'stator' and 'rotor' tables naming the DOFs x, theta, psi (and phi on the stator)");
    rd.check_keys(*s, "[[contact]] stator", {"x", "theta", "psi", "phi"});
    rd.check_keys(*r, "[[contact]] rotor", {"x", "theta", "psi"});
    c.xs = rd.dof(s->get("x"), where + " stator.x");
    c.ths = rd.dof(s->get("theta"), where + " stator.theta");
    c.pss = rd.dof(s->get("psi"), where + " stator.psi");
    if (s->get("phi")) c.phis = rd.dof(s->get("phi"), where + " stator.phi");
    else if (t->get("friction")) rd.fail(t, where + ": friction needs the torsion DOF stator.phi");
    c.xr = rd.dof(r->get("x"), where + " rotor.x");
    c.thr = rd.dof(r->get("theta"), where + " rotor.theta");
    c.psr = rd.dof(r->get("psi"), where + " rotor.psi");
    def.contacts.push_back(std::move(c));
  }
}

/// [[polynomial_spring]]: restoring force N(g), g = q_i - q_j (or q_i to ground).
void parse_polynomial_springs(const Reader& rd, const toml::table& root, Model::Definition& def) {
  for (const toml::table* t : element_tables(rd, root, "polynomial_spring")) {
    rd.check_keys(*t, "[[polynomial_spring]]", {"name", "dofs", "law", "unilateral"});
    SpringLawDef s;
    s.name = rd.string_field(*t, "name", "polynomial_spring", false, "polynomial spring");
    s.line = line_of(*t);
    std::tie(s.i, s.j) = rd.dof_pair(*t, "polynomial_spring '" + s.name + "'");
    s.law = rd.law(*t, "polynomial_spring '" + s.name + "'");
    s.unilateral = t->get("unilateral") ? rd.expression_field(*t, "unilateral", "polynomial_spring '" + s.name + "'")
                                        : Expression::constant(0.0);
    def.springs.push_back(std::move(s));
  }
}

void parse_definition(const toml::table& root, Model::Definition& def) {
  Reader rd(def);
  rd.check_keys(root, "the model file",
                {"model", "parameters", "derived", "matrices", "dofs", "spring", "block", "rod", "load", "contact",
                 "contact_pairs", "polynomial_spring"},
                "section");
  if (const toml::table* m = root["model"].as_table()) {
    rd.check_keys(*m, "[model]", {"name", "description", "dofs"});
    def.name = rd.string_field(*m, "name", "[model]", false, def.name);
    def.description = rd.string_field(*m, "description", "[model]", false);
  }

  parse_parameters(rd, root, def);
  parse_derived(rd, root, def);
  parse_dofs(rd, root, def);
  parse_springs(rd, root, def);
  parse_blocks(rd, root, def);
  parse_rods(rd, root, def);
  parse_loads(rd, root, def);
  parse_contacts(rd, root, def);
  parse_polynomial_springs(rd, root, def);
  for (const toml::table* t : element_tables(rd, root, "contact_pairs")) parse_contact_pairs(rd, *t, def);
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Golub-Welsch).
std::pair<Eigen::VectorXd, Eigen::VectorXd> gauss_legendre(int n) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) {
    const double b = k / std::sqrt(4.0 * k * k - 1.0);
    J(k, k - 1) = J(k - 1, k) = b;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
  Eigen::VectorXd w = 2.0 * es.eigenvectors().row(0).transpose().array().square();
  return {es.eigenvalues(), w};
}

/// Real roots of N'(g) for N(g) = sum law[k-1] g^k (the companion-matrix roots of Eigen's PolynomialSolver).
std::vector<double> stationary_points(const std::vector<double>& law) {
  std::size_t degree = law.size();
  while (degree > 0 && law[degree - 1] == 0.0) --degree;
  if (degree < 2) return {};
  Eigen::VectorXd slope(static_cast<Eigen::Index>(degree));  // coefficients of g^0 .. g^(degree-1)
  for (std::size_t k = 1; k <= degree; ++k) slope[static_cast<Eigen::Index>(k - 1)] = static_cast<double>(k) * law[k - 1];
  Eigen::PolynomialSolver<double, Eigen::Dynamic> solver(slope);
  std::vector<double> roots;
  solver.realRoots(roots);
  return roots;
}

}  // namespace

// ---------------------------------------------------------------- Model

bool is_input_error(const std::exception& e) noexcept {
  return dynamic_cast<const ModelError*>(&e) != nullptr || dynamic_cast<const std::invalid_argument*>(&e) != nullptr;
}

std::uint64_t fnv1a_64(std::string_view bytes) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // the FNV-1a 64 offset basis
  for (unsigned char b : bytes) {
    h ^= b;
    h *= 0x100000001b3ULL;  // the FNV 64 prime
  }
  return h;
}

Model Model::from_string(const std::string& text, const std::string& origin) {
  auto def = std::make_shared<Definition>();
  def->origin = origin;
  def->source_hash = fnv1a_64(text);
  def->name = std::filesystem::path(origin).stem().string();
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << origin << ':' << e.source().begin.line << ':' << e.source().begin.column << ": " << e.description();
    throw ModelError(os.str());
  }
  parse_definition(root, *def);
  Model m;
  m.values_.resize(def->parameters.size());
  for (std::size_t i = 0; i < def->base_count; ++i) m.values_[i] = def->parameters[i].value;
  m.overridden_.assign(def->base_count, false);
  m.definition_ = std::move(def);
  m.update_derived();
  return m;
}

Model Model::from_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ModelError(path.string() + ": cannot open model file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return from_string(buffer.str(), path.string());
}

void Model::update_derived() {
  for (std::size_t k : definition_->derived_order)
    values_[definition_->base_count + k] = definition_->derived_expressions[k].evaluate(values_);
}

const std::string& Model::name() const { return definition_->name; }
const std::string& Model::description() const { return definition_->description; }
const std::string& Model::origin() const { return definition_->origin; }
const std::vector<Dof>& Model::dofs() const { return definition_->dofs; }
std::uint64_t Model::source_hash() const { return definition_->source_hash; }

std::vector<std::pair<std::string, double>> Model::overrides() const {
  std::vector<std::pair<std::string, double>> out;
  for (std::size_t i = 0; i < overridden_.size(); ++i)
    if (overridden_[i]) out.emplace_back(definition_->parameters[i].name, values_[i]);
  return out;
}

std::vector<Parameter> Model::parameters() const {
  std::vector<Parameter> out = definition_->parameters;
  for (std::size_t i = 0; i < out.size(); ++i) out[i].value = values_[i];
  return out;
}

bool Model::has_parameter(const std::string& name) const { return definition_->symbol(name) >= 0; }

double Model::parameter(const std::string& name) const {
  const int i = definition_->symbol(name);
  if (i < 0) {
    std::string list;
    for (const auto& p : definition_->parameters) list += (list.empty() ? "" : ", ") + p.name;
    throw std::invalid_argument("unknown parameter '" + name + "' in model '" + definition_->name +
                                "' (parameters: " + list + ")");
  }
  return values_[static_cast<std::size_t>(i)];
}

void Model::set(const std::string& name, double value) {
  const int i = definition_->symbol(name);
  if (i < 0) (void)parameter(name);  // throws with the list of names
  const auto& p = definition_->parameters[static_cast<std::size_t>(i)];
  if (p.derived)
    throw std::invalid_argument("parameter '" + name + "' is derived (" + p.expression +
                                "); set the parameters it is computed from instead");
  if (!std::isfinite(value)) throw std::invalid_argument("parameter '" + name + "' must be finite");
  values_[static_cast<std::size_t>(i)] = value;
  overridden_[static_cast<std::size_t>(i)] = true;
  update_derived();
}

void Model::set_from_string(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == assignment.size())
    throw std::invalid_argument("--set expects name=value, got '" + assignment + "'");
  const std::string name = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0')
    throw std::invalid_argument("--set " + name + ": '" + text + "' is not a number");
  set(name, v);
}

namespace {

[[noreturn]] void physical_error(const Model::Definition& d, int line, const std::string& what) {
  std::ostringstream os;
  os << d.origin;
  if (line > 0) os << ':' << line;
  os << ": " << what;
  throw ModelError(os.str());
}

/// The value of `e`, or ModelError "file:line: <what> 'text' = inf is not finite" (inf or nan
/// from an expression, e.g. a division by zero, is invalid input for every solver).
double finite(const Model::Definition& d, const Expression& e, const std::vector<double>& values, int line,
              const std::string& what) {
  const double v = e.evaluate(values);
  if (!std::isfinite(v)) {
    std::ostringstream os;
    os << what << " '" << e.text() << "' = " << v << " is not finite";
    physical_error(d, line, os.str());
  }
  return v;
}

/// Every stiffness, damping and load divided by the DOF's inertia (the entries of the state
/// matrix and of the accelerations) is representable: K_pss = 1e308 or I_phis = 1e-320 overflow
/// there and would reach the solvers as inf. And the squared natural frequencies K_ii / m_i
/// span less than 1 / machine epsilon: beyond that the eigenvalues of the smaller ones are
/// round-off of the larger ones (K_rod = 1e300), whatever the solver.
void check_scales(const Model::Definition& d, const MechanicalSystem& s) {
  const Eigen::MatrixXd tangent = s.tangent_stiffness(Eigen::VectorXd::Zero(s.size()));  // contacts included
  auto name = [&](Eigen::Index i) { return "DOF '" + d.dofs[static_cast<std::size_t>(i)].name + "'"; };
  Eigen::Index soft = -1, hard = -1;  // the smallest and largest positive K_ii / m_i
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    const double largest = std::max({tangent.row(i).cwiseAbs().maxCoeff(), s.damping.row(i).cwiseAbs().maxCoeff(),
                                     std::abs(s.load[i])});
    const bool representable = tangent.row(i).allFinite() && s.damping.row(i).allFinite() &&
                               std::isfinite(largest / s.mass[i]) && std::isfinite(1.0 / s.mass[i]);
    if (!representable) {
      std::ostringstream os;
      os << name(i) << ": the stiffness, damping or load (up to " << largest << ") over the inertia (" << s.mass[i]
         << ") overflows the double range";
      physical_error(d, d.dof_lines[static_cast<std::size_t>(i)], os.str());
    }
    const double w2 = std::abs(tangent(i, i)) / s.mass[i];
    if (w2 == 0.0) continue;
    if (soft < 0 || w2 < std::abs(tangent(soft, soft)) / s.mass[soft]) soft = i;
    if (hard < 0 || w2 > std::abs(tangent(hard, hard)) / s.mass[hard]) hard = i;
  }
  if (soft < 0) return;
  const double span = (std::abs(tangent(hard, hard)) / s.mass[hard]) / (std::abs(tangent(soft, soft)) / s.mass[soft]);
  if (span * std::numeric_limits<double>::epsilon() > 1.0) {
    std::ostringstream os;
    os << "stiffness over inertia spans " << span << " from " << name(soft) << " to " << name(hard)
       << ", more than 1 / machine epsilon: the eigenvalue problem cannot be solved in double precision";
    physical_error(d, d.dof_lines[static_cast<std::size_t>(hard)], os.str());
  }
}

}  // namespace

namespace {

/// A model's numbers at the current parameter values, the linear terms as triplets (summed
/// in order by setFromTriplets, so that the dense and sparse forms hold the same numbers).
struct Pieces {
  std::vector<Eigen::Triplet<double>> mass, stiffness, damping;
  Eigen::VectorXd load;
  std::vector<PolynomialElement> elements;
};

using Value = std::function<double(const Expression&, int, const std::string&)>;

void add_matrix(std::vector<Eigen::Triplet<double>>& out, const SparseMatrix& a, double scale) {
  if (scale == 0.0) return;
  for (Eigen::Index k = 0; k < a.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(a, k); it; ++it) out.emplace_back(it.row(), it.col(), scale * it.value());
}

/// [matrices] at the current parameters: M, K0 + mu Kf, C (given, or alpha M + beta K0), F.
void add_matrices(const Model::Definition& d, const Value& value, Pieces& p) {
  const MatrixDef& m = d.matrices;
  add_matrix(p.mass, m.mass, 1.0);
  add_matrix(p.stiffness, m.stiffness, 1.0);
  if (m.friction_stiffness.size() > 0)
    add_matrix(p.stiffness, m.friction_stiffness, value(m.friction, m.line, "[matrices] friction"));
  add_matrix(p.damping, m.damping, 1.0);
  if (m.rayleigh) {
    add_matrix(p.damping, m.mass, value(m.alpha, m.line, "[matrices] rayleigh alpha"));
    add_matrix(p.damping, m.stiffness, value(m.beta, m.line, "[matrices] rayleigh beta"));
  }
  if (m.load.size() > 0) p.load.head(m.load.size()) += value(m.load_scale, m.line, "[matrices] load_scale") * m.load;
}

/// The typed [[dofs]] inertias, [[spring]], [[block]], [[rod]] and [[load]] entries.
void add_typed(const Model::Definition& d, const Value& value, Pieces& p) {
  const auto first = static_cast<std::size_t>(d.matrices.labels.size());  // the typed DOFs follow the matrices'
  for (std::size_t k = first; k < d.dofs.size(); ++k) {
    const std::string dof = "DOF '" + d.dofs[k].name + "': inertia";
    const double m = value(d.inertia[k], d.dof_lines[k], dof);
    if (m <= 0.0) {
      std::ostringstream os;
      os << dof << ' ' << d.inertia[k].text() << " = " << m << " must be positive";
      physical_error(d, d.dof_lines[k], os.str());
    }
    p.mass.emplace_back(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k), m);
  }
  for (const auto& e : d.entries) {
    const bool stiffness = e.matrix == Matrix::Stiffness;
    (stiffness ? p.stiffness : p.damping)
        .emplace_back(e.row, e.col, e.sign * value(e.value, e.line, stiffness ? "stiffness" : "damping"));
  }
  for (const auto& rod : d.rods) {
    std::map<Eigen::Index, double> g;
    for (const auto& [k, e] : rod.elongation) g[k] += value(e, rod.line, "rod elongation");
    const double k = value(rod.stiffness, rod.line, "rod stiffness");
    for (const auto& [i, gi] : g)
      for (const auto& [j, gj] : g) p.stiffness.emplace_back(i, j, k * (gi * gj));  // exactly symmetric
  }
  for (const auto& l : d.loads) p.load[l.dof] += value(l.value, l.line, "load");
}

/// A contact element with its law at the current parameters (no points yet).
PolynomialElement contact_element(const std::string& name, const std::vector<Expression>& law, int line,
                                  const std::string& where, const Value& value) {
  PolynomialElement el;
  el.name = name;
  el.is_contact = true;
  for (const auto& e : law) el.law.push_back(value(e, line, where + " law coefficient"));
  el.stationary_gaps = stationary_points(el.law);
  return el;
}

/// [[contact_pairs]]: one point per pair, weight its area, force N(g) (normal + mu friction).
void add_pair_contacts(const Model::Definition& d, const Value& value, Pieces& p) {
  for (const auto& c : d.pair_contacts) {
    const std::string where = "contact_pairs '" + c.name + "'";
    PolynomialElement el = contact_element(c.name, c.law, c.line, where, value);
    el.unilateral = value(c.unilateral, c.line, where + " unilateral") != 0.0;
    const double mu = value(c.friction, c.line, where + " friction");
    for (const auto& pair : c.pairs) {
      ForcePoint fp;
      fp.weight = pair.area;
      fp.a = pair.gap;
      // normal + mu friction, summed by index (a reduction's pairs have every coordinate)
      fp.b = pair.normal;
      for (const auto& [i, v] : pair.friction) fp.b.emplace_back(i, mu * v);
      std::stable_sort(fp.b.begin(), fp.b.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
      std::size_t kept = 0;
      for (std::size_t k = 0; k < fp.b.size(); ++k) {
        if (kept > 0 && fp.b[kept - 1].first == fp.b[k].first) fp.b[kept - 1].second += fp.b[k].second;
        else fp.b[kept++] = fp.b[k];
      }
      fp.b.resize(kept);
      el.points.push_back(std::move(fp));
    }
    p.elements.push_back(std::move(el));
  }
}

/// The annular [[contact]] and [[polynomial_spring]] elements.
void add_elements(const Model::Definition& d, const Value& value, Pieces& p) {
  auto& out = p.elements;
  for (const auto& c : d.contacts) {
    const std::string where = "contact '" + c.name + "'";
    PolynomialElement el = contact_element(c.name, c.law, c.line, where, value);
    el.inner_radius = value(c.inner_radius, c.line, where + " inner_radius");
    el.outer_radius = value(c.outer_radius, c.line, where + " outer_radius");
    el.x_stator = c.xs, el.theta_stator = c.ths, el.psi_stator = c.pss;
    el.x_rotor = c.xr, el.theta_rotor = c.thr, el.psi_rotor = c.psr;
    if (!(el.inner_radius >= 0.0 && el.inner_radius < el.outer_radius)) {
      std::ostringstream os;
      os << where << ": need 0 <= inner_radius < outer_radius, got " << el.inner_radius << " and " << el.outer_radius;
      physical_error(d, c.line, os.str());
    }
    el.unilateral = value(c.unilateral, c.line, where + " unilateral") != 0.0;
    const double mu = value(c.friction, c.line, where + " friction");
    // Exact quadrature: N(x) has degree D in (r, sin, cos); the integrands of eqs. 5-8
    // are polynomials of degree <= D + 2 in r (Gauss-Legendre with ceil((D + 3) / 2)
    // nodes is exact) and trigonometric polynomials of degree <= D + 1 in theta (the
    // trapezoidal rule with D + 2 equally spaced angles is exact). A unilateral law is
    // not a polynomial where the contact opens: a fine rule (kUnilateralRadii x
    // kUnilateralAngles points, docs/model.md "Unilateral contact").
    const int D = el.degree();
    const int nr = el.unilateral ? kUnilateralRadii : (D + 4) / 2;
    const int nt = el.unilateral ? kUnilateralAngles : D + 2;
    const auto [xi, wi] = gauss_legendre(nr);
    const double half = 0.5 * (el.outer_radius - el.inner_radius);
    for (int a = 0; a < nr; ++a) {
      const double r = el.inner_radius + half * (xi[a] + 1.0);
      for (int b = 0; b < nt; ++b) {
        const double th = 2.0 * std::numbers::pi * b / nt;
        ForcePoint p;
        p.weight = wi[a] * half * r * 2.0 * std::numbers::pi / nt;
        const double rs = r * std::sin(th), rc = r * std::cos(th);
        p.a = {{c.xs, 1.0}, {c.xr, -1.0}, {c.ths, -rs}, {c.thr, rs}, {c.pss, -rc}, {c.psr, rc}};
        p.b.reserve(7);
        for (const auto& [k, v] : p.a) p.b.emplace_back(k, -v);
        if (c.phis >= 0) p.b.emplace_back(c.phis, mu * r);
        el.points.push_back(std::move(p));
      }
    }
    out.push_back(std::move(el));
  }
  for (const auto& sp : d.springs) {
    PolynomialElement el;
    el.name = sp.name;
    for (const auto& e : sp.law) el.law.push_back(value(e, sp.line, "polynomial_spring '" + sp.name + "' law coefficient"));
    el.unilateral = value(sp.unilateral, sp.line, "polynomial_spring '" + sp.name + "' unilateral") != 0.0;
    ForcePoint p;
    p.weight = 1.0;
    p.a = {{sp.i, 1.0}};
    if (sp.j >= 0) p.a.emplace_back(sp.j, -1.0);
    for (const auto& [k, v] : p.a) p.b.emplace_back(k, -v);
    el.points.push_back(std::move(p));
    out.push_back(std::move(el));
  }
}

Pieces pieces(const Model::Definition& d, const std::vector<double>& values) {
  const Value value = [&](const Expression& e, int line, const std::string& what) { return finite(d, e, values, line, what); };
  Pieces p;
  p.load = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d.dofs.size()));
  if (d.matrices.present) add_matrices(d, value, p);
  add_typed(d, value, p);
  add_elements(d, value, p);
  add_pair_contacts(d, value, p);
  if (!p.load.allFinite()) physical_error(d, 0, "the load overflows the double range when its terms are summed");
  return p;
}

SparseMatrix sparse(Eigen::Index n, const std::vector<Eigen::Triplet<double>>& t) {
  SparseMatrix a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

/// Models above this size have no dense form: their matrices would take n^2 doubles.
constexpr Eigen::Index kDenseLimit = 4000;

}  // namespace

SparseSystem Model::assemble_sparse() const {
  const Definition& d = *definition_;
  if (!d.matrices.present) return SparseSystem::from_dense(assemble());
  const Pieces p = pieces(d, values_);
  const auto n = static_cast<Eigen::Index>(d.dofs.size());
  SparseSystem s;
  s.dofs = std::shared_ptr<const std::vector<Dof>>(definition_, &definition_->dofs);
  s.mass = sparse(n, p.mass);
  s.stiffness = sparse(n, p.stiffness);
  s.damping = sparse(n, p.damping);
  s.load = p.load;
  s.elements = p.elements;
  for (const SparseMatrix* a : {&s.mass, &s.stiffness, &s.damping})
    if (!Eigen::Map<const Eigen::VectorXd>(a->valuePtr(), a->nonZeros()).allFinite())
      physical_error(d, d.matrices.line, "the mass, stiffness or damping overflows the double range when its terms are summed");
  return s;
}

MechanicalSystem Model::assemble() const {
  const Definition& d = *definition_;
  const auto n = static_cast<Eigen::Index>(d.dofs.size());
  if (d.matrices.present && n > kDenseLimit) {
    std::ostringstream os;
    os << n << " DOFs: too large for the dense path (at most " << kDenseLimit << "); use the sparse one";
    physical_error(d, d.matrices.line, os.str());
  }
  const Pieces p = pieces(d, values_);
  MechanicalSystem s;
  s.dofs = std::shared_ptr<const std::vector<Dof>>(definition_, &definition_->dofs);
  const SparseMatrix mass = sparse(n, p.mass);
  s.mass = mass.diagonal();
  for (Eigen::Index k = 0; k < mass.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(mass, k); it; ++it)
      if (it.row() != it.col() && it.value() != 0.0)
        physical_error(d, d.matrices.line, "the mass matrix is not diagonal: the model has only the sparse form (docs/fe-models.md)");
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(s.mass[i] > 0.0))
      physical_error(d, d.dof_lines[static_cast<std::size_t>(i)], "DOF '" + d.dofs[static_cast<std::size_t>(i)].name +
                                                                       "': the mass must be positive");
  s.stiffness = Eigen::MatrixXd(sparse(n, p.stiffness));
  s.damping = Eigen::MatrixXd(sparse(n, p.damping));
  s.load = p.load;
  s.elements = p.elements;
  if (!s.stiffness.allFinite() || !s.damping.allFinite())
    physical_error(d, 0, "the stiffness, damping or load overflows the double range when its terms are summed");
  check_scales(d, s);
  return s;
}

Eigen::Index Model::dof_count() const { return static_cast<Eigen::Index>(definition_->dofs.size()); }

bool Model::has_matrices() const { return definition_->matrices.present; }

Model Model::project(const Eigen::MatrixXd& T, const std::vector<std::string>& names, const std::string& description) const {
  const Definition& d = *definition_;
  if (!d.matrices.present || d.dofs.size() != d.matrices.labels.size() || !d.entries.empty() || !d.rods.empty() ||
      !d.loads.empty() || !d.contacts.empty() || !d.springs.empty())
    throw std::invalid_argument("a reduction needs a model whose linear part is [matrices] and whose contacts are "
                                "[[contact_pairs]], without typed DOFs or elements");
  const auto n = static_cast<Eigen::Index>(d.dofs.size());
  if (T.rows() != n || static_cast<std::size_t>(T.cols()) != names.size() || T.cols() < 1 || !T.allFinite())
    throw std::invalid_argument("project: the basis must be finite, " + std::to_string(n) + " x (number of names)");
  auto def = std::make_shared<Definition>(d);
  def->description = description;
  MatrixDef& m = def->matrices;
  const auto congruence = [&](const SparseMatrix& a) -> Eigen::MatrixXd {
    return T.transpose() * sparse_times(RowMajorSparse(a), T);
  };
  const double off = (congruence(m.mass) - Eigen::MatrixXd::Identity(T.cols(), T.cols())).cwiseAbs().maxCoeff();
  if (!(off <= 1e-9))
    throw std::invalid_argument("project: the basis is not mass-orthonormal (|T^T M T - I| = " + std::to_string(off) + ")");
  const auto project_matrix = [&](const SparseMatrix& a) -> SparseMatrix {
    if (a.size() == 0) return a;
    return congruence(a).sparseView(0.0, 0.0);
  };
  m.mass = Eigen::MatrixXd::Identity(T.cols(), T.cols()).sparseView();  // T^T M T = I to the tolerance above
  m.stiffness = project_matrix(m.stiffness);
  m.damping = project_matrix(m.damping);
  m.friction_stiffness = project_matrix(m.friction_stiffness);
  if (m.load.size() > 0) m.load = T.transpose() * m.load;
  const auto project_vector = [&](const SparseVector& v) {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(T.cols());
    for (const auto& [i, x] : v) r += x * T.row(i).transpose();
    SparseVector out;
    for (Eigen::Index k = 0; k < r.size(); ++k)
      if (r[k] != 0.0) out.emplace_back(k, r[k]);
    return out;
  };
  for (auto& c : def->pair_contacts)
    for (auto& p : c.pairs) {
      p.gap = project_vector(p.gap);
      p.normal = project_vector(p.normal);
      p.friction = project_vector(p.friction);
    }
  m.labels.assign(names.size(), {});
  def->dofs.clear();
  for (const auto& name : names) def->dofs.push_back({name, "m kg^0.5", "modal coordinate of the reduction basis"});
  def->inertia.assign(names.size(), Expression::constant(0.0));
  def->dof_lines.assign(names.size(), m.line);
  Model out = *this;
  out.definition_ = std::move(def);
  return out;
}

// ---------------------------------------------------------------- finding models

namespace {

/// The file of the binary (executable or shared object) that holds this code.
std::filesystem::path this_binary() {
  namespace fs = std::filesystem;
  Dl_info info{};
  std::error_code ec;
  // dladdr names the executable itself by argv[0], which may be relative to PATH: then /proc/self/exe.
  if (dladdr(reinterpret_cast<void*>(&data_directories), &info) != 0 && info.dli_fname &&
      fs::path(info.dli_fname).has_parent_path() && fs::exists(info.dli_fname, ec))
    return fs::weakly_canonical(info.dli_fname, ec);
  return fs::read_symlink("/proc/self/exe", ec);
}

}  // namespace

std::vector<std::filesystem::path> data_directories(const std::string& kind) {
  namespace fs = std::filesystem;
  std::vector<fs::path> out;
  const fs::path binary = this_binary();
  const fs::path build_tree = fs::weakly_canonical(WHIRL_BINARY_DIR);
  const auto [in_build, _] = std::mismatch(build_tree.begin(), build_tree.end(), binary.begin(), binary.end());
  if (!binary.empty() && in_build == build_tree.end())
    out.emplace_back(fs::path(WHIRL_SOURCE_DIR) / (kind == "report" ? "scripts/report" : kind));
  std::error_code ec;
  for (fs::path dir = binary.parent_path(); !dir.empty() && dir != dir.root_path(); dir = dir.parent_path())
    if (fs::is_directory(dir / "share" / "whirl" / kind, ec)) {
      out.push_back(dir / "share" / "whirl" / kind);
      break;
    }
  out.emplace_back(fs::path(WHIRL_INSTALL_DATA_DIR) / kind);
  return out;
}

std::vector<std::filesystem::path> model_search_path() {
  std::vector<std::filesystem::path> out;
  if (const char* env = std::getenv("WHIRL_MODEL_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) out.emplace_back(item);
  }
  for (auto& dir : data_directories("models")) out.push_back(std::move(dir));
  return out;
}

std::vector<std::filesystem::path> bundled_models() {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (const auto& dir : model_search_path()) {
    std::vector<std::filesystem::path> here;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.path().extension() == ".toml") here.push_back(e.path());
    std::sort(here.begin(), here.end());
    for (const auto& p : here)
      if (std::none_of(out.begin(), out.end(), [&](const auto& q) { return q.stem() == p.stem(); })) out.push_back(p);
  }
  return out;
}

std::filesystem::path find_model(const std::string& name_or_path) {
  const std::filesystem::path p(name_or_path);
  if (std::filesystem::is_regular_file(p)) return p;
  const bool looks_like_path = name_or_path.find('/') != std::string::npos || p.extension() == ".toml";
  if (!looks_like_path) {
    for (const auto& dir : model_search_path()) {
      const auto candidate = dir / (name_or_path + ".toml");
      if (std::filesystem::is_regular_file(candidate)) return candidate;
    }
  }
  std::string where;
  for (const auto& dir : model_search_path()) where += (where.empty() ? "" : ", ") + dir.string();
  throw ModelError(looks_like_path ? name_or_path + ": no such model file"
                                   : "no bundled model named '" + name_or_path + "' (searched " + where + ")");
}

Model load_model(const std::string& name_or_path) { return Model::from_file(find_model(name_or_path)); }

}  // namespace whirl
