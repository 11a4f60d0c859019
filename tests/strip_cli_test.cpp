// The commands on strip-theory cases (issue 11): linear on the Goland wing against its published
// flutter point and the closed-form divergence, the modal round trip through `modes --out`,
// simulate's per-mode history, the reduction to the two-mode model, and the refusals.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "case_file.hpp"
#include "cli_runner.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "simulation/time_simulation.hpp"

namespace {

using stallflutter::testing::Csv;
using stallflutter::testing::number;
using stallflutter::testing::read_csv;
using stallflutter::testing::read_text;
using stallflutter::testing::shipped_case;

class StripCliTest : public stallflutter::testing::CliRunnerTest {
 protected:
  StripCliTest() : CliRunnerTest("stallflutter_strip_cli_test_") {}

  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  // The shipped case's text with its [structure] tables replaced by `structure` (they run from
  // "[structure]" to "[aero]").
  std::string with_structure(const std::string& shipped, const std::string& structure) const {
    const std::string text = read_text(shipped_case(shipped));
    const std::size_t from = text.find("[structure]"), to = text.find("[aero]");
    return text.substr(0, from) + structure + text.substr(to);
  }
  // A column of a CSV by its header name.
  static std::vector<double> column(const Csv& csv, const std::string& name) {
    std::vector<std::string> names;
    std::stringstream header(csv.header);
    for (std::string cell; std::getline(header, cell, ',');) names.push_back(cell);
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name << " not in " << csv.header;
    std::vector<double> values;
    if (it == names.end()) return values;
    for (const auto& row : csv.rows) values.push_back(number(row[static_cast<std::size_t>(it - names.begin())]));
    return values;
  }
};

TEST_F(StripCliTest, GolandWingFluttersAtThePublishedSpeedAndDivergesAtTheClosedForm) {
  const nlohmann::json j = run_json({"linear", shipped_case("goland-wing.toml")});
  EXPECT_EQ(j["strip_modes"].get<int>(), 4);
  EXPECT_EQ(j["strip_stations"].get<int>(), 16);
  // Goland (1945), exact with Theodorsen's C(k): 137.2 m/s, 70.7 rad/s. 1 %: strip theory on a
  // 2 + 2-mode Ritz beam against his exact beam solution (session 5 measured 0.04 % and 0.9 %).
  ASSERT_TRUE(j["pk"]["found"].get<bool>());
  EXPECT_NEAR(j["pk"]["flutter_speed_m_s"].get<double>(), 137.2, 0.01 * 137.2);
  EXPECT_NEAR(2.0 * std::numbers::pi * j["pk"]["flutter_frequency_hz"].get<double>(), 70.7, 0.01 * 70.7);
  // A uniform wing in torsion: q_D = pi^2 GJ / (4 l^2 e c a0), U_D^2 = 2 q_D / rho, e = (1/2 + a_h) b
  // the lift's arm ahead of the elastic axis (docs/model.md 4.1). The divergence mode is the first
  // torsion function exactly (the bending modes carry no static lift), so only the 16-station
  // quadrature of the smooth sin^2 integrand and rounding remain: 1e-9.
  const double gj = 0.99e6, l = 6.096, c = 1.8288, b = c / 2, e = (0.5 - 0.34) * b, a0 = 2.0 * std::numbers::pi;
  const double q_d = std::pow(std::numbers::pi, 2) * gj / (4.0 * l * l * e * c * a0);
  EXPECT_NEAR(j["divergence_speed_m_s"].get<double>(), std::sqrt(2.0 * q_d / 1.225), 1e-9 * 252.7);
}

TEST_F(StripCliTest, AnNModeCantileverExportedByModesAndReadBackAsModalHasTheSameFlutterSpeedAndRun) {
  // 3 + 2 modes of the report's wing with an offset centre of mass, strip theory.
  const std::vector<std::string> keys = {"--set", "structure.cantilever.bending_modes=3", "--set",
                                         "structure.cantilever.mass_axis_x_alpha=0.1", "--set",
                                         "structure.cantilever.torsion_damping_ratio=0.01"};
  std::vector<std::string> modes = {"modes", shipped_case("stall-flutter-strip.toml"), "--out",
                                    (dir_ / "modes.csv").string()};
  modes.insert(modes.end(), keys.begin(), keys.end());
  ASSERT_EQ(run(modes).exit_code, 0);
  const std::string modal = write("modal.toml", with_structure("stall-flutter-strip.toml",
                                                                "[structure]\nkind = \"modal\"\n[structure.modal]\n"
                                                                "file = \"modes.csv\"\n\n"));
  // The same search range for both (the modal structure's reference frequency is its first
  // twist-dominated natural mode's, not the uncoupled torsion frequency).
  std::vector<std::string> cantilever_linear = {"linear", shipped_case("stall-flutter-strip.toml"), "--speed-range",
                                                "1:100"};
  cantilever_linear.insert(cantilever_linear.end(), keys.begin(), keys.end());
  const nlohmann::json a = run_json(cantilever_linear);
  const nlohmann::json b = run_json({"linear", modal, "--speed-range", "1:100"});
  EXPECT_EQ(b["strip_modes"].get<int>(), 5);
  // The modal CSV holds the table the cantilever's strip structure is made of, to 17 digits:
  // only the last bit of the table may differ, far below the bisection's 1e-10.
  for (const char* method : {"flutter_speed_m_s", "flutter_frequency_hz"}) {
    EXPECT_NEAR(b[method].get<double>(), a[method].get<double>(), 1e-9 * a[method].get<double>()) << method;
    EXPECT_NEAR(b["pk"][method].get<double>(), a["pk"][method].get<double>(), 1e-9 * a["pk"][method].get<double>())
        << method;
  }
  EXPECT_NEAR(b["divergence_speed_m_s"].get<double>(), a["divergence_speed_m_s"].get<double>(),
              1e-9 * a["divergence_speed_m_s"].get<double>());
  // The run: the same equations to the table's last bit, integrated with the same steps; the
  // settled cycle agrees to far better than the settling test's 1e-5 (1e-7 allowed).
  std::vector<std::string> cantilever_run = {"simulate", shipped_case("stall-flutter-strip.toml"), "--integrator",
                                             "fehlberg78"};
  cantilever_run.insert(cantilever_run.end(), keys.begin(), keys.end());
  const nlohmann::json ra = run_json(cantilever_run);
  const nlohmann::json rb = run_json({"simulate", modal, "--integrator", "fehlberg78"});
  ASSERT_EQ(ra["outcome"], "limit_cycle");
  ASSERT_EQ(rb["outcome"], "limit_cycle");
  EXPECT_NEAR(rb["frequency_hz"].get<double>(), ra["frequency_hz"].get<double>(), 1e-7 * ra["frequency_hz"].get<double>());
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(rb["modal_amplitudes"][k].get<double>(), ra["modal_amplitudes"][k].get<double>(),
                1e-7 * ra["modal_amplitudes"][0].get<double>())
        << "mode " << k + 1;
  }
}

