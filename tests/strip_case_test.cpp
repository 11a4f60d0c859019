// Strip theory from the case file (issue 11): the new keys of [structure.cantilever], the modal
// structure and aero.spanwise, the refusals that name the key, and the defaults that keep the
// report's two-mode model.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "model/linear_stability.hpp"
#include "model/strip_structure.hpp"

namespace stallflutter {
namespace {

namespace fs = std::filesystem;

std::string shipped(const std::string& name) { return std::string(STALLFLUTTER_SOURCE_DIR) + "/cases/" + name + ".toml"; }

// The CaseError message of loading `path` with `overrides` (empty if it loads).
std::string error_of(const std::string& path, const std::vector<std::string>& overrides = {}) {
  try {
    load_case(path, overrides);
  } catch (const CaseError& e) {
    return e.what();
  }
  return {};
}

void expect_contains(const std::string& message, const std::vector<std::string>& parts) {
  ASSERT_FALSE(message.empty()) << "the case was accepted";
  for (const std::string& p : parts) EXPECT_NE(message.find(p), std::string::npos) << "'" << p << "' not in: " << message;
}

class StripCaseFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("stallflutter_strip_case_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  fs::path dir_;
};

TEST(StripCase, TheNewKeysAtTheirDefaultsGiveTheReportsTwoModeModelUnchanged) {
  const Case plain = load_case(shipped("stall-flutter-lco"));
  const Case explicit_defaults =
      load_case(shipped("stall-flutter-lco"),
                {"aero.spanwise=\"reference_station\"", "structure.cantilever.bending_modes=1",
                 "structure.cantilever.torsion_modes=1", "structure.cantilever.elastic_axis_a_h=0",
                 "structure.cantilever.mass_axis_x_alpha=0"});
  EXPECT_FALSE(plain.model.strip_theory());
  EXPECT_EQ(plain.strip, nullptr);
  EXPECT_EQ(explicit_defaults.strip, nullptr);
  // The same two-mode model: the same flutter point to the last bit (one code path).
  const double ub = plain.model.semi_chord_m() * plain.model.torsion_frequency_rad_s();
  const FlutterSearch a = find_flutter_speed(plain.model, 0.02 * ub, 40.0 * ub);
  const FlutterSearch b = find_flutter_speed(explicit_defaults.model, 0.02 * ub, 40.0 * ub);
  ASSERT_TRUE(a.found());
  EXPECT_EQ(a.speed_m_s, b.speed_m_s);
  EXPECT_EQ(a.frequency_hz, b.frequency_hz);
}

TEST(StripCase, StiffnessesAndPercentChordPositionsAreTheGolandWingsPublishedProperties) {
  const Case c = load_case(shipped("goland-wing"));
  ASSERT_TRUE(c.model.strip_theory());
  ASSERT_NE(c.strip, nullptr);
  EXPECT_EQ(c.strip->mode_count(), 4);
  EXPECT_EQ(c.strip->station_count(), 16);
  const CantileverProperties p = cantilever_properties_of(c.model);
  // EI and GJ pass through the uncoupled frequencies and back: a few roundings.
  EXPECT_NEAR(p.bending_stiffness_n_m2, 9.77e6, 1e-12 * 9.77e6);
  EXPECT_NEAR(p.torsion_stiffness_n_m2, 0.99e6, 1e-12 * 0.99e6);
  // 33 % and 43 % chord: a_h = 33 / 50 - 1, x_alpha = (43 - 33) / 50.
  EXPECT_NEAR(p.elastic_axis_a_h, -0.34, 1e-15);
  EXPECT_NEAR(p.mass_axis_x_alpha, 0.2, 1e-15);
}

TEST(StripCase, BothFormsOfTheAxesOrOfAStiffnessAreRefusedNamingBothKeys) {
  expect_contains(error_of(shipped("goland-wing"), {"structure.cantilever.elastic_axis_a_h=-0.3"}),
                  {"structure.cantilever.elastic_axis_percent_chord and structure.cantilever.elastic_axis_a_h are both "
                   "given"});
  expect_contains(error_of(shipped("goland-wing"), {"structure.cantilever.bending_frequency_rad_s=50"}),
                  {"structure.cantilever.bending_stiffness_n_m2 and structure.cantilever.bending_frequency_rad_s are "
                   "both given"});
  expect_contains(error_of(shipped("stall-flutter-strip"), {"structure.cantilever.mass_centre_percent_chord=45"}),
                  {"structure.cantilever.mass_centre_percent_chord is given without "
                   "structure.cantilever.elastic_axis_percent_chord"});
  expect_contains(error_of(shipped("goland-wing"), {"structure.cantilever.torsion_stiffness_n_m2=-1"}),
                  {"structure.cantilever.torsion_stiffness_n_m2 = -1: must be > 0"});
}

TEST(StripCase, NModesOrOffsetAxesWithTheReferenceStationAreRefusedSayingWhy) {
  expect_contains(error_of(shipped("stall-flutter-lco"), {"structure.cantilever.bending_modes=2"}),
                  {"--set structure.cantilever.bending_modes=2: structure.cantilever.bending_modes = 2",
                   "1 + 1-mode wing with both axes at mid-chord", "aero.spanwise = \"strip\""});
  expect_contains(error_of(shipped("stall-flutter-lco"), {"structure.cantilever.elastic_axis_a_h=-0.2"}),
                  {"structure.cantilever.elastic_axis_a_h = -0.2", "aero.spanwise = \"strip\""});
  expect_contains(error_of(shipped("goland-wing"), {"aero.spanwise=\"reference_station\""}),
                  {"aero.strip_stations is given, but aero.spanwise = \"reference_station\""});
}

TEST(StripCase, TheReferenceStationKeysWithStripTheoryAndStripKeysOnATypicalSectionAreRefused) {
  expect_contains(error_of(shipped("stall-flutter-strip"), {"structure.cantilever.reference_station=0.7"}),
                  {"structure.cantilever.reference_station is given, but aero.spanwise = \"strip\"",
                   "it only applies when aero.spanwise = \"reference_station\""});
  expect_contains(error_of(shipped("typical-section-lee-price-wong"), {"aero.spanwise=\"strip\""}),
                  {"aero.spanwise = \"strip\": a typical section", "has no span"});
  expect_contains(error_of(shipped("typical-section-lee-price-wong"), {"aero.strip_stations=8"}),
                  {"aero.strip_stations is given, but aero.spanwise = \"reference_station\" (the default)"});
}

TEST(StripCase, OutOfRangeModesStationsAndMonitorAreRefusedNamingTheKey) {
  expect_contains(error_of(shipped("goland-wing"), {"structure.cantilever.bending_modes=13"}),
                  {"structure.cantilever.bending_modes = 13: must be an integer in [0, 12]"});
  expect_contains(error_of(shipped("goland-wing"),
                           {"structure.cantilever.bending_modes=0", "structure.cantilever.torsion_modes=0"}),
                  {"the wing needs at least one mode"});
  expect_contains(error_of(shipped("goland-wing"), {"aero.strip_stations=257"}),
                  {"aero.strip_stations = 257: must be an integer in [1, 256]"});
  expect_contains(error_of(shipped("goland-wing"), {"aero.strip_monitor_xi=1.5"}),
                  {"aero.strip_monitor_xi = 1.5: must be in [0, 1]"});
  // r_alpha^2 = I / (m b^2) = 8.64 / (35.71 0.9144^2) = 0.289: |x_alpha| = 0.6 is outside.
  expect_contains(error_of(shipped("goland-wing"), {"structure.cantilever.mass_centre_percent_chord=63"}),
                  {"structure.cantilever.mass_axis_x_alpha = 0.6", "radius of gyration"});
}

TEST_F(StripCaseFiles, AModalCaseWithoutItsFileOrWithABadFileIsRefusedWithTheReadersPosition) {
  const std::string head = "[structure]\nkind = \"modal\"\n[aero]\nspanwise = \"strip\"\n";
  expect_contains(error_of(write("none.toml", head)), {"none.toml", "structure.kind = \"modal\" needs structure.modal.file"});
  expect_contains(error_of(write("missing.toml", head + "[structure.modal]\nfile = \"absent.csv\"\n")),
                  {"missing.toml", "structure.modal.file = \"absent.csv\"", "cannot open modal file", "absent.csv"});
  write("bad.csv", "# modes: 1\n# mode 1: frequency_hz = 2, generalised_mass_kg_m2 = 1\ny_m,h1_m,theta1_rad\n0,0,0\n"
                   "1,0.1,0.2\n0.5,0.2,0.3\n");
  expect_contains(error_of(write("bad.toml", head + "[structure.modal]\nfile = \"bad.csv\"\n")),
                  {"bad.toml", "structure.modal.file = \"bad.csv\"", "bad.csv:6:"});
  write("good.csv", "# modes: 1\n# mode 1: frequency_hz = 2, generalised_mass_kg_m2 = 1\ny_m,h1_m,theta1_rad\n0,0,0\n"
                    "1,0.1,0.2\n");
  expect_contains(error_of(write("reference.toml", "[structure]\nkind = \"modal\"\n[structure.modal]\nfile = \"good.csv\"\n")),
                  {"structure.kind = \"modal\"", "set aero.spanwise = \"strip\""});
}

TEST_F(StripCaseFiles, AModalFileWhoseChordVariesIsTheTaperedWingAndANonPositiveChordIsRefused) {
  // geometry.chord_m is the reference chord; the column gives each station its own: the ratio
  // rho_s = c(y_s) / geometry.chord_m, the chord linear between the file's stations.
  const std::string head = "[geometry]\nchord_m = 0.2\n[structure]\nkind = \"modal\"\n[aero]\nspanwise = \"strip\"\n"
                           "strip_stations = 4\n[structure.modal]\nfile = \"wing.csv\"\n";
  const std::string modes = "# modes: 1\n# mode 1: frequency_hz = 2, generalised_mass_kg_m2 = 1\n"
                            "y_m,h1_m,theta1_rad,chord_m\n0,0,0,0.2\n1,0.1,0.2,";
  write("wing.csv", modes + "0.2\n");
  EXPECT_EQ(error_of(write("same.toml", head)), "");
  write("wing.csv", modes + "0.3\n");
  const std::string taper = write("taper.toml", head);
  EXPECT_EQ(error_of(taper), "");
  const Case c = load_case(taper);
  ASSERT_NE(c.strip, nullptr);
  for (int s = 0; s < 4; ++s) {
    // c(y) = 0.2 + 0.1 y on [0, 1]: one rounding of the interpolation and of the division.
    EXPECT_NEAR(c.strip->chord_ratio[s], (0.2 + 0.1 * c.strip->xi[s]) / 0.2, 1e-15) << "station " << s;
  }
  write("wing.csv", modes + "-0.3\n");
  expect_contains(error_of(write("negative.toml", head)),
                  {"negative.toml", "structure.modal.file = \"wing.csv\"", "wing.csv:5:", "chord_m = -0.3 must be > 0"});
}

}  // namespace
}  // namespace stallflutter
