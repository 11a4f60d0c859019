// End-to-end tests of the `crosscheck` subcommand: the settled time-domain cycle of the shipped
// stall-flutter case against HB-N, which solves the same model and must agree with it to the
// truncation of its harmonics, and against the report's HB-1, which must not (its frozen,
// one-harmonic describing functions are known to be off by several per cent). Also the table,
// JSON and CSV forms, a method that is unavailable, and the failures: exit code, message, and
// nothing left at --out. The runs use --harmonics 5 (about 0.3 s each).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "cli_runner.hpp"
#include "json_output.hpp"
#include "stability/floquet.hpp"
#include "studies/crosscheck.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using stallflutter::testing::Csv;
using stallflutter::testing::number;
using stallflutter::testing::read_csv;
using stallflutter::testing::RunResult;
using stallflutter::testing::shipped_case;

constexpr const char* kCsvHeader = "quantity,unit,time_domain,hb,hb_report";

/// The CSV's quantities, in order, and their units.
const std::vector<std::vector<std::string>> kCsvQuantities = {
    {"frequency", "Hz"},        {"reduced_frequency", "1"},  {"q1_mean", "1"},
    {"q1_amplitude1", "1"},     {"q1_phase1", "deg"},        {"q1_amplitude2", "1"},
    {"q1_phase2", "deg"},       {"q2_mean", "1"},            {"q2_amplitude1", "1"},
    {"q2_phase1", "deg"},       {"q2_amplitude2", "1"},      {"q2_phase2", "deg"},
    {"alpha_mean", "deg"},      {"alpha_amplitude1", "deg"}, {"alpha_phase1", "deg"},
    {"alpha_amplitude2", "deg"}, {"alpha_phase2", "deg"}};

/// A CSV quantity's value in a method's JSON object, e.g. "q2_amplitude1" -> q2.amplitude1.
json json_value(const json& method, const std::string& quantity) {
  if (quantity == "frequency") return method.at("frequency_hz");
  if (quantity == "reduced_frequency") return method.at("reduced_frequency");
  const std::size_t underscore = quantity.find('_');
  const std::string signal = quantity.substr(0, underscore);
  std::string key = quantity.substr(underscore + 1);
  if (key.rfind("phase", 0) == 0) key += "_deg";
  return method.at(signal == "alpha" ? "alpha_deg" : signal).at(key);
}

class CrosscheckCommandTest : public stallflutter::testing::CliRunnerTest {
 protected:
  CrosscheckCommandTest() : CliRunnerTest("stallflutter_crosscheck_test_") {}

  [[nodiscard]] std::string out_path() const { return (dir_ / "out.csv").string(); }

  /// The cross-check of the shipped LCO case at 12 m/s with HB-5, plus `extra` arguments.
  [[nodiscard]] static std::vector<std::string> at_12(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"crosscheck", shipped_case("stall-flutter-lco.toml"),
                                     "--speed", "12", "--harmonics", "5"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }

  // A failed run given --out: the exit code, the message, nothing on stdout, and nothing at
  // --out: neither the file nor the temporary (`out.csv.tmp-<pid>`) it is written through.
  void expect_failure(std::vector<std::string> args, int exit_code,
                      const std::string& message) const {
    args.emplace_back("--out");
    args.push_back(out_path());
    run_failing(args, exit_code, message);
    for (const auto& entry : fs::directory_iterator(dir_)) {
      EXPECT_NE(entry.path().filename().string().rfind("out.csv", 0), 0u)
          << "left behind: " << entry.path();
    }
  }
};

