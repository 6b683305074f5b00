// whirl models [NAME]: the bundled models, and one model's parameters with units and descriptions.

#include <iomanip>
#include <memory>

#include "cli.hpp"

namespace whirl::cli {

void register_models_command(CLI::App& app, std::vector<std::pair<CLI::App*, Runner>>& commands) {
  auto* sub = app.add_subcommand("models", "list the bundled models, or show one model's parameters (units, descriptions)");
  auto name = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  sub->add_option("name", *name, "a bundled model name or a model file: show its DOFs and parameters");
  sub->add_flag("--json", *json, "print one JSON object on stdout instead of the text");
  commands.emplace_back(sub, [name, json] {
    if (name->empty()) {
      Json list = Json::array();
      for (const auto& path : bundled_models()) {
        const Model m = Model::from_file(path);
        list.push_back({{"name", path.stem().string()}, {"file", path.string()}, {"description", m.description()}});
      }
      if (*json) {
        print_json({{"models", list}});
      } else {
        for (const auto& m : list)
          std::cout << std::left << std::setw(24) << m["name"].get<std::string>() << ' '
                    << m["description"].get<std::string>() << "\n    " << m["file"].get<std::string>() << '\n';
      }
      return kOk;
    }
    const Model m = load_model(*name);
    Json parameters = Json::array();
    for (const auto& p : m.parameters())
      parameters.push_back({{"name", p.name}, {"value", p.value}, {"unit", p.unit}, {"description", p.description},
                            {"derived", p.derived}, {"expression", p.expression}});
    if (*json) {
      print_json({{"name", m.name()}, {"file", m.origin()}, {"description", m.description()}, {"parameters", parameters}});
      return kOk;
    }
    std::cout << m.name() << ": " << m.description() << "\n  file " << m.origin() << "\n  DOFs:";
    for (const auto& d : m.dofs()) std::cout << ' ' << d.name << " (" << d.unit << ')';
    std::cout << "\n  parameters (SI; derived ones cannot be --set):\n";
    for (const auto& p : m.parameters())
      std::cout << "    " << std::left << std::setw(10) << p.name << std::right << std::setw(14) << std::setprecision(6)
                << p.value << ' ' << std::left << std::setw(10) << p.unit << std::right << ' '
                << (p.derived ? "= " + p.expression + ": " : "") << p.description << '\n';
    return kOk;
  });
}

}  // namespace whirl::cli
