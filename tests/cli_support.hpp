#pragma once
// Running the built wri program from a test: WRI_BINARY and WRI_SOURCE_DIR are set by CTest
// (cmake/WriTargets.cmake).
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace wri::test {

struct CliRun {
  int code = -1;      ///< exit code, -1 when the program did not exit normally
  std::string out;    ///< standard output
  std::string err;    ///< standard error
};

/// A file of the source tree, by its path relative to the root.
inline std::string source_path(const std::string& relative) {
  return std::string(std::getenv("WRI_SOURCE_DIR")) + "/" + relative;
}

/// Runs `wri ARGS` (ARGS as a shell would split them) and captures both streams.
inline CliRun run_wri(const std::string& args) {
  const std::filesystem::path err =
      std::filesystem::temp_directory_path() / ("wri_test_stderr_" + std::to_string(::getpid()));
  const std::string cmd = std::string(std::getenv("WRI_BINARY")) + " " + args + " 2>" + err.string();
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  std::filesystem::remove(err);
  return r;
}

/// The whole content of a file ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace wri::test
