// The uncertainty study's LCO outputs from the HB-N branch and its stability loss (issue 14):
// the hbn amplitude at a speed is HB-N solved there (against HB-N started independently from
// the time-domain cycle); the stability-lost speed is where the branch's points change from
// stable to unstable (a synthetic branch, and the case's branch continued directly); `study
// --plot` draws PNG and SVG, refuses other types, and its band is the quantiles of the file's
// amplitudes; bad [analyses] keys are refused with the file, the key and the value.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "studies/bifurcation_study.hpp"
#include "studies/lco_branch.hpp"
#include "studies/speed_sweep.hpp"
#include "studies/uncertainty_study.hpp"
#include "test_cases.hpp"

namespace stallflutter {
namespace {

using stallflutter::testing::read_text;
using stallflutter::testing::shipped_case;
using ::testing::HasSubstr;

// The report's wing at 8 deg with input 0 as its torsion frequency (rad/s).
StudyCaseBuilder torsion_frequency_builder() {
  return [](const std::vector<double>& x, StudyCase* c, std::string*) {
    c->model = testing::stall_flutter_wing();
    c->model.structure.cantilever.torsion_frequency_rad_s = x[0];
    return true;
  };
}

Distribution values(std::vector<double> v) {
  Distribution d;
  d.kind = DistributionKind::kList;
  d.values = std::move(v);
  return d;
}

std::vector<StudySample> run_samples(const UncertaintyStudyOptions& o, const Distribution& input) {
  std::vector<StudySample> samples;
  const UncertaintyStudyResult r = run_uncertainty_study(o, {input}, torsion_frequency_builder(), {},
                                                         [&](const StudySample& s) { samples.push_back(s); });
  EXPECT_TRUE(r.usable()) << r.BriefReport();
  return samples;
}

// The settled time-domain cycle of the wing (torsion frequency w) at u, as a study's run.
SweepPoint time_domain_cycle(double w, double u) {
  ModelDefinition m = testing::stall_flutter_wing();
  m.structure.cantilever.torsion_frequency_rad_s = w;
  SimulationOptions run;
  run.record_history = false;
  SweepOptions sweep;
  sweep.threads = 1;
  const SpeedSweepResult r = sweep_time_domain(m, {u}, Disturbance{}, run, sweep);
  EXPECT_TRUE(r.usable());
  return r.points.at(0);
}

TEST(StudyHbnOutputs, TheAmplitudeAndFrequencyAtASpeedAreThoseOfHbnStartedFromTheTimeDomainCycleThere) {
  // Two torsion frequencies, the cycle at 12 and 14 m/s by HB-8 from the sample's branch. The
  // same HB-N solution reached from another start (the settled time-domain cycle at that speed,
  // as crosscheck starts it): Newton's tolerances (residual and step 1e-10) leave the amplitude
  // and frequency equal to far better than 1e-8 relative.
  UncertaintyStudyOptions o;
  o.analyses.linear = false;
  o.analyses.lco_speeds_m_s = {12.0, 14.0};
  o.analyses.lco_method = LcoMethod::kHbn;
  o.analyses.harmonics = 8;
  o.analyses.stability = true;
  o.sampling.samples = 2;
  o.threads = 2;
  const std::vector<StudySample> samples = run_samples(o, values({150.0, 158.0}));
  ASSERT_EQ(samples.size(), 2u);
  for (const StudySample& s : samples) {
    ASSERT_TRUE(s.ok) << s.message;
    for (std::size_t k = 0; k < 2; ++k) {
      const double u = o.analyses.lco_speeds_m_s[k];
      EXPECT_EQ(s.outcomes[k], "limit_cycle") << "sample " << s.index << " at " << u;
      const SweepPoint td = time_domain_cycle(s.inputs[0], u);
      ASSERT_EQ(td.summary.outcome, Outcome::kLimitCycle);
      ModelDefinition m = testing::stall_flutter_wing();
      m.structure.cantilever.torsion_frequency_rad_s = s.inputs[0];
      const HbnResult hbn = solve_hbn_from_cycle(m, u, td.summary.cycle, 8);
      ASSERT_TRUE(hbn.converged()) << hbn.BriefReport();
      const double amplitude = s.outputs[3 * k], frequency = s.outputs[3 * k + 1], stable = s.outputs[3 * k + 2];
      EXPECT_NEAR(amplitude, hbn.alpha_amplitude_deg, 1e-8 * hbn.alpha_amplitude_deg) << "at " << u;
      // For the record (--gtest_output=xml): HB-8 against the time domain's first harmonic.
      ::testing::Test::RecordProperty(fmt::format("hb8_minus_td_alpha_amplitude_relative_{}_{}", s.index, u),
                                      fmt::format("{:.3g}", amplitude / td.summary.cycle.alpha_deg.first_harmonic - 1.0));
      EXPECT_NEAR(frequency, hbn.frequency_hz, 1e-8 * hbn.frequency_hz) << "at " << u;
      // The time domain settled into it: a stable cycle.
      EXPECT_EQ(stable, 1.0) << "at " << u;
    }
  }
}

LcoBranchPoint point(double u, bool stable, double mu) {
  LcoBranchPoint p;
  p.speed_m_s = u;
  p.q2_amplitude = 0.01;
  p.stability_known = true;
  p.stable = stable;
  p.largest_multiplier = mu;
  return p;
}

TEST(StudyStabilityLoss, ASyntheticBranchLosesItsStabilityWhereTheMultiplierCrossesOneOrAtTheFold) {
  BifurcationBranch b;
  b.down.points = {point(12.0, true, 0.5), point(11.0, true, 0.4), point(10.0, true, 0.3)};
  // |mu| - 1 from -0.2 at 13 m/s to +0.2 at 14 m/s: zero at 13.5 m/s.
  b.up.points = {point(12.0, true, 0.5), point(13.0, true, 0.8), point(14.0, false, 1.2), point(15.0, false, 1.3)};
  EXPECT_NEAR(stability_lost_speed(b, 10.0, 16.0), 13.5, 1e-12);
  // The unstable point out of the range: no change inside it.
  EXPECT_TRUE(std::isnan(stability_lost_speed(b, 10.0, 13.2)));
  // A second change lower down, on the other half: the lowest one (0.9 -> 1.1: 10.5 m/s).
  b.down.points = {point(12.0, true, 0.5), point(11.0, true, 0.9), point(10.0, false, 1.1)};
  EXPECT_NEAR(stability_lost_speed(b, 10.0, 16.0), 10.5, 1e-12);
  // Turning back at a fold: its speed, whatever the multipliers say.
  b.down.points = {point(12.0, true, 0.5)};
  b.up.points = {point(12.0, true, 0.5), point(13.0, true, 0.9), point(13.5, true, 0.99), point(13.4, false, 1.01),
                 point(13.0, false, 1.1)};
  b.up.fold_speeds_m_s = {13.55};
  EXPECT_NEAR(stability_lost_speed(b, 10.0, 16.0), 13.55, 1e-12);
  // Unstable to stable is no loss; all stable neither.
  b.up.points = {point(12.0, false, 1.1), point(13.0, true, 0.9)};
  b.up.fold_speeds_m_s.clear();
  EXPECT_TRUE(std::isnan(stability_lost_speed(b, 10.0, 16.0)));
}

TEST(StudyStabilityLoss, TheStudysSpeedIsWhereTheCasesBranchContinuedDirectlyChangesFromStableToUnstable) {
  // The report's wing's branch loses its stability a little above 16 m/s (sweep --method hb over
  // 10..20 m/s). The study continues it over 14..17 m/s (steps of at most 0.0825 m/s, a fortieth
  // of its widened range); here it is continued up from the time-domain cycle at 14 m/s in steps
  // of 0.025 m/s, and the change located between the first stable point and the unstable one
  // after it in the same way (|mu| - 1 interpolated). Each location lies within its bracket: the
  // two agree to within the sum of the two steps.
  UncertaintyStudyOptions o;
  o.analyses.linear = false;
  o.analyses.lco_speeds_m_s = {14.0, 17.0};
  o.analyses.stability_loss = true;
  o.analyses.lco_method = LcoMethod::kHbn;
  o.sampling.samples = 1;
  const std::vector<StudySample> samples = run_samples(o, values({154.6}));
  ASSERT_EQ(samples.size(), 1u);
  const std::vector<std::string> names = study_output_names(o.analyses);
  ASSERT_EQ(names.back(), "stability_lost_speed_m_s");
  const double study = samples[0].outputs.back();

  const SweepPoint td = time_domain_cycle(154.6, 14.0);
  ASSERT_EQ(td.summary.outcome, Outcome::kLimitCycle);
  const ModelDefinition m = testing::stall_flutter_wing();
  const HbnResult start = solve_hbn_from_cycle(m, 14.0, td.summary.cycle, 8);
  ASSERT_TRUE(start.converged()) << start.BriefReport();
  LcoBranchOptions bo;
  bo.harmonics = 8;
  bo.stability = true;
  bo.continuation.max_step = bo.continuation.initial_step = 0.025;
  bo.continuation.parameter_min = 14.0;
  bo.continuation.parameter_max = 17.0;
  bo.continuation.max_points = 1000;
  const LcoBranch up = continue_lco_branch(m, 14.0, start.solution, 1.0, bo);
  ASSERT_TRUE(up.usable()) << up.BriefReport();
  ASSERT_TRUE(up.fold_speeds_m_s.empty()) << "a fold: this test locates a multiplier's crossing";
  double direct = NAN;
  for (std::size_t i = 0; i + 1 < up.points.size() && std::isnan(direct); ++i) {
    const LcoBranchPoint &a = up.points[i], &b = up.points[i + 1];
    if (a.stability_known && b.stability_known && a.stable && !b.stable) {
      const double t = (a.largest_multiplier - 1.0) / (a.largest_multiplier - b.largest_multiplier);
      direct = a.speed_m_s + t * (b.speed_m_s - a.speed_m_s);
    }
  }
  ASSERT_TRUE(std::isfinite(direct)) << up.BriefReport();
  EXPECT_GT(direct, 15.5);
  EXPECT_LT(direct, 17.0);
  EXPECT_NEAR(study, direct, 0.0825 + 0.025);
  ::testing::Test::RecordProperty("study_m_s", fmt::format("{:.6f}", study));
  ::testing::Test::RecordProperty("direct_m_s", fmt::format("{:.6f}", direct));
}

class StudyPlotTest : public testing::CliRunnerTest {
 protected:
  StudyPlotTest() : CliRunnerTest("stallflutter_study_plot_test_") {}

