// `wri timeseries`: one steady period of the shooting reference, its CSV columns and exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace {

using wri::test::run_wri;
using wri::test::source_path;

TEST(TimeseriesCli, PrintsOnePeriod) {
  const auto r = run_wri("timeseries " + source_path("validation/cases/thesis-bilinear.json") +
                         " --frequency 20.5 --base-amplitude 0.075e-3 --samples 64");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time_s,z_m,x_m,accel_m_per_s2,force_N");
  int rows = 0;
  double t_last = -1.0, x_max = 0.0;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 5u) << line;
    EXPECT_GT(v[0], t_last);
    t_last = v[0];
    x_max = std::max(x_max, std::abs(v[2]));
    ++rows;
  }
  EXPECT_EQ(rows, 64);
  EXPECT_LT(t_last, 1.0 / 20.5);
  // |X/Y| about 1.41 at 20.5 Hz (first harmonic); the peak of x(t) is of that order.
  EXPECT_GT(x_max / 0.075e-3, 1.2);
  EXPECT_LT(x_max / 0.075e-3, 1.7);
}

TEST(TimeseriesCli, ForceExcitation) {
  const auto r = run_wri("timeseries " + source_path("validation/cases/bouc-wen-benchmark.json") +
                         " --frequency 35 --force 2 --samples 16");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')), "time_s,z_m,x_m,accel_m_per_s2,force_N");
}

TEST(TimeseriesCli, BadInput) {
  const std::string sys = source_path("validation/cases/thesis-bilinear.json");
  EXPECT_EQ(run_wri("timeseries " + sys + " --frequency 20").code, 2);  // no excitation
  EXPECT_EQ(run_wri("timeseries " + sys + " --frequency 20 --base-amplitude 1e-4 --force 1").code, 2);
  EXPECT_EQ(run_wri("timeseries " + sys + " --frequency -3 --base-amplitude 1e-4").code, 2);
  EXPECT_EQ(run_wri("timeseries " + sys + " --frequency 20 --base-amplitude 0").code, 2);
  EXPECT_EQ(run_wri("timeseries /nonexistent.json --frequency 20 --base-amplitude 1e-4").code, 3);
}

}  // namespace