TEST_F(StripCliTest, SimulateOnAStripCaseWritesEveryModeAndIsSimulateFromStateRunDirectlyWiringCheck) {
  const std::string out = (dir_ / "history.csv").string();
  ASSERT_EQ(run({"simulate", shipped_case("stall-flutter-strip.toml"), "--duration", "1", "--integrator", "fehlberg78",
                 "--out", out})
                .exit_code,
            0);
  const Csv csv = read_csv(out);
  EXPECT_EQ(csv.header,
            "t_s,tau,q1,q2,q1_rate_per_s,q2_rate_per_s,h_m,theta_deg,alpha_deg,cl,cm,cl2,cm2,q3,q4,q3_rate_per_s,"
            "q4_rate_per_s,alpha_tip_deg,alpha_monitor_deg");
  // The same run in the library: the case's strip structure, its static equilibrium, the
  // disturbance on q1, simulate_from_state with the case's options. This checks the command's
  // wiring (the same code either way), so the printed 12 digits are the tolerance.
  using namespace stallflutter;
  const Case c = load_case(shipped_case("stall-flutter-strip.toml"));
  SimulationOptions options = simulation_options_at(c, 12.0);
  options.duration_s = 1.0;
  options.integrator = IntegratorKind::kFehlberg78;
  StripAeroelasticSystem system(*c.strip, c.model.aero, c.model.root_angle_rad, 12.0);
  system.set_monitor_station(15);
  const StripEquilibrium eq = strip_static_equilibrium(system, Eigen::VectorXd::Zero(4));
  ASSERT_TRUE(eq.found) << eq.message;
  std::vector<double> y0 = system.steady_state(eq.q);
  y0[0] += c.disturbance.q[0];
  system.set_regions_from_state(0.0, y0);
  const SimulationSummary s = simulate_from_state(system, y0, eq.q, options);
  const std::size_t size = system.state_size();
  ASSERT_EQ(csv.rows.size(), s.history.size());
  for (int k = 0; k < 4; ++k) {
    const std::vector<double> q = column(csv, fmt::format("q{}", k + 1));
    for (std::size_t r = 0; r < q.size(); r += 50) {
      EXPECT_NEAR(q[r], s.history_states[r * size + k], 1e-11 + 1e-11 * std::abs(q[r])) << "q" << k + 1 << " row " << r;
    }
  }
  // Tip and monitor are the outermost station by default: the same column, and the two-mode
  // column alpha_deg is the monitor's.
  EXPECT_EQ(column(csv, "alpha_tip_deg"), column(csv, "alpha_monitor_deg"));
  EXPECT_EQ(column(csv, "alpha_deg"), column(csv, "alpha_monitor_deg"));
  // Another monitor station: its alpha differs from the tip's once the wing twists.
  const std::string inner = (dir_ / "inner.csv").string();
  ASSERT_EQ(run({"simulate", shipped_case("stall-flutter-strip.toml"), "--duration", "0.2", "--integrator",
                 "fehlberg78", "--out", inner, "--set", "aero.strip_monitor_xi=0.5"})
                .exit_code,
            0);
  const Csv inner_csv = read_csv(inner);
  EXPECT_LT(column(inner_csv, "alpha_monitor_deg").back(), column(inner_csv, "alpha_tip_deg").back());
}

