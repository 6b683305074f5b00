#pragma once
/// \file model.hpp
/// Models as data (issue 2, docs/model.md): a TOML file declares named parameters,
/// degrees of freedom, linear elements, polynomial contacts and springs, and
/// static loads. `Model` holds that definition with the current parameter values;
/// `Model::assemble()` turns it into the numbers of
///
///     M q'' + C q' + K q = F + f_nl(q)          (docs/method.md eq. of section 1, paper eq. 13)
///
/// as a `MechanicalSystem`. All quantities are SI.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "whirl/polynomial_system.hpp"
#include "whirl/system.hpp"

namespace whirl {

/// A malformed or inconsistent model: the message names the file, line and item.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// True for the exceptions that mean the caller's input is unusable (ModelError,
/// std::invalid_argument): loops that turn a failed point into a status rethrow these,
/// so that invalid input is reported as such (the CLI's exit code 2), not as "not found".
[[nodiscard]] bool is_input_error(const std::exception& e) noexcept;

/// A named model parameter (SI units).
struct SparseSystem;

struct Parameter {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::string description;
  bool derived = false;     ///< computed from other parameters (cannot be --set)
  std::string expression;   ///< for derived parameters, the formula
};

/// A degree of freedom: a name, its inertia (kg or kg m^2) and a description.
struct Dof {
  std::string name;
  std::string unit;  ///< of the coordinate: "m" or "rad"
  std::string description;
};

/// One quadrature point (or one spring) of a polynomial force element:
/// it contributes weight * N(a . q) * b to the generalised forces, N the element's
/// polynomial law. For the annular contact, a . q is the interpenetration
/// x(r, theta) of eq. 4 at the point and b = -a + mu r e_phi (eqs. 5-8 by virtual work).
struct ForcePoint {
  double weight = 0.0;
  SparseVector a;
  SparseVector b;
};

/// Quadrature of a unilateral annular contact: Gauss-Legendre radii x equally spaced
/// angles (the clamped law has a kink where the discs separate; the trapezoidal rule in
/// theta then converges as 1/kUnilateralAngles^2).
inline constexpr int kUnilateralRadii = 6;
inline constexpr int kUnilateralAngles = 128;

/// A polynomial force element: N(g) = sum_{k >= 1} law[k-1] g^k, applied at
/// quadrature points that make the annulus integrals exact (docs/model.md "Contact").
struct PolynomialElement {
  std::string name;
  std::vector<double> law;  ///< coefficients of g, g^2, ..., g^D
  std::vector<ForcePoint> points;
  /// For an annular contact: radii (m) and the gap functional as a function of
  /// (r, theta), used to check contact (N >= 0) over the annulus; empty otherwise.
  /// A contact: an annulus (x_stator >= 0, the paper's) or the node pairs of a meshed
  /// interface ([[contact_pairs]], x_stator < 0: one point per pair, weight its area).
  bool is_contact = false;
  double inner_radius = 0.0, outer_radius = 0.0;
  Eigen::Index x_stator = -1, theta_stator = -1, psi_stator = -1, x_rotor = -1, theta_rotor = -1, psi_rotor = -1;
  std::vector<double> stationary_gaps;  ///< real roots of N'(g), where the law can have an interior extremum
  /// Unilateral contact: no force where the discs are apart (g <= 0), the
  /// polynomial in compression: N_u(g) = N(g) for g >= 0, else 0 (at g = 0 the slope
  /// is the compression side's, so that an unloaded contact is not singular).
  bool unilateral = false;

