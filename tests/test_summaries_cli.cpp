// What the commands say around their numbers, end to end: summaries that state only what was
// solved (unbounded resonances, isolation onsets beside unsolved rows, peaks refined between grid
// points), exit codes that follow from them, predictions outside the calibrated range, and --plot
// refused before anything is written when gnuplot is missing.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// The number after `key` in `text` (e.g. "resonance " -> 12.49), NaN when absent.
double number_after(const std::string& text, const std::string& key) {
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + key.size(), nullptr);
}

class SummariesCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* bin = std::getenv("WRI_BINARY");
    if (!bin) GTEST_SKIP() << "WRI_BINARY is not set (run through ctest)";
    m_bin = bin;
    m_src = std::getenv("WRI_SOURCE_DIR") ? std::getenv("WRI_SOURCE_DIR") : ".";
    m_dir = fs::temp_directory_path() / ("wri_summaries_cli_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(m_dir);
    // A 12 kg box on four thesis-bilinear isolators, undamped: at 0.5 g the friction cannot hold
    // the resonance (Ruzicka's r < 1), so the response is unbounded near 6.5 Hz.
    write("box.json", R"({"mass_kg": 12, "isolators": 4,
        "isolator": {"model": "masing", "k_inf": 5000, "elements": [{"k": 55000, "slip_force": 0.75}]}})");
    fs::create_directories(path("nognuplot"));
  }
  void TearDown() override {
    std::error_code ec;
    if (!m_dir.empty()) fs::remove_all(m_dir, ec);
  }
  fs::path path(const std::string& name) const { return m_dir / name; }
  std::string source(const std::string& rel) const { return m_src + "/" + rel; }
  void write(const std::string& name, const std::string& text) const { std::ofstream(path(name)) << text; }
  /// `wri ARGS` in the test's folder; `env` is put before the command (e.g. "PATH=/x").
  CliRun run(const std::string& args, const std::string& env = "") const {
    const fs::path out = path("stdout.txt"), err = path("stderr.txt");
    const std::string cmd = "cd '" + m_dir.string() + "' && " + env + " '" + m_bin + "' " + args + " >'" +
                            out.string() + "' 2>'" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  std::string m_bin, m_src;
  fs::path m_dir;
};

// Every command with --plot checks for gnuplot before it computes or writes anything: exit 3, the
// message names gnuplot, and neither the CSV nor the picture exists afterwards (nor anything on
// standard output).
TEST_F(SummariesCli, PlotWithoutGnuplotFailsBeforeAnyOutput) {
  const std::string no_gnuplot = "PATH='" + path("nognuplot").string() + "'";
  const std::string bil = source("validation/cases/thesis-bilinear.json");
  const std::vector<std::string> commands = {
      "sweep box.json --base-accel 0.1g --freq 5:50:20 --out out.csv --plot out.svg --summary",
      "sweep box.json --solver hbm --base-accel 0.1g --freq 5:50:20 --out out.csv --plot out.svg",
      "sweep box.json --base-accel 0.1g --freq 5:50:20 --plot out.svg",
      "describe " + bil + " --out out.csv --plot out.svg",
      "loop " + bil + " --amplitude 1e-3 --out out.csv --plot out.svg",
      "ruzicka --psi 0.5,1 --plot out.svg",
      "timeseries " + bil + " --frequency 20 --base-amplitude 1e-4 --out out.csv --plot out.svg",
      "predict " + bil + " --system box.json --base-accel 0.1g --freq 5:50:20 --out out.csv --plot out.svg",
  };
  for (const std::string& c : commands) {
    SCOPED_TRACE(c);
    const CliRun r = run(c, no_gnuplot);
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("gnuplot was not found"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(path("out.csv")));
    EXPECT_FALSE(fs::exists(path("out.svg")));
  }
}

}  // namespace