TEST_F(StripCliTest, AStripCaseWhoseStationsShareOneAngleGivesTheTwoModeModelsHistory) {
  // The typical section (a_h = -0.5, x_alpha = 0.25, r_alpha = 0.5, omega_h / omega_alpha = 0.2,
  // mu = 100, omega_alpha = 100 rad/s) as a modal structure with the same shapes at every
  // station: h = b q1, theta = q2, so its generalised matrices per metre are m b^2 [[1, -x],
  // [-x, r^2]] and diag(m_T omega_h^2 b^2, I omega_alpha^2) (docs/model.md 3.1): every station
  // sees the reference station's alpha, and strip theory is the two-mode model exactly.
  const double chord = 0.14, b = chord / 2, rho = 1.23, mu = 100.0, x = 0.25, r = 0.5, wa = 100.0, wh = 20.0;
  const double m = mu * std::numbers::pi * rho * b * b;
  const std::string table = fmt::format(
      "# modes: 2\n# mass_kg_m2 1: {0:.17g}, {1:.17g}\n# mass_kg_m2 2: {1:.17g}, {2:.17g}\n"
      "# stiffness_n_m 1: {3:.17g}, 0\n# stiffness_n_m 2: 0, {4:.17g}\n"
      "y_m,h1_m,theta1_rad,h2_m,theta2_rad,chord_m,elastic_axis_a_h\n0,{5:.17g},0,0,1,{6},-0.5\n1,{5:.17g},0,0,1,{6},-0.5\n",
      m * b * b, -m * x * b * b, m * r * r * b * b, m * b * b * wh * wh, m * r * r * b * b * wa * wa, b, chord);
  write("section.csv", table);
  const std::string common =
      "[flow]\ndensity_kg_m3 = 1.23\nspeed_m_s = 25.0\n[geometry]\nchord_m = 0.14\nroot_angle_deg = 8.0\n"
      "[disturbance]\nq2 = 0.05\n[simulation]\nduration_s = 0.5\noutput_interval_s = 0.002\nrelative_tolerance = 1e-10\nabsolute_tolerance = 1e-12\n";
  const std::string section = write("section.toml", common + "[structure]\nkind = \"typical_section\"\n");
  const std::string strip = write("strip.toml", common + "[structure]\nkind = \"modal\"\n[structure.modal]\n"
                                                         "file = \"section.csv\"\n[aero]\nspanwise = \"strip\"\n"
                                                         "strip_stations = 4\n");
  const std::string out_a = (dir_ / "a.csv").string(), out_b = (dir_ / "b.csv").string();
  ASSERT_EQ(run({"simulate", section, "--no-early-stop", "--out", out_a}).exit_code, 0);
  ASSERT_EQ(run({"simulate", strip, "--no-early-stop", "--out", out_b}).exit_code, 0);
  const Csv a = read_csv(out_a), s = read_csv(out_b);
  ASSERT_EQ(a.rows.size(), s.rows.size());
  // The stall is reached (the reduction is through the stall part, not only attached flow).
  const std::vector<double> alpha = column(a, "alpha_deg");
  EXPECT_GT(*std::max_element(alpha.begin(), alpha.end()), 10.0);
  // Session 5 measured the two systems' runs to agree to 1e-9 (the same equations summed in
  // another order, restarted at the same kinks): 1e-7 of the motion's scale here.
  for (const char* name : {"q1", "q2", "alpha_deg", "cl", "cm"}) {
    const std::vector<double> va = column(a, name), vs = column(s, name);
    double scale = 0.0;
    for (double v : va) scale = std::max(scale, std::abs(v));
    for (std::size_t i = 0; i < va.size(); ++i) EXPECT_NEAR(vs[i], va[i], 1e-7 * scale) << name << " row " << i;
  }
}