  [[nodiscard]] int degree() const { return static_cast<int>(law.size()); }
  /// N(g) and its derivatives: N^(order)(g) (the polynomial, also for a unilateral element).
  [[nodiscard]] double law_derivative(double g, int order) const;
  /// The force law applied: N(g), or N_u(g) for a unilateral element.
  [[nodiscard]] double force(double g) const;
  /// Its derivative (N_u'(g) = 0 for g < 0).
  [[nodiscard]] double force_slope(double g) const;
};

/// Contact stresses over the contact elements of `elements` at q (the MechanicalSystem and
/// SparseSystem members): the smallest (exact over an annulus; over the pairs of a meshed
/// interface, the smallest pair's; +infinity without contacts) and the mean (0 without).
[[nodiscard]] double min_contact_stress(const std::vector<PolynomialElement>& elements, const Eigen::VectorXd& q);
[[nodiscard]] double mean_contact_stress(const std::vector<PolynomialElement>& elements, const Eigen::VectorXd& q);

/// The force points of polynomial elements as dense columns (n x r each, r points in
/// element order). A reduced model's points read all its coordinates: products with these
/// columns then beat the sparse lists.
struct DensePoints {
  DensePoints(const std::vector<PolynomialElement>& elements, Eigen::Index n);
  /// Whether the points' lists fill at least a quarter of the n x r columns.
  [[nodiscard]] static bool fills(const std::vector<PolynomialElement>& elements, Eigen::Index n);
  Eigen::MatrixXd arguments;   ///< column p: a_p (the gap g_p = a_p . q)
  Eigen::MatrixXd directions;  ///< column p: w_p b_p (the force w_p N(g_p) b_p)
  std::vector<std::size_t> element;  ///< the element of point p
  bool dense = false;  ///< fills(): evaluate the points from the columns
};

/// The numbers of one model at one set of parameter values.
class MechanicalSystem {
 public:
  std::shared_ptr<const std::vector<Dof>> dofs;
  Eigen::VectorXd mass;     ///< diagonal of M (kg, kg m^2)
  Eigen::MatrixXd damping;  ///< C (N s/m, N m s/rad)
  Eigen::MatrixXd stiffness;  ///< K: structure + rods (N/m, N m/rad)
  Eigen::VectorXd load;     ///< F, static loads (N, N m)
  std::vector<PolynomialElement> elements;

  [[nodiscard]] Eigen::Index size() const { return mass.size(); }
  /// Index of a DOF by name; throws std::invalid_argument listing the DOFs.
  [[nodiscard]] Eigen::Index dof_index(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> dof_names() const;

  /// f_nl(q): the polynomial (contact, spring) generalised forces.
  [[nodiscard]] Eigen::VectorXd nonlinear_force(const Eigen::VectorXd& q) const;
  /// d f_nl / dq, analytic.
  [[nodiscard]] Eigen::MatrixXd nonlinear_jacobian(const Eigen::VectorXd& q) const;
  /// R(q) = K q - F - f_nl(q): zero at a static equilibrium (docs/method.md section 2).
  [[nodiscard]] Eigen::VectorXd static_residual(const Eigen::VectorXd& q) const;
  /// K_t(q) = K - d f_nl/dq, the tangent stiffness (docs/method.md section 3).
  [[nodiscard]] Eigen::MatrixXd tangent_stiffness(const Eigen::VectorXd& q) const;
  /// A = [[0, I], [-M^-1 K_t, -M^-1 C]], the state matrix at q (eq. 43).
  [[nodiscard]] Eigen::MatrixXd state_matrix(const Eigen::VectorXd& q) const;
  /// The polynomial form about the equilibrium q0 (eqs. 41-45): A plus exact
  /// rank-one quadratic, cubic, ... terms in y = (q - q0, q'). A unilateral contact
  /// must be closed at every quadrature point of q0 (its law is the polynomial
  /// there), else std::invalid_argument.
  [[nodiscard]] PolynomialSystem expand(const Eigen::VectorXd& q0) const;
  /// Smallest contact stress N (Pa) over every contact annulus at q, exact: the law's
  /// minimum over the range of the gap on the annulus; +infinity without contacts.
  /// The polynomial's value also for a unilateral contact: negative where the discs
  /// are apart (the polynomial law would pull there; the unilateral one gives 0).
  [[nodiscard]] double min_contact_stress(const Eigen::VectorXd& q) const;
  /// Contact stress N (Pa) averaged over every contact annulus at q (the static
  /// reference for contact margins; exact, by the contact quadrature); 0 without contacts.
  [[nodiscard]] double mean_contact_stress(const Eigen::VectorXd& q) const;
  [[nodiscard]] bool has_contact() const;
  /// The first unilateral element, or nullptr (the reduced chain needs polynomials).
  [[nodiscard]] const PolynomialElement* unilateral_element() const;
};

/// y' = f(y) with y = (q, q'), f = (q', M^-1 (F + f_nl(q) - K q - C q')).
/// Allocation-free rhs and analytic Jacobian; safe to share across threads.
class StateSpaceSystem final : public FirstOrderSystem {
 public:
  explicit StateSpaceSystem(MechanicalSystem system);
  [[nodiscard]] Eigen::Index dimension() const override { return 2 * system_.size(); }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> dydt) const override;
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const override;
  /// A = [[0, I], [-M^-1 K, -M^-1 C]] (the structure and rods, without the polynomial
  /// elements); the non-linear inputs are the displacements the elements' gaps read,
  /// and the elements are point forces (point_forces()).
  [[nodiscard]] std::optional<LinearSplit> linear_split() const override;
  /// The polynomial elements as point forces (one per force point, in element order);
  /// the slopes read this object, which must outlive them.
  [[nodiscard]] PointForces point_forces() const;
  [[nodiscard]] const MechanicalSystem& mechanics() const { return system_; }

