// The random-vibration validation section (validation/src/random_validation.cpp), quick settings.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "wri/core/io.hpp"
#include "wri/validation/random_validation.hpp"

namespace {

using namespace wri;

TEST(RandomValidation, SectionHasEveryCaseAndLevelAndUngatedChecks) {
  const std::string dir = std::string(std::getenv("WRI_SOURCE_DIR")) + "/validation/cases/";
  validation::Cases cases;
  cases.thesis_bilinear = io::read_system(dir + "thesis-bilinear.json");
  cases.typeB_masing23 = io::read_system(dir + "typeB-masing23.json");
  cases.bouc_wen_benchmark = io::read_system(dir + "bouc-wen-benchmark.json");
  std::vector<validation::Check> checks;
  const validation::Section s = validation::random_vibration_section(cases, true, checks);
  EXPECT_FALSE(s.heading.empty());
  // both numbers and the error for every row, and the in-band comparison
  for (const char* column : {"| linearised Grms | MC Grms | error acc |", "| below band |", "| error z in band |"})
    EXPECT_NE(s.body.find(column), std::string::npos) << column;
  EXPECT_EQ(checks.size(), 18u);
  for (const char* name : {"thesis-bilinear", "typeB-masing23", "bouc-wen-benchmark"})
    for (const char* level : {"| low |", "| middle |", "| high |"})
      EXPECT_NE(s.body.find(std::string("| ") + name + " " + level), std::string::npos) << name << level;
  for (const auto& c : checks) {
    EXPECT_FALSE(c.gated) << c.name;
    EXPECT_EQ(c.name.rfind("random.", 0), 0u);
  }
}

}  // namespace