TEST_F(StripCliTest, StaticTwistOfTheGolandWingIsTheClosedFormOfAUniformWingInTorsion) {
  // Attached flow, root angle theta_R: GJ theta'' + q c e a0 (theta_R + theta) = 0 with theta(0) =
  // 0, theta'(l) = 0 gives alpha(y) = theta_R cos(lambda (l - y)) / cos(lambda l), lambda^2 = q c
  // e a0 / GJ (bending carries the lift but does not change the static angle). 8 torsion modes:
  // the Ritz sine series of this smooth twist converges to far below the 1e-4 allowed.
  const double gj = 0.99e6, l = 6.096, c = 1.8288, e = (0.5 - 0.34) * c / 2, a0 = 2.0 * std::numbers::pi;
  const double u = 180.0, q = 0.5 * 1.225 * u * u, lambda = std::sqrt(q * c * e * a0 / gj);
  const nlohmann::json j = run_json({"static", shipped_case("goland-wing.toml"), "--speeds", "180:180:1", "--set",
                                     "geometry.root_angle_deg=1", "--set", "structure.cantilever.torsion_modes=8"});
  const nlohmann::json& p = j["points"][0];
  ASSERT_TRUE(p["found"].get<bool>());
  // The outermost Gauss station of 16, xi = 0.99470046749582497.
  const double y = 0.99470046749582497 * l;
  EXPECT_NEAR(p["alpha_tip_deg"].get<double>(), std::cos(lambda * (l - y)) / std::cos(lambda * l), 1e-4 * 2.0);
  EXPECT_EQ(p["stalled_stations"].get<int>(), 0);
}

TEST_F(StripCliTest, StallOnsetOfTheGolandWingIsWhereTheClosedFormTwistReachesTheStallAngle) {
  // As above, alpha at the outermost station y = xi_N l is theta_R cos(lambda (l - y)) / cos(lambda l):
  // with theta_R = 4 deg it reaches the 10 deg break point where that ratio is 2.5, found here
  // by bisection on lambda (monotonic on (0, pi / 2l)), U = sqrt(2 lambda^2 GJ / (rho c e a0)).
  const double gj = 0.99e6, l = 6.096, c = 1.8288, e = (0.5 - 0.34) * c / 2, a0 = 2.0 * std::numbers::pi;
  const double y = 0.99470046749582497 * l;
  double lo = 0.0, hi = 0.5 * std::numbers::pi / l;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::cos(mid * (l - y)) / std::cos(mid * l) < 2.5 ? lo : hi) = mid;
  }
  const double onset = std::sqrt(2.0 * lo * lo * gj / (1.225 * c * e * a0));
  const nlohmann::json j = run_json({"linear", shipped_case("goland-wing.toml"), "--set", "geometry.root_angle_deg=4",
                                     "--set", "aero.polar.kind=\"break_point\"", "--set",
                                     "structure.cantilever.torsion_modes=8"});
  // The Ritz twist to 1e-4 (above) moves the onset by about as much relative.
  EXPECT_NEAR(j["stall_onset_speed_m_s"].get<double>(), onset, 2e-4 * onset);
}

TEST_F(StripCliTest, TheReportsHb1RefusesAStripCaseAndPointsToHbN) {
  // Every other command runs strip cases (strip_crosscheck_test, strip_sweep_test, strip_hb).
  const std::string strip = shipped_case("stall-flutter-strip.toml");
  run_failing({"hb", strip, "--amplitude", "0.1"}, 2, "the report's HB-1 is a two-mode, one-station method");
  run_failing({"hb", strip, "--amplitude", "0.1"}, 2, "use hb --method hbn --speed U");
}

