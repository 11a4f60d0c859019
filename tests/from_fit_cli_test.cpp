// `fit --out` writes the covariance of the fitted coefficients ([aero.stall.fit]) and the case
// reader reads it back as the fit's JSON printed it, or refuses a table that is not a
// covariance; `study` draws `from_fit` inputs from it, records the inadmissible draws as
// rejected rows and counts them, gives the same file with one or two threads, and refuses bad
// from_fit entries with the file, the key and the value; the shipped fitted case is what the
// shipped fit writes (issue 14).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "case_file.hpp"
#include "cli_runner.hpp"
#include "identification/onera_fit.hpp"
#include "study_file.hpp"
#include "study_mpi.hpp"

namespace {

using stallflutter::testing::read_csv;
using stallflutter::testing::read_text;
using stallflutter::testing::shipped_case;

class FromFitCliTest : public stallflutter::testing::CliRunnerTest {
 protected:
  FromFitCliTest() : CliRunnerTest("stallflutter_from_fit_cli_test_") {}

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // The measured NACA 0012 loop's fit of docs/identification.md, 5.3 (0.1 s), written to
  // fitted.toml; its JSON.
  nlohmann::json fit_mcalister() const {
    const std::string loop = std::string(STALLFLUTTER_SOURCE_DIR) + "/data/mcalister-frame-10022-cl.csv";
    return run_json({"fit", shipped_case("stall-flutter-lco.toml"), loop, "--motion", loop + ":12:9.9:0.098",
                     "--admissible", "--set", "aero.lift.a0_per_rad=6.283185307179586", "--set",
                     "aero.polar.stall_angle_deg=14", "--set", "aero.polar.lift_deviation_slope_per_rad=10", "--out",
                     path("fitted.toml")});
  }

  // A study of the fitted file drawing from its covariance: the linear speeds only (fast).
  std::string study(int samples, const std::string& inputs_extra = "", const std::string& top = "") const {
    const std::string p = path("study.toml");
    std::ofstream(p) << "case = \"fitted.toml\"\n"
                     << top << "[sampling]\nmethod = \"monte_carlo\"\nsamples = " << samples
                     << "\nseed = 3\n\n[analyses]\nlinear = true\n\n[[inputs]]\nfrom_fit = \"fitted.toml\"\n"
                     << inputs_extra;
    return p;
  }
};

TEST_F(FromFitCliTest, TheFittedFileKeepsTheCovarianceOfTheFitsJsonToItsPrintedDigits) {
  const nlohmann::json j = fit_mcalister();
  ASSERT_EQ(j.at("termination"), "converged") << j.dump(2);
  const stallflutter::Case c = stallflutter::load_case(path("fitted.toml"));
  ASSERT_TRUE(c.stall_fit.has_value());
  const auto& fit = *c.stall_fit;
  ASSERT_EQ(fit.parameters, j.at("parameters").get<std::vector<std::string>>());
  EXPECT_EQ(fit.degrees_of_freedom, j.at("degrees_of_freedom").get<int>());
  const auto& covariance = j.at("covariance");
  ASSERT_EQ(fit.covariance.size(), covariance.size());
  for (std::size_t r = 0; r < covariance.size(); ++r) {
    ASSERT_EQ(fit.covariance[r].size(), covariance[r].size());
    for (std::size_t k = 0; k < covariance[r].size(); ++k) {
      // Both print the shortest text that reads back to the same double: equal, not close.
      EXPECT_EQ(fit.covariance[r][k], covariance[r][k].get<double>()) << r << "," << k;
    }
    // The standard errors are the diagonal's roots (the JSON prints both).
    const std::string name = fit.parameters[r];
    EXPECT_NEAR(std::sqrt(fit.covariance[r][r]), j["coefficients"][name]["standard_error"].get<double>(),
                1e-12 * std::sqrt(fit.covariance[r][r]));
  }
  // The fitted file still runs as a case.
  EXPECT_EQ(run({"linear", path("fitted.toml")}).exit_code, 0);
}

TEST_F(FromFitCliTest, TheCaseReaderRefusesAFitTableThatIsNotACovariance) {
  fit_mcalister();
  const std::string text = read_text(path("fitted.toml"));
  auto refused_with = [&](const std::string& from, const std::string& to, const std::string& message) {
    std::string t = text;
    ASSERT_NE(t.find(from), std::string::npos) << from;
    t.replace(t.find(from), from.size(), to);
    std::ofstream(path("bad.toml")) << t;
    try {
      (void)stallflutter::load_case(path("bad.toml"));
      ADD_FAILURE() << "not refused: " << message;
    } catch (const stallflutter::CaseError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(message));
      EXPECT_THAT(e.what(), ::testing::HasSubstr(path("bad.toml")));
    }
  };
  refused_with("parameters = [\"r10\"", "parameters = [\"r11\"", "aero.stall.fit.parameters = [ 'r11', 'r12'");
  refused_with("parameters = [\"r10\", \"r12\"", "parameters = [\"r10\", \"r10\"", "\"r10\" appears twice");
  // C_12 = 0.5 against C_21 = -0.0215: not symmetric.
  refused_with(", -0.021481263323916307,", ", 0.5,", "aero.stall.fit.covariance = ");
  refused_with(", -0.021481263323916307,", ", 0.5,", "covariance[1][2] = 0.5 and covariance[2][1] = -0.02148126332391631 differ");
  refused_with("degrees_of_freedom = 51", "degrees_of_freedom = 0", "aero.stall.fit.degrees_of_freedom = 0");
  refused_with("degrees_of_freedom = 51", "degrees_of_freedom = 51\nsigma = 1", "unknown key 'aero.stall.fit.sigma'");
  refused_with("parameters = [\"r10\", \"r12\", \"r20\", \"r22\", \"r30\", \"r32\"]",
               "parameters = [\"r10\", \"r12\", \"r20\", \"r22\", \"r30\"]", "expected 5 rows");
}

