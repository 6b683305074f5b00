#pragma once
// The keyword arguments of one command: the one place where a Python keyword is
// mapped onto a field of the library's Options struct. Each keyword has the
// CLI's option name (dashes to underscores, `from_` for Python's reserved `from`),
// its default read from an Options object (the struct's default-constructed value
// unless the command says otherwise, see commands.cpp), its unit and help line.
// The table also writes the docstring and gives whirl/__init__.py what it needs
// to build the function's signature, so nothing is written twice.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace whirl::python {

namespace py = pybind11;

/// The Python spelling of a C++ option type, for the docstring.
template <class T> const char* type_name();
template <> inline const char* type_name<double>() { return "float"; }
template <> inline const char* type_name<int>() { return "int"; }
template <> inline const char* type_name<bool>() { return "bool"; }
template <> inline const char* type_name<std::string>() { return "str"; }
template <> inline const char* type_name<std::optional<double>>() { return "float or None"; }
template <> inline const char* type_name<std::optional<int>>() { return "int or None"; }
template <> inline const char* type_name<std::vector<double>>() { return "sequence of float"; }
template <> inline const char* type_name<std::vector<std::string>>() { return "sequence of str"; }

/// The keywords of one command taking Options `O`.
template <class O>
class Keywords {
 public:
  /// `command` names the function in messages; `defaults` holds the default of every keyword.
  Keywords(std::string command, std::function<O()> defaults)
      : command_(std::move(command)), defaults_(std::move(defaults)) {}

  /// A keyword that sets `options.*member` (or `(options.*outer).*member`) directly.
  template <class T>
  Keywords& field(std::string name, T O::*member, std::string unit, std::string help) {
    return add(std::move(name), type_name<T>(), std::move(unit), std::move(help),
               [member](const O& o) { return py::cast(o.*member); },
               [member](O& o, py::handle v) { o.*member = v.cast<T>(); });
  }
  template <class S, class T>
  Keywords& field(std::string name, S O::*outer, T S::*member, std::string unit, std::string help) {
    return add(std::move(name), type_name<T>(), std::move(unit), std::move(help),
               [outer, member](const O& o) { return py::cast(o.*outer.*member); },
               [outer, member](O& o, py::handle v) { o.*outer.*member = v.cast<T>(); });
  }
  /// A CLI flag `--no-X` that clears the bool `options.*member` (default: not the field's default).
  Keywords& negated(std::string name, bool O::*member, std::string help) {
    return add(std::move(name), "bool", "", std::move(help), [member](const O& o) { return py::cast(!(o.*member)); },
               [member](O& o, py::handle v) { o.*member = !v.cast<bool>(); });
  }
  /// Any other mapping: `get` gives the default from the defaults object, `set` applies a value.
  Keywords& custom(std::string name, std::string type, std::string unit, std::string help,
                   std::function<py::object(const O&)> get, std::function<void(O&, py::handle)> set) {
    return add(std::move(name), std::move(type), std::move(unit), std::move(help), std::move(get), std::move(set));
  }

  /// The last keyword added has no default: the call must give it.
  Keywords& required() {
    entries_.back().required = true;
    return *this;
  }

  /// The defaults with the keywords of `kwargs` applied in the table's order (so that
  /// e.g. no_checks wins over check, as on the command line); a name that is not a
  /// keyword, a missing required one or a value of the wrong type raises TypeError.
  [[nodiscard]] O parse(const py::dict& kwargs) const {
    for (const auto& item : kwargs) {
      const auto name = item.first.cast<std::string>();
      if (!find(name))
        throw py::type_error(command_ + "() got an unexpected keyword argument '" + name + "' (options: " + names() + ")");
    }
    O o = defaults_();
    for (const auto& e : entries_) {
      if (!kwargs.contains(e.name)) {
        if (e.required) throw py::type_error(command_ + "() missing required keyword argument: '" + e.name + "'");
        continue;
      }
      const py::object value = kwargs[py::str(e.name)];
      try {
        e.set(o, value);
      } catch (const py::cast_error&) {
        throw py::type_error(command_ + "(): " + e.name + " expects " + e.type + ", got " +
                             py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>());
      }
    }
    return o;
  }

  /// parse() of the keywords of this table in `kwargs`, which are removed from it (a
  /// command whose keywords are in two tables: the rest are the other table's).
  [[nodiscard]] O take(py::dict& kwargs) const {
    py::dict mine;
    for (const auto& e : entries_)
      if (kwargs.contains(e.name)) mine[py::str(e.name)] = kwargs.attr("pop")(e.name);
    return parse(mine);
  }

  /// [(name, default, type, unit, help, required)] in declaration order (the Python function's signature).
  [[nodiscard]] py::list describe() const {
    const O o = defaults_();
    py::list out;
    for (const auto& e : entries_) out.append(py::make_tuple(e.name, e.get(o), e.type, e.unit, e.help, e.required));
    return out;
  }

  /// The numpydoc "Parameters" lines of the keywords.
  [[nodiscard]] std::string doc() const {
    const O o = defaults_();
    std::string out;
    for (const auto& e : entries_) {
      out += e.name + " : " + e.type + (e.required ? ", required" : ", default " + std::string(py::repr(e.get(o)))) +
             "\n    " + e.help;
      if (!e.unit.empty()) out += " [" + e.unit + "]";
      out += "\n";
    }
    return out;
  }

 private:
  struct Entry {
    std::string name, type, unit, help;
    std::function<py::object(const O&)> get;
    std::function<void(O&, py::handle)> set;
    bool required = false;
  };

  Keywords& add(std::string name, std::string type, std::string unit, std::string help,
                std::function<py::object(const O&)> get, std::function<void(O&, py::handle)> set) {
    entries_.push_back({std::move(name), std::move(type), std::move(unit), std::move(help), std::move(get), std::move(set), false});
    return *this;
  }
  [[nodiscard]] const Entry* find(const std::string& name) const {
    for (const auto& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }
  [[nodiscard]] std::string names() const {
    std::string out;
    for (const auto& e : entries_) out += (out.empty() ? "" : ", ") + e.name;
    return out.empty() ? "none" : out;
  }

  std::string command_;
  std::function<O()> defaults_;
  std::vector<Entry> entries_;
};

}  // namespace whirl::python
