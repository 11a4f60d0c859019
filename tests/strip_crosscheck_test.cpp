// The time domain -> HB-N strategy of strip cases (studies/strip_harmonic) and `crosscheck` on a
// strip case (issue 11): the settled time-domain cycle of a 2 + 2-mode, 8-station stall case
// against HB-N climbing to 16 harmonics (two independent methods on the same model), the
// refusals of the options, and the command line.

#include "studies/strip_harmonic.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "cli_runner.hpp"

namespace stallflutter {
namespace {

// The 2 + 2-mode wing of cases/stall-flutter-strip.toml at `stations` stations.
Case strip_case(int stations) {
  return load_case(testing::shipped_case("stall-flutter-strip.toml"),
                   {"aero.strip_stations=" + std::to_string(stations)});
}

TEST(StripCrosscheck, SettledCycleAndHbnAgreeToTheIssueTolerancesBySixteenHarmonicsAtEightStations) {
  // The issue's validation: 1e-6 in frequency and 1e-4 in the modal amplitudes by N = 16. The
  // time domain runs at rtol 1e-10 and is settled to 1e-9 from cycle to cycle
  // (crosscheck_simulation_options), so its own error is far below both; HB-16's truncation was
  // measured at ~1e-8 in frequency and ~1e-5 in the amplitudes (docs/model.md 4.2).
  const Case c = strip_case(8);
  CrosscheckOptions options;
  options.harmonics = 16;
  options.simulation = simulation_options_at(c, 12.0);
  options.simulation.duration_s = 120.0;
  const StripCrosscheckResult r = run_strip_crosscheck(c.model, *c.strip, 12.0, c.disturbance, options);
  ASSERT_TRUE(r.usable()) << r.BriefReport();
  ASSERT_TRUE(r.hb_available) << r.BriefReport();
  EXPECT_EQ(r.hbn.final().solution.harmonics, 16);
  ASSERT_EQ(r.modal_amplitude_differences.size(), 4u);
  EXPECT_LT(std::abs(r.frequency_difference), 1e-6) << r.BriefReport();
  for (double d : r.modal_amplitude_differences) EXPECT_LT(std::abs(d), 1e-4) << r.BriefReport();
  EXPECT_LT(std::abs(r.monitor_alpha_amplitude_difference), 1e-4) << r.BriefReport();
  // The climb went through N = 1, 2, 4, 8, 16, and HB-1 is far off (the stall parts' higher
  // harmonics matter): the comparison measures HB-N, not the time domain against itself.
  ASSERT_EQ(r.hbn.climb.size(), 5u);
  const StripHbnResult& hb1 = r.hbn.climb.front();
  EXPECT_EQ(hb1.solution.harmonics, 1);
  EXPECT_GT(std::abs(hb1.modal_amplitudes[1] / r.td_modal_amplitudes[1] - 1.0),
            10.0 * std::abs(r.worst_modal_amplitude_difference));
}

TEST(StripHbnFromTimeDomain, RefusesInvalidOptionsNamingTheFieldWithoutRunning) {
  const Case c = strip_case(4);
  const SimulationOptions simulation = simulation_options_at(c, 12.0);
  auto refused = [&](const StripHbnClimbOptions& options, const std::string& sentence) {
    const StripHbnClimb r = strip_hbn_from_time_domain(c.model, *c.strip, 12.0, c.disturbance, simulation, options);
    EXPECT_EQ(r.termination, StripHbnClimbTermination::kInvalidOptions);
    EXPECT_NE(r.message.find(sentence), std::string::npos) << r.message;
    EXPECT_TRUE(r.climb.empty());
    EXPECT_EQ(r.run.summary.steps, 0);
  };
  StripHbnClimbOptions options;
  options.harmonics = 0;
  refused(options, "StripHbnClimbOptions::harmonics = 0 must be >= 1");
  options = {};
  options.max_iterations = 0;
  refused(options, "StripHbnClimbOptions::max_iterations = 0 must be >= 1");
  options = {};
  options.harmonics = 16;
  options.cycle_samples = 20;
  refused(options, "StripHbnClimbOptions::cycle_samples = 20 must be >= 8 and >= 2 (harmonics + 1) = 34");
  CrosscheckOptions crosscheck;
  crosscheck.harmonics = 0;
  const StripCrosscheckResult x = run_strip_crosscheck(c.model, *c.strip, 12.0, c.disturbance, crosscheck);
  EXPECT_EQ(x.termination, CrosscheckTermination::kInvalidOptions);
  EXPECT_NE(x.message.find("CrosscheckOptions::harmonics = 0"), std::string::npos) << x.message;
}

class StripCrosscheckCliTest : public testing::CliRunnerTest {
 protected:
  StripCrosscheckCliTest() : CliRunnerTest("stallflutter_strip_crosscheck_cli_test_") {}
};

TEST_F(StripCrosscheckCliTest, CrosscheckOnAStripCaseComparesEveryModeAndWritesTheTable) {
  // 4 stations, HB-8: its truncation is ~1e-5 (docs/model.md 4.2), the time domain's error at
  // the cross-check's tolerances ~1e-9: agreement to 1e-4 in every row, and against `hb
  // --method hbn`'s own HB-8 (started from the case's looser cycle, same solution) to 1e-6.
  const std::string strip = testing::shipped_case("stall-flutter-strip.toml");
  const std::vector<std::string> set = {"--set", "aero.strip_stations=4"};
  std::vector<std::string> args = {"crosscheck", strip, "--speed", "12", "--harmonics", "8",
                                   "--out", (dir_ / "table.csv").string()};
  args.insert(args.end(), set.begin(), set.end());
  const nlohmann::json j = run_json(args);
  EXPECT_EQ(j["strip_modes"], 4);
  EXPECT_EQ(j["strip_stations"], 4);
  ASSERT_TRUE(j["hb"].is_object()) << j.dump();
  EXPECT_EQ(j["hb"]["harmonics"], 8);
  EXPECT_TRUE(j["hb_report"].is_null());
  EXPECT_NE(j["hb_report_message"].get<std::string>().find("two-mode"), std::string::npos);
  ASSERT_EQ(j["td"]["modal_amplitudes"].size(), 4u);
  ASSERT_EQ(j["hb"]["modal_amplitudes"].size(), 4u);
  const nlohmann::json& d = j["relative_difference"]["hb"];
  EXPECT_LT(std::abs(d["frequency"].get<double>()), 1e-4);
  ASSERT_EQ(d["modal_amplitudes"].size(), 4u);
  for (const nlohmann::json& x : d["modal_amplitudes"]) EXPECT_LT(std::abs(x.get<double>()), 1e-4);
  EXPECT_LT(std::abs(d["monitor_alpha_amplitude"].get<double>()), 1e-4);
  EXPECT_EQ(d["q2_amplitude"], d["modal_amplitudes"][1]);

  std::vector<std::string> hb = {"hb", strip, "--method", "hbn", "--speed", "12", "--harmonics", "8"};
  hb.insert(hb.end(), set.begin(), set.end());
  const nlohmann::json h = run_json(hb);
  EXPECT_NEAR(h["frequency_hz"].get<double>() / j["hb"]["frequency_hz"].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(h["q2_amplitude"].get<double>() / j["hb"]["modal_amplitudes"][1].get<double>(), 1.0, 1e-6);

  // The settled cycle's Floquet stability, against `simulate`'s of the cycle it settles into at
  // the case's own (looser) tolerances: the same verdict, |mu| to 1e-4 (the two cycles differ by
  // their settle tolerances, 1e-9 against the case's).
  const nlohmann::json& stability = j["td"]["stability"];
  ASSERT_TRUE(stability.is_object()) << j["td"].dump();
  ASSERT_EQ(stability["ok"], true) << stability.dump();
  std::vector<std::string> simulate = {"simulate", strip, "--speed", "12"};
  simulate.insert(simulate.end(), set.begin(), set.end());
  const nlohmann::json sim = run_json(simulate);
  ASSERT_EQ(sim["stability"]["ok"], true) << sim.dump();
  EXPECT_EQ(stability["stable"], sim["stability"]["stable"]);
  EXPECT_EQ(stability["stable"], true);
  EXPECT_NEAR(stability["largest_multiplier_modulus"].get<double>(),
              sim["stability"]["largest_multiplier_modulus"].get<double>(), 1e-4);

  const testing::Csv csv = testing::read_csv(dir_ / "table.csv");
  EXPECT_EQ(csv.header, "quantity,unit,time_domain,hb,hb_report");
  ASSERT_EQ(csv.rows.size(), 11u);  // frequency, reduced frequency, 4 x (mean, amplitude), alpha
  EXPECT_EQ(csv.rows[9][0], "q4_amplitude1");
  EXPECT_EQ(csv.rows[10][0], "alpha_monitor_amplitude1");
  EXPECT_TRUE(csv.rows[10][4].empty());

  args = {"crosscheck", strip, "--speed", "12", "--harmonics", "8", "--set", "aero.strip_stations=4"};
  const testing::RunResult text = run(args);
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("Strip theory: 4 modes, 4 stations"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("q4 amplitude 1"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("Stability         stable (largest Floquet multiplier"), std::string::npos) << text.out;
}

TEST_F(StripCrosscheckCliTest, CrosscheckOnAStripCaseRefusesAnImpulseNamingTheCaseFile) {
  // The strip run does not take an impulse disturbance (as `simulate`): bad input, exit 2.
  const std::string strip = testing::shipped_case("stall-flutter-strip.toml");
  run_failing({"crosscheck", strip, "--speed", "12", "--set", "aero.strip_stations=4", "--set",
               "disturbance.impulse_q1_rate_per_s=1"},
              2, "stall-flutter-strip.toml");
}

TEST_F(StripCrosscheckCliTest, CrosscheckOfAStripCaseThatDecaysIsASolverFailureSayingSo) {
  // At 5 m/s the 4-station wing decays to its static equilibrium (below its flutter speed):
  // nothing to compare, exit 3, as the two-mode cross-check.
  run_failing({"crosscheck", testing::shipped_case("stall-flutter-strip.toml"), "--speed", "5", "--set",
               "aero.strip_stations=4"},
              3, "no limit cycle at 5 m/s to cross-check: the time domain decayed");
}

}  // namespace
}  // namespace stallflutter