TEST_F(FromFitCliTest, TheRejectedDrawsAreTheRowsWithStatusRejectedAndLeaveTheStatistics) {
  fit_mcalister();
  // Up to a 60 deg alpha limit the deviation reaches |dC| = 8, where r10 + r12 dC^2 < 0 for
  // about one draw in ten: the base case makes those draws inadmissible.
  const std::string s = study(40, "", "set = [\"simulation.alpha_limit_deg=60\"]\n");
  const nlohmann::json j = run_json({"study", s, "--out", path("s.csv"), "--threads", "2"});
  const stallflutter::testing::Csv csv = read_csv(path("s.csv"));  // the hash line is its "header"
  ASSERT_EQ(csv.rows.size(), 41u);  // the header, 40 samples
  long rejected = 0, ok = 0;
  for (std::size_t r = 1; r < csv.rows.size(); ++r) {
    const std::string& status = csv.rows[r].at(1);
    if (status == "rejected") {
      ++rejected;
      std::string line;
      for (const std::string& cell : csv.rows[r]) line += cell + ",";
      EXPECT_THAT(line, ::testing::HasSubstr("draw rejected: inadmissible ONERA stall coefficients"));
    }
    if (status == "ok") ++ok;
  }
  EXPECT_GT(rejected, 0);
  EXPECT_EQ(j.at("rejected").get<long>(), rejected);
  ASSERT_EQ(j.at("from_fit").size(), 1u);
  EXPECT_EQ(j["from_fit"][0]["rejected"].get<long>(), rejected);
  EXPECT_EQ(j["from_fit"][0]["draws"].get<long>(), 40);
  EXPECT_EQ(j.at("refused").get<long>(), 0);
  // The rejected draws are not in the statistics: not counted, not missing.
  const nlohmann::json& onset = j["outputs"]["stall_onset_speed_m_s"];
  EXPECT_EQ(onset["count"].get<long>() + onset["missing"].get<long>(), ok);
  // The same file with one thread.
  ASSERT_EQ(run({"study", s, "--out", path("one.csv"), "--threads", "1"}).exit_code, 0);
  EXPECT_EQ(read_text(path("one.csv")), read_text(path("s.csv")));
  // The text summary says so too.
  std::filesystem::remove(path("one.csv"));
  const stallflutter::testing::RunResult text = run({"study", s, "--out", path("one.csv")});
  EXPECT_THAT(text.out, ::testing::HasSubstr("inputs[1] (from_fit = \"fitted.toml\"): " + std::to_string(rejected) +
                                              " of 40 draws rejected"));
}

