// A command run in this process (apps/command_context.hpp, run_subcommand in apps/commands.hpp:
// the Python module's way in) and a run's stop request (SimulationOptions::stop).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "command_context.hpp"
#include "command_support.hpp"
#include "commands.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/static_equilibrium.hpp"
#include "simulation/time_simulation.hpp"
#include "studies/linear_analysis.hpp"

namespace stallflutter {
namespace {

const std::string kLco = std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/stall-flutter-lco.toml";

/// What run_subcommand prints into a context with `case_override` (may be null).
std::string captured(const std::vector<std::string>& arguments, const Case* case_override = nullptr) {
  std::ostringstream out;
  CommandContext context;
  context.output = &out;
  context.case_override = case_override;
  const ScopedCommandContext scope(context);
  EXPECT_EQ(run_subcommand(arguments), kExitOk);
  return out.str();
}

TEST(CommandContextTest, ACommandRunInProcessPrintsIntoTheContextWhatTheLibraryComputes) {
  const nlohmann::json j = nlohmann::json::parse(captured({"linear", kLco, "--json"}));
  const Case c = load_case(kLco);
  const LinearAnalysis direct = analyse_linear(c.model, default_linear_analysis_options(c.model, false));
  ASSERT_TRUE(direct.eigenvalue.found);
  EXPECT_EQ(j["flutter_speed_m_s"].get<double>(), direct.eigenvalue.speed_m_s);  // the same computation
  EXPECT_EQ(j["divergence_speed_m_s"].get<double>(), direct.divergence_speed_m_s);
}

TEST(CommandContextTest, TheContextsCaseIsTheOneTheCommandWorksOn) {
  // The file's root angle is 8 deg; the case handed over has 6: the static angle at 10 m/s is
  // that of a 6-deg wing, computed here independently of the command.
  const Case six = load_case(kLco, {"geometry.root_angle_deg=6"});
  const nlohmann::json j = nlohmann::json::parse(captured({"static", kLco, "--speeds", "10:10:1", "--json"}, &six));
  const StaticEquilibrium e = solve_static_equilibrium(AeroelasticSystem(six.model, 10.0), six.simulation.alpha_limit_rad);
  ASSERT_TRUE(e.found());
  EXPECT_NEAR(j["points"][0]["alpha_deg"].get<double>(), e.alpha_reference * 180.0 / 3.141592653589793, 1e-12);
  const nlohmann::json from_file = nlohmann::json::parse(captured({"static", kLco, "--speeds", "10:10:1", "--json"}));
  EXPECT_GT(from_file["points"][0]["alpha_deg"].get<double>() - j["points"][0]["alpha_deg"].get<double>(), 1.5);
}

TEST(CommandContextTest, AParseErrorIsThrownWithTheCommandLinesMessage) {
  try {
    captured({"static", kLco});
    FAIL() << "no exception";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--speeds is required"), std::string::npos) << e.what();
  }
  EXPECT_THROW(captured({"simulat", kLco}), UsageError);
  EXPECT_THROW(captured({"static", kLco, "--speeds", "5:1:3"}), UsageError);
}

TEST(CommandContextTest, OutsideAContextTheReportGoesToStandardOutputAndNothingStops) {
  EXPECT_EQ(current_command_context(), nullptr);
  EXPECT_EQ(&command_output(), &std::cout);
  EXPECT_FALSE(command_stop());
  EXPECT_FALSE(simulation_options_at(load_case(kLco), 12.0).stop);
}

TEST(SimulationStopTest, ARunAskedToStopEndsAsFailedSayingSoBeforeItsEnd) {
  const Case c = load_case(kLco);
  SimulationOptions options = simulation_options_at(c, 14.0);
  options.early_stop = false;
  options.duration_s = 1000.0;
  options.record_history = false;
  int asked = 0;
  options.stop = [&asked] { return ++asked > 3; };  // the first check is before the run
  const SimulationSummary s = simulate(c.model, 14.0, c.disturbance, options);
  EXPECT_EQ(s.outcome, Outcome::kFailed);
  EXPECT_NE(s.termination.find("stopped on request"), std::string::npos) << s.termination;
  EXPECT_EQ(asked, 4);
  // Three checks at the cadence of 2000 step callbacks, one per step and one per event stop at a
  // kink: at most 3 x 2000 integrator steps, and not far fewer (the kinks are a few per cycle of
  // about a hundred steps); far short of 1000 s.
  EXPECT_LE(s.steps, 6000);
  EXPECT_GT(s.steps, 5000);
  EXPECT_LT(s.end_time_s, 100.0);
}

TEST(SimulationStopTest, AStopThatNeverAsksChangesNothing) {
  const Case c = load_case(kLco);
  SimulationOptions options = simulation_options_at(c, 14.0);
  const SimulationSummary plain = simulate(c.model, 14.0, c.disturbance, options);
  options.stop = [] { return false; };
  const SimulationSummary asked = simulate(c.model, 14.0, c.disturbance, options);
  ASSERT_EQ(plain.outcome, Outcome::kLimitCycle);
  EXPECT_EQ(asked.outcome, plain.outcome);
  EXPECT_EQ(asked.steps, plain.steps);
  EXPECT_EQ(asked.cycle.frequency_hz, plain.cycle.frequency_hz);
  EXPECT_EQ(asked.final_state, plain.final_state);
}

TEST(SimulationStopTest, ARunStoppedBeforeItStartsTakesNoStep) {
  const Case c = load_case(kLco);
  SimulationOptions options = simulation_options_at(c, 14.0);
  options.stop = [] { return true; };
  const SimulationSummary s = simulate(c.model, 14.0, c.disturbance, options);
  EXPECT_EQ(s.outcome, Outcome::kFailed);
  EXPECT_EQ(s.steps, 0);
  EXPECT_NE(s.termination.find("before the run"), std::string::npos) << s.termination;
}

}  // namespace
}  // namespace stallflutter
