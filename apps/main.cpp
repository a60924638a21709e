// wri: command-line front end. Only this folder prints.
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>

#include <fmt/core.h>

#include "command.hpp"
#include "wri/core/input_error.hpp"

namespace wri::app {

std::vector<Command>& command_registry() {
  static std::vector<Command> commands;
  return commands;
}

std::vector<double> parse_number_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size() || !std::isfinite(v))
      throw CLI::ValidationError(option, fmt::format("'{}' is not a number (in '{}')", item, text));
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace wri::app

int main(int argc, char** argv) {
  using namespace wri::app;
  CLI::App app{"wri: frequency-domain nonlinear response of wire rope isolators"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "wri 0.1.0");
  std::map<CLI::App*, std::function<int()>> runners;
  for (auto& c : command_registry()) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    runners[sub] = c.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const wri::InputError& e) {
      fmt::print(stderr, "wri {}: error: {}\n", sub->get_name(), e.what());
      return kBadInput;
    } catch (const std::invalid_argument& e) {
      fmt::print(stderr, "wri {}: error: {}\n", sub->get_name(), e.what());
      return kBadInput;
    } catch (const CLI::Error& e) {
      fmt::print(stderr, "wri {}: error: {}\n", sub->get_name(), e.what());
      return kUsage;
    } catch (const std::exception& e) {
      fmt::print(stderr, "wri {}: internal error: {}\n", sub->get_name(), e.what());
      return kInternal;
    }
  }
  return kUsage;
}