 private:
  MechanicalSystem system_;
  Eigen::VectorXd inverse_mass_;
  DensePoints points_;
};

/// A model definition with current parameter values (cheap to copy).
class Model {
 public:
  /// Read a model file; throws ModelError naming the file and line.
  static Model from_file(const std::filesystem::path& path);
  /// Parse model text; `origin` names it in error messages.
  static Model from_string(const std::string& text, const std::string& origin = "<string>");

  [[nodiscard]] const std::string& name() const;
  [[nodiscard]] const std::string& description() const;
  [[nodiscard]] const std::string& origin() const;
  [[nodiscard]] const std::vector<Dof>& dofs() const;
  /// FNV-1a 64 hash of the model text (the file's bytes, as read): identifies the
  /// definition across builds and machines (the provenance of every JSON output).
  [[nodiscard]] std::uint64_t source_hash() const;
  /// The base parameters given a value by set() since the model was read (the CLI's
  /// --set values), with their current values, in the order of parameters().
  [[nodiscard]] std::vector<std::pair<std::string, double>> overrides() const;
  /// All parameters, base then derived, with values at the current settings.
  [[nodiscard]] std::vector<Parameter> parameters() const;
  [[nodiscard]] bool has_parameter(const std::string& name) const;
  /// Current value of a base or derived parameter; throws std::invalid_argument for an unknown name.
  [[nodiscard]] double parameter(const std::string& name) const;
  /// Change a base parameter; throws std::invalid_argument for an unknown or derived name or a non-finite value.
  void set(const std::string& name, double value);
  /// Apply "name=value" (the CLI's --set); throws std::invalid_argument on malformed text.
  void set_from_string(const std::string& assignment);
  /// The numbers at the current parameter values; throws ModelError for a
  /// non-physical result (non-positive inertia, inner radius >= outer, NaN).
  [[nodiscard]] MechanicalSystem assemble() const;
  /// The numbers with sparse matrices (any model; the only form of a model whose mass
  /// matrix is not diagonal, docs/fe-models.md).
  [[nodiscard]] SparseSystem assemble_sparse() const;
  /// Number of DOFs (without assembling).
  [[nodiscard]] Eigen::Index dof_count() const;
  /// True when the linear part comes from matrix files ([matrices], docs/fe-models.md).
  [[nodiscard]] bool has_matrices() const;
  /// The model with the coordinates q = T z (a reduction basis T, n x r, docs/fe-models.md
  /// "Reduction"): every matrix becomes T^T X T, the load T^T F, the pair contacts' gap and
  /// force vectors T^T a, T^T b; parameters stay. `names` name the r coordinates. Throws
  /// std::invalid_argument for a model with typed elements (only [matrices] and
  /// [[contact_pairs]] project).
  [[nodiscard]] Model project(const Eigen::MatrixXd& basis, const std::vector<std::string>& names,
                              const std::string& description) const;

  struct Definition;  ///< the parsed file (internal)

 private:
  std::shared_ptr<const Definition> definition_;
  std::vector<double> values_;  ///< base parameters then derived, in definition order
  std::vector<bool> overridden_;  ///< per base parameter: given a value by set()
  void update_derived();
};

/// Folders of whirl's bundled data of one `kind` ("models", "report": the report's plotting
/// script), found from the binary that holds this library (the whirl executable, a test, the
/// Python module): the source tree's (models/, scripts/report/) when that binary lies in the
/// build tree, else <prefix>/share/whirl/<kind> for the nearest ancestor folder that has one
/// (an install moved anywhere), then the configured install prefix's.
[[nodiscard]] std::vector<std::filesystem::path> data_directories(const std::string& kind);
/// Directories searched for bundled models: $WHIRL_MODEL_PATH (colon-separated), then
/// data_directories("models").
[[nodiscard]] std::vector<std::filesystem::path> model_search_path();
/// Every bundled model: the first file of each name (stem) along model_search_path().
[[nodiscard]] std::vector<std::filesystem::path> bundled_models();
/// Resolve a bundled model name ("brake-sinou2004") or a file path.
[[nodiscard]] std::filesystem::path find_model(const std::string& name_or_path);
/// `Model::from_file(find_model(name_or_path))`.
[[nodiscard]] Model load_model(const std::string& name_or_path);
/// FNV-1a 64 (Fowler-Noll-Vo, offset basis 0xcbf29ce484222325, prime 0x100000001b3) of `bytes`.
[[nodiscard]] std::uint64_t fnv1a_64(std::string_view bytes) noexcept;
/// The bundled paper brake.
inline constexpr const char* kDefaultModel = "brake-sinou2004";

}  // namespace whirl
