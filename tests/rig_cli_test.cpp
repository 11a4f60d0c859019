// The CLI on the Bristol rig cases (issue 12): the refusals that name the key, and HB-1 refused
// where it does not model the structure.

#include <gtest/gtest.h>

#include <string>

#include "cli_runner.hpp"

namespace {

using stallflutter::testing::shipped_case;

class RigCliTest : public stallflutter::testing::CliRunnerTest {
 protected:
  RigCliTest() : CliRunnerTest("stallflutter_rig_cli_test_") {}
};

TEST_F(RigCliTest, BothFormsOfTheSectionAreRefusedWithExitTwoNamingTheKeys) {
  run_failing({"linear", shipped_case("bristol-rig-model-1.toml"), "--set",
               "structure.typical_section.frequency_ratio=0.5"},
              2, "structure.typical_section.frequency_ratio (the nondimensional form) and");
}

TEST_F(RigCliTest, AHeaveMassBelowTheWingMassIsRefusedWithExitTwo) {
  run_failing({"linear", shipped_case("bristol-rig-model-2.toml"), "--set", "structure.typical_section.heave_mass_kg=5"},
              2, "structure.typical_section.heave_mass_kg = 5: must be >= structure.typical_section.wing_mass_kg");
}

TEST_F(RigCliTest, TheReportsHb1RefusesAPolynomialSpring) {
  run_failing({"hb", shipped_case("bristol-rig-model-1.toml"), "--set", "aero.polar.kind=break_point", "--amplitude",
               "0.03"},
              2, "polynomial spring");
  run_failing({"hb", shipped_case("bristol-rig-model-1.toml"), "--amplitude", "0.03"}, 2, "the polar is linear");
}

}  // namespace
