#pragma once
// The wri program is a set of subcommands, one source file each. A file registers its command
// with a static `Registration`; main() builds the CLI11 parser from the registry, so adding a
// command never touches main.cpp.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "wri/core/body_system.hpp"

namespace wri::app {

/// Exit codes (documented in README.md).
enum ExitCode : int {
  kOk = 0,
  kCheckFailed = 1,   ///< wri validate: a gated check failed (the report is still written)
  kUsage = 2,         ///< bad command line
  kBadInput = 3,      ///< malformed file, impossible parameter, NaN
  kNotConverged = 4,  ///< a solve that converged at no point
  kInternal = 5,      ///< a bug: please report
};

/// `setup` adds the command's options to `sub` and returns the function that runs it.
struct Command {
  std::string name;
  std::string description;
  std::function<std::function<int()>(CLI::App& sub)> setup;
};

std::vector<Command>& command_registry();

struct Registration {
  explicit Registration(Command c) { command_registry().push_back(std::move(c)); }
};

/// Writes `text` to standard output when `path` is "-" or empty, else atomically to the file
/// (wri::io::write_file_atomically: complete or not at all).
void write_output(const std::string& path, const std::string& text);

/// Parses "1,2,3e-3" into numbers; throws CLI::ValidationError naming `option`.
std::vector<double> parse_number_list(const std::string& text, const std::string& option);

/// Parses "x,y,z" into a unit direction. Text that is not three finite numbers, or a zero vector,
/// is bad input (wri::InputError naming `option` and the text: exit 3 in every command).
Vec3 parse_base_direction(const std::string& text, const std::string& option = "--base-direction");

/// CLI11 check for a numeric option: a finite number ("nan", "inf" and text are refused, so a
/// non-finite value can never stand for "not given").
const CLI::Validator& finite_number();

}  // namespace wri::app