TEST_F(CrosscheckCommandTest, Hb5AgreesWithTheSettledCycleAndHb1DoesNot) {
  const json j = run_json(at_12());
  const json& td = j.at("td");
  const json& hb = j.at("hb");
  const json& report = j.at("hb_report");
  ASSERT_TRUE(hb.is_object()) << j.at("hb_message");
  ASSERT_TRUE(report.is_object()) << j.at("hb_report_message");
  EXPECT_TRUE(j.at("hb_message").is_null());
  EXPECT_TRUE(j.at("hb_report_message").is_null());
  EXPECT_DOUBLE_EQ(td.at("speed_m_s").get<double>(), 12.0);
  EXPECT_EQ(td.at("stability").at("stable"), true) << td.dump();
  EXPECT_EQ(hb.at("harmonics").get<int>(), 5);
  EXPECT_EQ(hb.at("termination").get<std::string>(), "converged");
  EXPECT_EQ(report.at("termination").get<std::string>(), "converged");

  // HB-5 solves the model the time domain integrates, so what separates them is the truncation
  // at 5 harmonics (HB-64 agrees with the same cycle to about 1e-8) plus the time domain's own
  // error (rtol 1e-10, settled to 1e-9). Measured: 0.8e-4 in the frequency, 3.7e-4 in q2's first
  // harmonic. The bounds leave a factor of 5 to 10 for other platforms and integrator versions,
  // and still fail a too coarse balance: HB-2 misses the frequency by 2.6e-3, HB-1 q2 by 18 %.
  const json& rd = j.at("relative_difference");
  EXPECT_LT(std::abs(rd.at("hb").at("frequency").get<double>()), 1e-3) << rd;
  EXPECT_LT(std::abs(rd.at("hb").at("q2_amplitude").get<double>()), 2e-3) << rd;
  // The report's HB-1 (frozen r1, r2, r3, the first harmonic of the deviation only) is a
  // different approximation: measured +11 % in q2's amplitude here. Between 1 % and 30 %: off by
  // several per cent, as it is known to be, yet the same cycle.
  const double report_q2 = rd.at("hb_report").at("q2_amplitude").get<double>();
  EXPECT_GT(report_q2, 0.01) << rd;
  EXPECT_LT(report_q2, 0.30) << rd;

  // The relative differences are those of the printed values.
  EXPECT_NEAR(rd.at("hb").at("frequency").get<double>(),
              hb.at("frequency_hz").get<double>() / td.at("frequency_hz").get<double>() - 1.0,
              1e-12);
  EXPECT_NEAR(rd.at("hb_report").at("q2_amplitude").get<double>(),
              report.at("q2").at("amplitude1").get<double>() /
                      td.at("q2").at("amplitude1").get<double>() -
                  1.0,
              1e-12);

  // Phases are relative to q2's first harmonic: zero for q2 itself, in every method.
  EXPECT_NEAR(td.at("q2").at("phase1_deg").get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(hb.at("q2").at("phase1_deg").get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(report.at("q2").at("phase1_deg").get<double>(), 0.0, 1e-9);
  // HB-1 has no second harmonic: null, not zero.
  EXPECT_TRUE(report.at("q2").at("amplitude2").is_null());
  EXPECT_TRUE(report.at("alpha_deg").at("phase2_deg").is_null());
  // The transform's bookkeeping: whole periods, a clean cycle.
  EXPECT_GE(td.at("periods").get<int>(), 1);
  EXPECT_GE(td.at("samples_per_period").get<int>(), 64);
  EXPECT_GT(td.at("cycles").get<int>(), 0);
  EXPECT_GE(td.at("leakage").get<double>(), 0.0);
  EXPECT_LT(td.at("leakage").get<double>(), 0.05);  // measured 0.0084: the higher harmonics
}

TEST_F(CrosscheckCommandTest, CsvIsTheTableOfTheJson) {
  const json j = run_json(at_12({"--out", out_path()}));
  const Csv csv = read_csv(out_path());
  EXPECT_EQ(csv.header, kCsvHeader);
  ASSERT_EQ(csv.rows.size(), kCsvQuantities.size());
  const char* methods[] = {"td", "hb", "hb_report"};
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const std::vector<std::string>& row = csv.rows[i];
    ASSERT_EQ(row.size(), 5u) << i;
    EXPECT_EQ(row[0], kCsvQuantities[i][0]);
    EXPECT_EQ(row[1], kCsvQuantities[i][1]) << row[0];
    for (std::size_t m = 0; m < 3; ++m) {
      const json expected = json_value(j.at(methods[m]), row[0]);
      if (expected.is_null()) {  // HB-1's second harmonics
        EXPECT_EQ(row[2 + m], "") << row[0] << " " << methods[m];
        continue;
      }
      const double v = expected.get<double>();
      // 12 significant digits in the file.
      EXPECT_NEAR(number(row[2 + m]), v, 1e-11 * std::max(1.0, std::abs(v))) << row[0];
    }
  }
  EXPECT_EQ(csv.rows[10][4], "");  // q2_amplitude2 of HB-1
}

TEST_F(CrosscheckCommandTest, TextIsASideBySideTable) {
  const RunResult r = run(at_12());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* expected :
       {"quantity", "time domain", "HB-N (N=5)", "HB-1 (report)", "HB-N - TD", "HB-1 - TD",
        "frequency (Hz)", "reduced frequency", "q1 mean", "q2 amplitude 1", "alpha phase 2 (deg)",
        "relative, in %", "HB-5: converged", "HB-1: converged", "TD leakage",
        "settled periods of", "cycles", "Stability         stable (largest Floquet multiplier |mu| = 0.3576"}) {
    EXPECT_NE(r.out.find(expected), std::string::npos) << "'" << expected << "' not in:\n" << r.out;
  }
  // HB-1's second harmonic is unavailable: its cells and its differences are "-".
  const std::size_t line = r.out.find("q2 amplitude 2");
  ASSERT_NE(line, std::string::npos);
  const std::string row = r.out.substr(line, r.out.find('\n', line) - line);
  EXPECT_NE(row.find(" - "), std::string::npos) << row;
  EXPECT_EQ(row.back(), '-') << row;
}

