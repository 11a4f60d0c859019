// The CLI on the Bristol rig cases (issue 12): the refusals that name the key, and HB-1 refused
// where it does not model the structure.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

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

TEST_F(RigCliTest, HbnAndTheTimeDomainAgreeOnTheRigsCubicSpringCycle) {
  // Model 1 at 17 m/s, between the fold and the Hopf point: the stable cycle of the
  // quadratic + cubic pitch spring. Two methods on the same equations: the settled time-domain
  // cycle (CVODE at the case's tolerances) and HB-8 started from it; the attached-flow cycle is
  // smooth, so its harmonics decay geometrically and N = 8 leaves far less than the 1e-6 relative
  // allowed here for the time domain's tolerance.
  const nlohmann::json j = run_json({"crosscheck", shipped_case("bristol-rig-model-1.toml"), "--speed", "17", "--set",
                                     "disturbance.q2=0.08"});
  ASSERT_TRUE(j["td"]["available"].get<bool>());
  ASSERT_TRUE(j["hb"]["available"].get<bool>());
  const double f_td = j["td"]["frequency_hz"].get<double>(), f_hb = j["hb"]["frequency_hz"].get<double>();
  EXPECT_NEAR(f_hb, f_td, 1e-6 * f_td);
  EXPECT_TRUE(j["hb_report"].is_null());  // HB-1 does not model the spring: left out
}

TEST_F(RigCliTest, PitchFreeplayIsRefusedWhereItCannotBeAndCrosscheckedWhereItCan) {
  run_failing({"linear", shipped_case("freeplay-section.toml"), "--set",
               "structure.typical_section.pitch_freeplay_gap_deg=-1"},
              2, "structure.typical_section.pitch_freeplay_gap_deg = -1: must be >= 0 (deg)");
  run_failing({"hb", shipped_case("freeplay-section.toml"), "--set", "aero.polar.kind=break_point", "--amplitude",
               "0.03"},
              2, "pitch freeplay");
  // The freeplay cycle at 5 m/s: HB-8 against the settled time domain. Freeplay's corners make
  // HB-N converge algebraically (tests/freeplay_test.cpp: 7e-5 in the frequency at N = 5 and 9e-6
  // at N = 10 on the free oscillator), so 2e-4 relative allows N = 8 with the aerodynamics' coupling.
  const nlohmann::json j = run_json({"crosscheck", shipped_case("freeplay-section.toml")});
  ASSERT_TRUE(j["td"]["available"].get<bool>());
  ASSERT_TRUE(j["hb"]["available"].get<bool>());
  const double f_td = j["td"]["frequency_hz"].get<double>(), f_hb = j["hb"]["frequency_hz"].get<double>();
  EXPECT_NEAR(f_hb, f_td, 2e-4 * f_td);
  EXPECT_TRUE(j["hb_report"].is_null());
}

}  // namespace