TEST_F(StripCliTest, StationsOutAtChosenTimesIsTheHistoryRowNearestEachTimeAndOverTheSettledCycleItsAmplitude) {
  const std::string strip = shipped_case("stall-flutter-strip.toml");
  const std::string history = (dir_ / "history.csv").string(), stations = (dir_ / "stations.csv").string();
  ASSERT_EQ(run({"simulate", strip, "--duration", "1", "--integrator", "fehlberg78", "--out", history,
                 "--stations-out", stations, "--stations-at", "0.5, 0.25,0"})
                .exit_code,
            0);
  const Csv h = read_csv(history), st = read_csv(stations);
  EXPECT_EQ(st.header, "t_s,station,xi,y_m,alpha_deg,cl,cm,stalled,alpha_amplitude_deg");
  ASSERT_EQ(st.rows.size(), 3u * 16u);
  const std::vector<double> t = column(h, "t_s"), alpha = column(h, "alpha_deg"), cl = column(h, "cl");
  const std::vector<double> requested = {0.5, 0.25, 0.0};
  const double interval = t[1] - t[0];
  for (std::size_t k = 0; k < requested.size(); ++k) {
    // The monitor (by default the tip: station 16) is what the history's two-mode columns show:
    // its alpha from the state by station_alphas there, its loads by station_outputs here.
    const std::vector<std::string>& tip = st.rows[16 * k + 15];
    ASSERT_EQ(tip[1], "16");
    const double t_row = number(tip[0]);
    EXPECT_LE(std::abs(t_row - requested[k]), 0.5 * interval + 1e-12) << "snapshot " << k;
    const auto row = static_cast<std::size_t>(std::lround(t_row / interval));
    ASSERT_LT(row, t.size());
    EXPECT_NEAR(t[row], t_row, 1e-9);
    EXPECT_NEAR(number(tip[4]), alpha[row], 1e-10 * (1.0 + std::abs(alpha[row]))) << "snapshot " << k;
    EXPECT_NEAR(number(tip[5]), cl[row], 1e-10 * (1.0 + std::abs(cl[row]))) << "snapshot " << k;
  }

  // Over the settled cycle: the rows of its last period, whose half range at each station is the
  // alpha amplitude the same file reports (both measured on those history rows).
  ASSERT_EQ(run({"simulate", strip, "--integrator", "fehlberg78", "--stations-out", stations, "--stations-at", "cycle"})
                .exit_code,
            0);
  const Csv cycle = read_csv(stations);
  ASSERT_GT(cycle.rows.size(), 16u * 20u);
  ASSERT_EQ(cycle.rows.size() % 16u, 0u);
  for (std::size_t s = 0; s < 16; ++s) {
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t r = s; r < cycle.rows.size(); r += 16) {
      lo = std::min(lo, number(cycle.rows[r][4]));
      hi = std::max(hi, number(cycle.rows[r][4]));
    }
    const double amplitude = number(cycle.rows[s][8]);
    EXPECT_NEAR(0.5 * (hi - lo), amplitude, 1e-9 * amplitude) << "station " << s + 1;
  }
  EXPECT_GT(number(cycle.rows[15][8]), 1.0);  // the tip's stall-flutter cycle: degrees, not a trace
}

TEST_F(StripCliTest, StationsAtRefusesTimesOutsideTheRunAnUnsettledCycleAndAMissingFileLeavingNoFile) {
  const std::string strip = shipped_case("stall-flutter-strip.toml");
  const std::string stations = (dir_ / "stations.csv").string();
  run_failing({"simulate", strip, "--duration", "1", "--stations-out", stations, "--stations-at", "2"}, 2,
              "--stations-at '2': '2' is not allowed: end, cycle, or comma-separated times in [0, 1] s");
  run_failing({"simulate", strip, "--duration", "1", "--stations-at", "0.5"}, 2,
              "--stations-at '0.5' needs --stations-out FILE.csv");
  // 1 s is too short to settle: no cycle to sample, and nothing written.
  run_failing({"simulate", strip, "--duration", "1", "--integrator", "fehlberg78", "--stations-out", stations,
               "--stations-at", "cycle"},
              3, "--stations-at cycle: the run ended unsettled");
  EXPECT_FALSE(std::filesystem::exists(stations));
}

}  // namespace