TEST_F(CrosscheckCommandTest, TablePolarHasNoReportHb) {
  // The break-point polar of the case as a table (ΔCL slope 8.6, ΔCM slope 0.4 per rad past
  // 10 deg, mirrored): the time domain and HB-N run as before; HB-1 needs the break point.
  const fs::path polar = dir_ / "polar.csv";
  std::ofstream(polar) << "alpha_deg,cl,cm\n-30,0.00238,0.1396\n-10,-0.99967,0\n10,0.99967,0\n"
                          "30,-0.00238,-0.1396\n";
  const json j = run_json(at_12({"--set",
                                 "aero.polar={kind = \"table\", table_file = \"" + polar.string() +
                                     "\"}",
                                 "--out", out_path()}));
  EXPECT_TRUE(j.at("hb_report").is_null());
  EXPECT_NE(j.at("hb_report_message").get<std::string>().find("break-point polar"),
            std::string::npos)
      << j.at("hb_report_message");
  EXPECT_TRUE(j.at("relative_difference").at("hb_report").is_null());
  ASSERT_TRUE(j.at("hb").is_object()) << j.at("hb_message");
  EXPECT_LT(std::abs(j.at("relative_difference").at("hb").at("q2_amplitude").get<double>()), 2e-3);
  const Csv csv = read_csv(out_path());
  ASSERT_EQ(csv.rows.size(), kCsvQuantities.size());
  for (const std::vector<std::string>& row : csv.rows) {
    ASSERT_EQ(row.size(), 5u);
    EXPECT_EQ(row[4], "") << row[0];
    number(row[3]);  // HB-N has them all
  }
}

TEST_F(CrosscheckCommandTest, DecayingSpeedIsASolverFailure) {
  // The case decays at 8 m/s (the static twist keeps alpha below stall): no cycle to compare.
  expect_failure({"crosscheck", shipped_case("stall-flutter-lco.toml"), "--speed", "8",
                  "--harmonics", "5"},
                 3, "no limit cycle at 8 m/s to cross-check: the time domain decayed");
}

