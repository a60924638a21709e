// wri: command-line front end. Only this folder prints.
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <unistd.h>

#include <fmt/core.h>

#include "command.hpp"
#include "plot.hpp"
#include "wri/core/input_error.hpp"
#include "wri/core/io.hpp"

namespace wri::app {

std::vector<Command>& command_registry() {
  static std::vector<Command> commands;
  return commands;
}

void write_output(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    return;
  }
  io::write_file_atomically(path, text);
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

const CLI::Validator& finite_number() {
  static const CLI::Validator v(
      [](std::string& text) -> std::string {
        std::size_t used = 0;
        double x = 0.0;
        try {
          x = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (text.empty() || used != text.size()) return fmt::format("'{}' is not a number", text);
        if (!std::isfinite(x)) return fmt::format("must be a finite number, got '{}'", text);
        return {};
      },
      "FINITE");
  return v;
}

// Declared where it is used (cmd_*.cpp). Checked before any work, so that a long solve never ends in
// "cannot write" (or "gnuplot was not found" for --plot), and an input is never overwritten by an output.
void check_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                   const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  const auto same = [](const std::string& a, const std::string& b) {
    std::error_code ea, eb;
    const fs::path ca = fs::weakly_canonical(fs::absolute(a, ea), ea);
    const fs::path cb = fs::weakly_canonical(fs::absolute(b, eb), eb);
    return !ea && !eb ? ca == cb : a == b;
  };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [option, path] = outputs[i];
    if (path.empty() || path == "-") continue;
    if (option == "--plot") require_gnuplot(path);  // before any output is written
    std::error_code ec;
    if (fs::is_directory(path, ec))
      throw wri::InputError(fmt::format("{} {}: is a folder; give a file name (e.g. {}/out.csv)", option, path, path));
    const fs::path dir = fs::path(path).has_parent_path() ? fs::path(path).parent_path() : fs::path(".");
    if (!fs::is_directory(dir, ec))
      throw wri::InputError(fmt::format("{} {}: folder {} does not exist", option, path, dir.string()));
    if (::access(dir.c_str(), W_OK) != 0)
      throw wri::InputError(fmt::format("{} {}: folder {} is not writable", option, path, dir.string()));
    for (const std::string& in : inputs)
      if (!in.empty() && same(path, in))
        throw wri::InputError(fmt::format("{} {}: is an input of this run and would be overwritten; choose another "
                                          "output file", option, path));
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].second.empty() && outputs[j].second != "-" && same(path, outputs[j].second))
        throw wri::InputError(fmt::format("{} and {} name the same file {}; give each output its own file",
                                          outputs[j].first, option, path));
  }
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
