// whirl.Model: a model definition with current parameter values, its parameters,
// DOFs and the matrices of M q'' + C q' + K q = F + f_nl(q) at those values.

#include <sstream>

#include "bindings.hpp"

namespace whirl::python {
namespace {

std::string model_repr(const Model& m) {
  std::ostringstream os;
  os << "Model('" << m.name() << "', " << m.dofs().size() << " DOFs, " << m.parameters().size() << " parameters";
  const auto overrides = m.overrides();
  if (!overrides.empty()) {
    os << ", with";
    for (const auto& [name, value] : overrides) os << ' ' << name << '=' << value;
  }
  os << ", from " << m.origin() << ')';
  return os.str();
}

py::dict parameter_dict(const Model& m) {
  py::dict out;
  for (const auto& p : m.parameters()) out[py::str(p.name)] = py::cast(p);
  return out;
}

void bind_parameter(py::module_& m) {
  py::class_<Parameter>(m, "Parameter", "A named model parameter (SI units) at the model's current values.")
      .def_readonly("name", &Parameter::name, "the parameter's name (str)")
      .def_readonly("value", &Parameter::value, "current value (float, SI, in `unit`)")
      .def_readonly("unit", &Parameter::unit, "unit (str, e.g. 'Pa', '-' for dimensionless)")
      .def_readonly("description", &Parameter::description, "what the parameter is (str)")
      .def_readonly("derived", &Parameter::derived, "computed from other parameters (bool); cannot be set")
      .def_readonly("expression", &Parameter::expression, "the formula of a derived parameter (str, empty otherwise)")
      .def("__repr__", [](const Parameter& p) {
        std::ostringstream os;
        os << "Parameter(" << p.name << " = " << p.value << (p.unit.empty() || p.unit == "-" ? "" : " " + p.unit)
           << (p.derived ? " = " + p.expression : "") << ": " << p.description << ')';
        return os.str();
      });
  py::class_<Dof>(m, "Dof", "A degree of freedom of a model.")
      .def_readonly("name", &Dof::name, "the DOF's name (str)")
      .def_readonly("unit", &Dof::unit, "unit of the coordinate: 'm' or 'rad'")
      .def_readonly("description", &Dof::description, "what the coordinate is (str)")
      .def("__repr__", [](const Dof& d) { return "Dof(" + d.name + " [" + d.unit + "]: " + d.description + ")"; });
}

/// A MechanicalSystem function of the displacements q, with the size of q checked
/// (the library indexes q by DOF): ValueError naming both sizes.
template <class R>
auto at_q(R (MechanicalSystem::*f)(const Eigen::VectorXd&) const) {
  return [f](const MechanicalSystem& s, const Eigen::VectorXd& q) {
    if (q.size() != s.size())
      throw py::value_error("q has " + std::to_string(q.size()) + " entries, the model has " +
                            std::to_string(s.size()) + " DOFs");
    return (s.*f)(q);
  };
}

void bind_system(py::module_& m) {
  py::class_<MechanicalSystem>(m, "MechanicalSystem",
                               "The numbers of a model at one set of parameter values:\n"
                               "M q'' + C q' + K q = F + f_nl(q) (SI; DOFs in the order of dof_names).")
      .def_property_readonly("dof_names", &MechanicalSystem::dof_names, "names of the DOFs, in order (list of str)")
      .def_property_readonly("size", &MechanicalSystem::size, "number of DOFs n")
      .def_readonly("mass", &MechanicalSystem::mass, "diagonal of M (n,), kg or kg m^2")
      .def_property_readonly(
          "mass_matrix", [](const MechanicalSystem& s) -> Eigen::MatrixXd { return s.mass.asDiagonal(); },
          "M as an (n, n) array (kg, kg m^2)")
      .def_readonly("damping", &MechanicalSystem::damping, "C (n, n): N s/m, N m s/rad")
      .def_readonly("stiffness", &MechanicalSystem::stiffness, "K (n, n), structure and rods: N/m, N m/rad")
      .def_readonly("load", &MechanicalSystem::load, "F (n,), static loads: N, N m")
      .def("nonlinear_force", at_q(&MechanicalSystem::nonlinear_force), py::arg("q"),
           "f_nl(q) (n,): the polynomial contact and spring forces at displacements q (n,)")
      .def("nonlinear_jacobian", at_q(&MechanicalSystem::nonlinear_jacobian), py::arg("q"),
           "d f_nl / dq (n, n) at q, analytic")
      .def("static_residual", at_q(&MechanicalSystem::static_residual), py::arg("q"),
           "R(q) = K q - F - f_nl(q) (n,): zero at a static equilibrium")
      .def("tangent_stiffness", at_q(&MechanicalSystem::tangent_stiffness), py::arg("q"),
           "K_t(q) = K - d f_nl/dq (n, n)")
      .def("state_matrix", at_q(&MechanicalSystem::state_matrix), py::arg("q"),
           "A = [[0, I], [-M^-1 K_t, -M^-1 C]] (2n, 2n) at q: the state matrix of the linearisation")
      .def("min_contact_stress", at_q(&MechanicalSystem::min_contact_stress), py::arg("q"),
           "smallest contact stress over every contact annulus at q (Pa; inf without contacts)")
      .def("__repr__", [](const MechanicalSystem& s) {
        return "MechanicalSystem(" + std::to_string(s.size()) + " DOFs, " + std::to_string(s.elements.size()) +
               " polynomial elements)";
      });
}

}  // namespace

void bind_model(py::module_& m) {
  bind_parameter(m);
  bind_system(m);
  py::class_<Model>(m, "Model",
                    "A model definition (a TOML model file, see docs) with current parameter values.\n\n"
                    "Load one with whirl.load_model(name_or_path), build one from a dict with the file's\n"
                    "structure with whirl.model_from_dict(d), or from TOML text with Model.from_toml(text).\n"
                    "A Model is immutable: with_parameters() returns a changed copy.")
      .def_static("from_toml", &Model::from_string, py::arg("text"), py::arg("origin") = "<string>",
                  "Parse TOML model text; `origin` names it in error messages (ValueError with file:line).")
      .def_property_readonly("name", &Model::name, "the model's name ([model] name, else the file's stem)")
      .def_property_readonly("description", &Model::description, "one line on the model")
      .def_property_readonly("origin", &Model::origin, "the file the model was read from, or the origin given")
      .def_property_readonly("source_hash", &Model::source_hash, "FNV-1a 64 of the model text (int)")
      .def_property_readonly(
          "model_hash", [](const Model& mo) { return hash_text(mo.source_hash()); },
          "the provenance hash of every to_dict(): 'fnv1a64:' + 16 hex digits")
      .def_property_readonly("dofs", &Model::dofs, "the degrees of freedom, in order (list of Dof)")
      .def_property_readonly(
          "dof_names",
          [](const Model& mo) {
            std::vector<std::string> out;
            for (const auto& d : mo.dofs()) out.push_back(d.name);
            return out;
          },
          "the DOF names, in the order of every array over DOFs (list of str)")
      .def_property_readonly("parameters", &parameter_dict,
                             "every parameter, base then derived: dict name -> Parameter (value, unit, description)")
      .def_property_readonly(
          "overrides",
          [](const Model& mo) {
            py::dict out;
            for (const auto& [name, value] : mo.overrides()) out[py::str(name)] = value;
            return out;
          },
          "the base parameters set since the model was read (the CLI's --set): dict name -> value")
      .def("parameter", &Model::parameter, py::arg("name"), "current value of a base or derived parameter (SI)")
      .def(
          "with_parameters",
          [](const Model& mo, const py::kwargs& values) {
            Model out = mo;
            for (const auto& [name, value] : values) out.set(name.cast<std::string>(), value.cast<double>());
            return out;
          },
          "A copy with base parameters set: model.with_parameters(P=1.5e6, mu=0.4) (SI values), as the CLI's\n"
          "--set P=1.5e6 --set mu=0.4. ValueError for an unknown or derived name or a non-finite value.")
      .def("assemble", &Model::assemble,
           "The numbers at the current parameter values (MechanicalSystem); ValueError for a non-physical model.")
      .def_property_readonly(
          "mass_matrix", [](const Model& mo) -> Eigen::MatrixXd { return mo.assemble().mass.asDiagonal(); },
          "M (n, n) at the current parameters (kg, kg m^2)")
      .def_property_readonly(
          "damping", [](const Model& mo) { return mo.assemble().damping; }, "C (n, n): N s/m, N m s/rad")
      .def_property_readonly(
          "stiffness", [](const Model& mo) { return mo.assemble().stiffness; }, "K (n, n): N/m, N m/rad")
      .def_property_readonly(
          "load", [](const Model& mo) { return mo.assemble().load; }, "F (n,): static loads, N and N m")
      .def("__repr__", &model_repr);
  m.def("load_model", &load_model, py::arg("name_or_path"),
        "Load a bundled model by name ('brake-sinou2004', 'two-dof-mode-coupling') or a model file (.toml).\n"
        "Bundled models are searched along $WHIRL_MODEL_PATH, the source tree's models/ and the installed\n"
        "share/whirl/models. ValueError naming the places searched, or the file and line of a bad file.");
  m.def("model_search_path", [] {
    std::vector<std::string> out;
    for (const auto& p : model_search_path()) out.push_back(p.string());
    return out;
  }, "The directories searched for bundled models, in order (list of str).");
  m.attr("DEFAULT_MODEL") = kDefaultModel;
}

}  // namespace whirl::python
