// wri: command-line front end. Only this folder prints.
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <regex>
#include <unistd.h>

#include <fmt/core.h>

#include "command.hpp"
#include "wri/core/body_excitation.hpp"
#include "sweep_common.hpp"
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

Vec3 parse_base_direction(const std::string& text, const std::string& option) {
  std::vector<double> v;
  try {
    v = parse_number_list(text, option);
  } catch (const CLI::ValidationError&) {
    throw InputError(fmt::format("{} {}: not three finite numbers; give x,y,z", option, text));
  }
  if (v.size() != 3) throw InputError(fmt::format("{} {}: expected three numbers x,y,z", option, text));
  try {
    return unit_direction({v[0], v[1], v[2]}, "the direction");
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{} {}: {}", option, text, e.what()));
  }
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
        throw wri::InputError(
            fmt::format("{} {}: is an input of this run and would be overwritten; choose another "
                        "output file",
                        option, path));
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].second.empty() && outputs[j].second != "-" && same(path, outputs[j].second))
        throw wri::InputError(fmt::format("{} and {} name the same file {}; give each output its own file",
                                          outputs[j].first, option, path));
  }
}

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// "wri swep": the nearest command, or the list when none is near.
std::string unknown_command_message(const std::string& given) {
  std::string best, all;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : command_registry()) {
    all += (all.empty() ? "" : ", ") + c.name;
    const bool prefix = c.name.compare(0, given.size(), given) == 0;
    const std::size_t d = prefix ? 1 : edit_distance(given, c.name);
    if (d < best_d) best_d = d, best = c.name;
  }
  if (best_d <= std::max<std::size_t>(2, given.size() / 3))
    return fmt::format("wri: '{}' is not a command; did you mean 'wri {}'? ('wri --help' lists the commands)\n", given,
                       best);
  return fmt::format("wri: '{}' is not a command; the commands are: {}\n", given, all);
}

/// CLI11's messages as sentences a user can act on.
/// "--frq": the nearest option of `sub`, or empty when none is near.
std::string nearest_option(const CLI::App* sub, const std::string& given) {
  if (!sub || given.size() < 3 || given.compare(0, 2, "--") != 0) return {};
  const std::size_t eq = given.find('=');
  const std::string name = given.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const CLI::Option* opt : sub->get_options())
    for (const std::string& l : opt->get_lnames()) {
      const std::size_t d = edit_distance(name, l);
      if (d < best_d) best_d = d, best = "--" + l;
    }
  return best_d <= std::max<std::size_t>(2, name.size() / 3) ? best : std::string();
}

std::string parse_error_sentence(const CLI::ParseError& e, const CLI::App* sub) {
  const std::string what = e.what();
  std::smatch m;
  if (what == "A subcommand is required") {
    std::string all;
    for (const auto& c : command_registry()) all += (all.empty() ? "" : ", ") + c.name;
    return fmt::format("give a command: wri COMMAND ... (one of {})", all);
  }
  if (std::regex_match(what, m, std::regex("(.+): At Most ([0-9]+) required but received ([0-9]+)")))
    return fmt::format(
        "{} takes {} value but was given {} (the option repeated, or a value split by a space?); "
        "give it once",
        m[1].str(), m[2].str() == "1" ? std::string("one") : m[2].str(), m[3].str());
  if (std::regex_match(what, m, std::regex("(.+): At least ([0-9]+) required but received ([0-9]+)")))
    return fmt::format("{} needs a value", m[1].str());
  if (std::regex_match(what, m, std::regex("(.+): ([0-9]+) required (.*) missing")))
    return fmt::format("{} needs a value", m[1].str());
  if (std::regex_match(what, m, std::regex("Expected exactly ([0-9]+) arguments to (.+), got ([0-9]+)")))
    return fmt::format("{} takes {} value(s) but was given {}", m[2].str(), m[1].str(), m[3].str());
  if (std::regex_match(what, m, std::regex("(.+) excludes (.+)")))
    return fmt::format("{} and {} cannot be given together; give one of them", m[1].str(), m[2].str());
  if (std::regex_match(what, m, std::regex("(.+) requires (.+)")))
    return fmt::format("{} needs {} as well", m[1].str(), m[2].str());
  if (std::regex_match(what, m, std::regex("Could not convert: (.+) = (.*)")))
    return fmt::format("{}: '{}' is not a value this option takes", m[1].str(), m[2].str());
  if (std::regex_match(what, m, std::regex("The following arguments? (was|were) not expected: (.*)"))) {
    const std::string first = m[2].str().substr(0, m[2].str().find(' '));
    const std::string near = nearest_option(sub, first);
    if (!near.empty()) return fmt::format("unknown option {}; did you mean {}?", first, near);
    return fmt::format("unexpected argument(s): {} (an option misspelt, or a value that needs no space?)", m[2].str());
  }
  if (std::regex_match(what, m, std::regex("(.+) is required"))) return fmt::format("{} is required", m[1].str());
  return what;
}

}  // namespace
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
  if (argc > 1 && argv[1][0] != '-') {
    const std::string given = argv[1];
    bool known = false;
    for (const auto& c : command_registry()) known = known || c.name == given;
    if (!known) {
      fmt::print(stderr, "{}", unknown_command_message(given));
      return kUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e) == 0 ? kOk : kUsage;
    const CLI::App* parsed = nullptr;
    for (auto& [sub, run] : runners)
      if (sub->parsed()) parsed = sub;
    if (!parsed) {
      fmt::print(stderr, "wri: error: {}\nRun 'wri --help' for the commands.\n", parse_error_sentence(e, nullptr));
      return kUsage;
    }
    std::string sentence = parse_error_sentence(e, parsed);
    // A required option misspelt is reported as missing: name the misspelling too.
    if (dynamic_cast<const CLI::RequiredError*>(&e))
      for (int i = 2; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) continue;
        const std::size_t eq = arg.find('=');
        const std::string name = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
        bool known = false;
        for (const CLI::Option* opt : parsed->get_options())
          for (const std::string& l : opt->get_lnames()) known = known || l == name;
        const std::string near = known ? std::string() : nearest_option(parsed, arg);
        if (!near.empty()) sentence += fmt::format(" (is {} meant to be {}?)", arg.substr(0, eq), near);
      }
    fmt::print(stderr, "wri {}: error: {}\nRun 'wri {} --help' for its options.\n", parsed->get_name(), sentence,
               parsed->get_name());
    return kUsage;
  }
  for (auto& [sub, run] : runners) {
    if (!sub->parsed()) continue;
    try {
      return run();
    } catch (const wri::InputError& e) {
      fmt::print(stderr, "wri {}: error: {}\n", sub->get_name(), e.what());
      return kBadInput;
    } catch (const wri::study::SettingError& e) {  // a setting given on the command line: a usage error
      fmt::print(stderr, "wri {}: error: {}: {}\n", sub->get_name(), wri::app::sweep::option_of(e.setting()), e.what());
      return kUsage;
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
