// `sweep` on a strip-theory case (issue 11): the time-domain runs of cases/stall-flutter-strip.toml
// over a speed range, each settled cycle with its Floquet stability, in the two-mode sweep's
// columns; every row against `simulate` at its speed (the same run: to the last digit), and the
// verdict against the settled time domain (a cycle the run settled into is stable).

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace {

using stallflutter::testing::Csv;
using stallflutter::testing::read_csv;
using stallflutter::testing::shipped_case;

class StripSweepTest : public stallflutter::testing::CliRunnerTest {
 protected:
  StripSweepTest() : CliRunnerTest("stallflutter_strip_sweep_test_") {}
};

TEST_F(StripSweepTest, SweepOnAStripCaseRunsEverySpeedWithTheStabilityOfEachSettledCycle) {
  const std::string strip = shipped_case("stall-flutter-strip.toml");
  const std::string csv = (dir_ / "sweep.csv").string();
  const nlohmann::json j =
      run_json({"sweep", strip, "--speeds", "6:12:3", "--integrator", "cvode", "--threads", "2", "--out", csv});
  ASSERT_EQ(j["rows"].size(), 3u);
  // The linear points of strip theory are `linear`'s on the same case (the same searches; the
  // bracketing stops at a relative width of about 1e-10, so 1e-8 is ample). Stall flutter: the
  // cycles lie below the linear flutter speed, above the stall onset.
  const nlohmann::json linear = run_json({"linear", strip});
  ASSERT_TRUE(j["linear_flutter_speed_m_s"].is_number());
  const double flutter = linear["flutter_speed_m_s"].get<double>();
  EXPECT_NEAR(j["linear_flutter_speed_m_s"].get<double>(), flutter, 1e-8 * flutter);
  const double divergence = linear["divergence_speed_m_s"].get<double>();
  EXPECT_NEAR(j["divergence_speed_m_s"].get<double>(), divergence, 1e-8 * divergence);
  const double onset = linear["stall_onset_speed_m_s"].get<double>();
  EXPECT_NEAR(j["stall_onset_speed_m_s"]["8"].get<double>(), onset, 1e-8 * onset);
  for (const nlohmann::json& row : j["rows"]) {
    const double speed = row["speed_m_s"].get<double>();
    const nlohmann::json s =
        run_json({"simulate", strip, "--speed", std::to_string(static_cast<int>(speed))});
    // The same run as `simulate`: outcome, frequency, the second mode's amplitude, stability.
    EXPECT_EQ(row["outcome"], s["outcome"]) << speed;
    EXPECT_EQ(row["method"], "td");
    if (row["outcome"] == "limit_cycle") {
      EXPECT_DOUBLE_EQ(row["frequency_hz"].get<double>(), s["frequency_hz"].get<double>()) << speed;
      EXPECT_DOUBLE_EQ(row["q2_amplitude"].get<double>(), s["q2_amplitude"].get<double>()) << speed;
      ASSERT_TRUE(s["stability"].is_object()) << speed;
      EXPECT_EQ(row["stable"], s["stability"]["stable"]) << speed;
      // The time domain settled into it: it attracts, so the multipliers must say stable.
      EXPECT_EQ(row["stable"], true) << speed;
    } else {
      EXPECT_TRUE(row["stable"].is_null()) << speed;  // no cycle, no claim
    }
  }
  EXPECT_EQ(j["rows"][0]["outcome"], "decayed");      // 6 m/s, below the flutter speed
  EXPECT_EQ(j["rows"][2]["outcome"], "limit_cycle");  // 12 m/s, the case's cycle
  const Csv table = read_csv(csv);
  EXPECT_EQ(table.header,
            "root_angle_deg,speed_m_s,method,outcome,frequency_hz,alpha_mean_deg,alpha_amplitude_deg,q2_amplitude,"
            "stable,beyond_divergence,mean_alpha_past_limit");
  EXPECT_EQ(table.rows.size(), 3u);
}

TEST_F(StripSweepTest, ContinuedStripSweepStartsEachRunFromThePreviousEndState) {
  // --continue from 12 down to 11 m/s: both settle on the cycle (the LCO branch is there at
  // both), and the continued run reaches the same cycle as the independent one (its settled
  // amplitude to the settle tolerance, 1e-5 relative, times a few).
  const std::string strip = shipped_case("stall-flutter-strip.toml");
  const nlohmann::json continued =
      run_json({"sweep", strip, "--speeds", "11:12:2", "--integrator", "cvode", "--continue", "--descending"});
  const nlohmann::json independent = run_json({"sweep", strip, "--speeds", "11:12:2", "--integrator", "cvode"});
  ASSERT_EQ(continued["rows"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    ASSERT_EQ(continued["rows"][i]["outcome"], "limit_cycle") << i;
    ASSERT_EQ(independent["rows"][i]["outcome"], "limit_cycle") << i;
    const double a = continued["rows"][i]["q2_amplitude"].get<double>();
    const double b = independent["rows"][i]["q2_amplitude"].get<double>();
    EXPECT_NEAR(a, b, 1e-4 * std::abs(b)) << i;
    EXPECT_EQ(continued["rows"][i]["stable"], true) << i;
  }
}

TEST_F(StripSweepTest, TheHarmonicBalanceBranchOfAStripCaseStartsAtTheSettledCycleAndIsStableAboveIt) {
  // --method both at 8 stations, HB-4: the branch starts from the cycle settled at 10 m/s, so its
  // first point is that cycle to HB-4's truncation (2.5e-5 in frequency and 7e-5 in alpha's
  // amplitude measured at 16 stations; bound 1e-3), and every point up to 12 m/s is stable where
  // its Floquet verdict is known (the time domain settles at every speed there).
  const nlohmann::json j =
      run_json({"sweep", shipped_case("stall-flutter-strip.toml"), "--set", "aero.strip_stations=8", "--speeds",
                "10:12:3", "--method", "both", "--harmonics", "4", "--threads", "2"});
  const nlohmann::json* td = nullptr;
  std::vector<const nlohmann::json*> hb;
  for (const nlohmann::json& row : j["rows"]) {
    if (row["method"] == "td" && row["speed_m_s"].get<double>() == 10.0) td = &row;
    if (row["method"] == "hb") hb.push_back(&row);
  }
  ASSERT_NE(td, nullptr);
  ASSERT_EQ((*td)["outcome"], "limit_cycle");
  ASSERT_GE(hb.size(), 10u) << j.dump();
  const nlohmann::json& first = *hb.front();
  EXPECT_DOUBLE_EQ(first["speed_m_s"].get<double>(), 10.0);
  for (const char* key : {"frequency_hz", "alpha_amplitude_deg", "q2_amplitude"}) {
    const double a = first[key].get<double>(), b = (*td)[key].get<double>();
    EXPECT_NEAR(a / b, 1.0, 1e-3) << key;
  }
  int known = 0;
  for (const nlohmann::json* row : hb) {
    EXPECT_GE((*row)["speed_m_s"].get<double>(), 10.0 - 1e-9);
    EXPECT_LE((*row)["speed_m_s"].get<double>(), 12.0 + 1e-9);
    if ((*row)["stable"].is_null()) continue;
    ++known;
    EXPECT_EQ((*row)["stable"], true) << (*row)["speed_m_s"];
  }
  EXPECT_GE(known, static_cast<int>(hb.size()) / 2);
  EXPECT_TRUE(j["hb_branches"].is_object() || j["hb_branches"].is_array()) << j["hb_branches"].dump();
}

}  // namespace