TEST_F(FromFitCliTest, BadFromFitEntriesAreRefusedWithTheFileTheKeyAndTheValue) {
  fit_mcalister();
  run_failing({"study", study(4, "distribution = \"normal\"\n")}, 2,
              "study.toml: inputs[1].from_fit = \"fitted.toml\" and inputs[1].distribution are both given");
  run_failing({"study", study(4, "\n[[inputs]]\nkey = \"aero.stall.r20\"\ndistribution = \"uniform\"\nlower = 0.2\nupper = 0.3\n")},
              2, "study.toml: inputs[2] gives aero.stall.r20, which inputs[1] (from_fit = \"fitted.toml\") gives already");
  std::filesystem::copy_file(shipped_case("stall-flutter-lco.toml"), path("plain.toml"));
  (void)study(4);
  std::ofstream(path("study.toml"), std::ios::app) << "\n[[inputs]]\nfrom_fit = \"plain.toml\"\n";
  run_failing({"study", path("study.toml")}, 2,
              "study.toml: inputs[2].from_fit = \"plain.toml\": " + path("plain.toml") + " has no [aero.stall.fit] table");
  run_failing({"study", study(4, "\n[[inputs]]\nfrom_fit = \"missing.toml\"\n")}, 2,
              "study.toml: inputs[2].from_fit = \"missing.toml\": the fitted file does not load: cannot open case file");
}

TEST_F(FromFitCliTest, TheShippedFittedCaseIsWhatTheShippedFitWritesAndItsStudyDrawsAllSix) {
  // cases/mcalister-fitted.toml's header gives the command that made it: run again, the same
  // coefficients and covariance (to 1e-9 relative, the documented fit's agreement across
  // builds, docs/identification.md 5.3).
  fit_mcalister();
  const stallflutter::Case shipped = stallflutter::load_case(shipped_case("mcalister-fitted.toml"));
  const stallflutter::Case again = stallflutter::load_case(path("fitted.toml"));
  ASSERT_TRUE(shipped.stall_fit && again.stall_fit);
  EXPECT_EQ(shipped.stall_fit->parameters, again.stall_fit->parameters);
  EXPECT_EQ(shipped.stall_fit->degrees_of_freedom, 51);
  const auto a = stallflutter::to_array(shipped.model.aero.stall), b = stallflutter::to_array(again.model.aero.stall);
  for (std::size_t k = 0; k < 6; ++k) EXPECT_NEAR(a[k], b[k], 1e-9 * std::abs(b[k])) << k;
  for (std::size_t r = 0; r < 6; ++r) {
    for (std::size_t c = 0; c < 6; ++c) {
      const double v = again.stall_fit->covariance[r][c];
      EXPECT_NEAR(shipped.stall_fit->covariance[r][c], v, 1e-9 * std::abs(v) + 1e-15) << r << "," << c;
    }
  }
  const stallflutter::StudyDefinition study = stallflutter::load_study(shipped_case("study-mcalister-fit.toml"));
  ASSERT_EQ(study.fit_groups.size(), 1u);
  EXPECT_EQ(study.sample_inputs().dimension(), 6);
  EXPECT_EQ(study.inputs.front().key, "aero.stall.r10");
}

TEST(StudySamplePacking, ARejectedSampleKeepsItsGroupThroughMpisBytes) {
  stallflutter::StudySample s;
  s.index = 4;
  s.rejected_group = 1;
  s.message = "rejected";
  const std::optional<stallflutter::StudySample> back =
      stallflutter::unpack_study_sample(stallflutter::pack_study_sample(s));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->rejected_group, 1);
  EXPECT_TRUE(back->rejected());
}

}  // namespace