  // The shipped study with `samples` samples, its case by absolute path, its [analyses] table
  // replaced by `analyses`.
  std::string study(int samples, const std::string& analyses) const {
    std::string text = read_text(shipped_case("study-stall-flutter.toml"));
    text.replace(text.find("samples = 64"), 12, "samples = " + std::to_string(samples));
    text.replace(text.find("case = \"stall-flutter-lco.toml\""), 31,
                 "case = \"" + shipped_case("stall-flutter-lco.toml") + "\"");
    const std::size_t from = text.find("[analyses]"), to = text.find("[[inputs]]");
    text.replace(from, to - from, "[analyses]\n" + analyses + "\n");
    const std::string path = (dir_ / "study.toml").string();
    std::ofstream(path) << text;
    return path;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }
};

TEST_F(StudyPlotTest, PlotWritesANonEmptyPngAndSvgAndRefusesAJpgNamingTheFlag) {
  if (!have_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const std::string s = study(4, "linear = true\nlco_speeds_m_s = [12.0, 14.0]\nstability = true");
  ASSERT_EQ(run({"study", s, "--out", path("a.csv"), "--plot", path("a.png")}).exit_code, 0);
  const std::string png = read_text(path("a.png"));
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  ASSERT_EQ(run({"study", s, "--out", path("b.csv"), "--plot", path("b.svg")}).exit_code, 0);
  EXPECT_THAT(read_text(path("b.svg")), HasSubstr("<svg"));
  // Refused before anything runs: no samples file.
  run_failing({"study", s, "--out", path("c.csv"), "--plot", path("c.jpg")}, 2, "--plot");
  EXPECT_FALSE(std::filesystem::exists(path("c.csv")));
  EXPECT_FALSE(std::filesystem::exists(path("c.csv.part")));
  EXPECT_FALSE(std::filesystem::exists(path("c.jpg")));
}

// Hyndman and Fan's type 7: linear between the order statistics at (n - 1) p.
double type7_quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

TEST_F(StudyPlotTest, TheBandIsTheQuantilesOfTheAmplitudesInTheFileAtEachSpeed) {
  const std::string s = study(12, "linear = false\nlco_speeds_m_s = [10.0, 12.0, 14.0]");
  const nlohmann::json j = run_json({"study", s, "--out", path("s.csv")});
  const testing::Csv csv = testing::read_csv(path("s.csv"));  // its header is the hash line
  ASSERT_EQ(csv.rows.size(), 13u);
  const std::vector<std::string>& header = csv.rows[0];
  ASSERT_TRUE(j.contains("lco_amplitude_band"));
  const nlohmann::json& band = j["lco_amplitude_band"];
  ASSERT_EQ(band.size(), 3u);
  for (const nlohmann::json& b : band) {
    const double u = b["speed_m_s"].get<double>();
    const std::string name = "alpha_amplitude_deg_at_" + std::to_string(static_cast<int>(u));
    const auto column = static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
    ASSERT_LT(column, header.size()) << name;
    std::vector<double> amplitudes;
    for (std::size_t r = 1; r < csv.rows.size(); ++r) {
      if (!csv.rows[r][column].empty()) amplitudes.push_back(testing::number(csv.rows[r][column]));
    }
    EXPECT_EQ(b["cycles"].get<std::size_t>(), amplitudes.size()) << name;
    if (amplitudes.empty()) {
      EXPECT_TRUE(b["q50"].is_null());
      continue;
    }
    // The file's 12 significant digits are what both read.
    for (const auto& [key, p] : {std::pair{"q5", 0.05}, std::pair{"q50", 0.5}, std::pair{"q95", 0.95}}) {
      const double q = type7_quantile(amplitudes, p);
      EXPECT_NEAR(b[key].get<double>(), q, 1e-12 * std::abs(q)) << name << " " << key;
    }
  }
  // At 12 and 14 m/s every sample is past its stall onset: a cycle each.
  EXPECT_EQ(band[1]["cycles"].get<int>(), 12);
  EXPECT_EQ(band[2]["cycles"].get<int>(), 12);
}

TEST_F(StudyPlotTest, AnUnknownLcoMethodAndHarmonicsOutOfRangeAreRefusedWithTheFileTheKeyAndTheValue) {
  run_failing({"study", study(2, "lco_speeds_m_s = [12.0]\nlco_method = \"spectral\"")}, 2,
              "study.toml: analyses.lco_method = \"spectral\" is not allowed (\"time_domain\" or \"hbn\")");
  run_failing({"study", study(2, "lco_speeds_m_s = [12.0]\nlco_method = \"hbn\"\nharmonics = 0")}, 2,
              "study.toml: analyses.harmonics = 0 is not allowed (an integer from 1 to 64");
  run_failing({"study", study(2, "lco_speeds_m_s = [12.0]\nlco_method = \"hbn\"\nharmonics = 65")}, 2,
              "analyses.harmonics = 65 is not allowed");
  run_failing({"study", study(2, "lco_speeds_m_s = [12.0]\nlco_method = \"hbn\"\nharmonics = 2.5")}, 2,
              "analyses.harmonics = 2.5 is not allowed");
  run_failing({"study", study(2, "lco_speeds_m_s = [12.0]\nstability_loss = true")}, 2,
              "analyses.stability_loss needs two lco_speeds_m_s or more");
}

using StudyHbnCliTest = StudyPlotTest;

TEST_F(StudyHbnCliTest, OnAStripCaseTheInterpolatedBranchIsHbnAtTheSpeedAsHbMethodHbnSolvesIt) {
  // cases/stall-flutter-strip.toml at a root angle of 8.05 deg and 8 stations, HB-4. The strip branch's points
  // carry no HB-N state: the study interpolates linearly between the two that bracket U, steps
  // h of at most 0.026 m/s (a fortieth of the widened range 11.98..13.02). Its error, h^2 / 8
  // |A''| with |A''| below 2 deg/(m/s)^2 (the amplitude grows 2.3 deg from 12 to 13 m/s, nearly
  // linearly, measured at 16 stations), stays below 2e-4 deg: 1e-4 relative holds it, against `hb --method hbn` started
  // from the time-domain cycle at U. At 8 stations instead of the case's 16: the same check in a
  // quarter of the time (6.5 s against 25 s; the HB-N's unknowns grow with the stations).
  std::string wing = read_text(shipped_case("stall-flutter-strip.toml"));
  const std::string stations = "strip_stations = 16";
  ASSERT_NE(wing.find(stations), std::string::npos);
  wing.replace(wing.find(stations), stations.size(), "strip_stations = 8");
  const std::string wing_path = path("wing.toml");
  std::ofstream(wing_path) << wing;
  const std::string s = path("strip.toml");
  std::ofstream(s) << "case = \"" << wing_path << "\"\n"
                   << "[sampling]\nsamples = 1\n[analyses]\nlinear = false\nlco_speeds_m_s = [12.0, 13.0]\n"
                   << "lco_method = \"hbn\"\nharmonics = 4\nstability = false\n"
                   << "[[inputs]]\nkey = \"geometry.root_angle_deg\"\ndistribution = \"list\"\nvalues = [8.05]\n";
  ASSERT_EQ(run({"study", s, "--out", path("strip.csv")}).exit_code, 0);
  const testing::Csv csv = testing::read_csv(path("strip.csv"));  // its header is the hash line
  ASSERT_EQ(csv.rows.size(), 2u);
  const std::vector<std::string>& header = csv.rows[0];
  const std::vector<std::string>& row = csv.rows[1];
  for (const char* u : {"12", "13"}) {
    auto cell = [&](const std::string& name) {
      const auto c = static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
      EXPECT_LT(c, row.size()) << name;
      return c < row.size() ? row[c] : std::string();
    };
    EXPECT_EQ(cell(std::string("outcome_at_") + u), "limit_cycle");
    const double amplitude = testing::number(cell(std::string("alpha_amplitude_deg_at_") + u));
    const double frequency = testing::number(cell(std::string("frequency_hz_at_") + u));
    const nlohmann::json hb = run_json({"hb", wing_path, "--method", "hbn", "--speed", u,
                                        "--harmonics", "4", "--set", "geometry.root_angle_deg=8.05"});
    const double expected = hb["monitor_alpha_amplitude_deg"].get<double>();
    EXPECT_NEAR(amplitude, expected, 1e-4 * expected) << "at " << u;
    EXPECT_NEAR(frequency, hb["frequency_hz"].get<double>(), 1e-4 * frequency) << "at " << u;
  }
}

}  // namespace
}  // namespace stallflutter