TEST_F(CrosscheckCommandTest, HarmonicsOutOfRangeNameTheFlag) {
  const std::string path = shipped_case("stall-flutter-lco.toml");
  expect_failure({"crosscheck", path, "--harmonics", "0"}, 2, "--harmonics 0:");
  expect_failure({"crosscheck", path, "--harmonics", "65"}, 2, "--harmonics 65:");
  expect_failure({"crosscheck", path, "--harmonics", "2.5"}, 2, "--harmonics");
  expect_failure({"crosscheck", path, "--speed", "-1"}, 2, "--speed");
}

// The JSON of an HB-N that did not converge, which the shipped case does not produce: the
// method is null, with its message, and so is its relative difference.
TEST(Crosscheck, TheSettledCyclesStabilityIsTheFullMonodromysOfThatCycle) {
  // The cross-check's Floquet analysis (the Krylov default) of its own, tightened cycle at 12 m/s,
  // against the full monodromy of the same cycle: |mu| to 1e-8, the same verdict; and the
  // branch's value there (validation/REPORT.md section 6, the case's tolerances: 0.357655) to
  // 1e-5, the two cycles being settled to 1e-9 and to the case's tolerance.
  const stallflutter::Case c = stallflutter::load_case(shipped_case("stall-flutter-lco.toml"), {});
  stallflutter::CrosscheckOptions options;
  options.harmonics = 5;
  options.simulation = c.simulation;
  const stallflutter::CrosscheckResult r = stallflutter::run_crosscheck(c.model, 12.0, c.disturbance, options);
  ASSERT_TRUE(r.usable()) << r.message;
  ASSERT_TRUE(r.stability.has_value());
  ASSERT_TRUE(r.stability->usable()) << r.stability->message;
  stallflutter::FloquetOptions full;
  full.method = stallflutter::FloquetMethod::kFullMonodromy;
  const stallflutter::FloquetResult reference = stallflutter::floquet_multipliers(c.model, 12.0, r.td.cycle, full);
  ASSERT_TRUE(reference.usable()) << reference.message;
  EXPECT_NEAR(r.stability->largest_nontrivial_modulus, reference.largest_nontrivial_modulus, 1e-8);
  EXPECT_EQ(r.stability->stable, reference.stable);
  EXPECT_TRUE(r.stability->stable);
  EXPECT_NEAR(r.stability->largest_nontrivial_modulus, 0.357655, 1e-5);

  options.stability = false;
  EXPECT_FALSE(stallflutter::run_crosscheck(c.model, 12.0, c.disturbance, options).stability.has_value());
}

TEST(CrosscheckJson, UnavailableMethodIsNullWithItsMessage) {
  stallflutter::CrosscheckResult r;
  r.termination = stallflutter::CrosscheckTermination::kCompared;
  r.td.speed_m_s = 12.0;
  r.time_domain.available = true;
  r.time_domain.frequency_hz = 3.4;
  r.hb_report.available = true;
  r.hb_report.frequency_hz = 3.3;
  r.report_frequency_difference = 3.3 / 3.4 - 1.0;
  const nlohmann::ordered_json j =
      stallflutter::crosscheck_json(r, {"no_convergence: Newton did not converge", ""});
  EXPECT_EQ(j.at("td").at("frequency_hz").get<double>(), 3.4);
  EXPECT_TRUE(j.at("hb").is_null());
  EXPECT_EQ(j.at("hb_message").get<std::string>(), "no_convergence: Newton did not converge");
  EXPECT_TRUE(j.at("hb_report").is_object());
  EXPECT_TRUE(j.at("hb_report_message").is_null());
  EXPECT_TRUE(j.at("relative_difference").at("hb").is_null());
  EXPECT_NEAR(j.at("relative_difference").at("hb_report").at("frequency").get<double>(),
              3.3 / 3.4 - 1.0, 1e-15);
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"td", "hb", "hb_message", "hb_report",
                                            "hb_report_message", "relative_difference"}));
}

}  // namespace
