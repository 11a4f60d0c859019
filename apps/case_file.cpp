#include "case_file.hpp"

#include "case_table.hpp"
#include "command_context.hpp"
#include "csv_text.hpp"
#include "modal_file.hpp"
#include "model/cantilever_structure.hpp"
#include "identification/onera_fit.hpp"
#include "numerics/angles.hpp"
#include "studies/sampling.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>
#include <string_view>
#include <utility>
#include <variant>

namespace stallflutter {
namespace {

namespace fs = std::filesystem;

constexpr double kInf = std::numeric_limits<double>::infinity();

// ------------------------------------------------------------------------------------------
// Small string helpers

}  // namespace

bool is_bare_key(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '_' || ch == '-';
  });
}

namespace {

// "a.b.c" -> {"a", "b", "c"}; empty if any part is not a bare TOML key (quoted keys, which
// could contain dots, are not part of the schema).
std::vector<std::string> split_key(std::string_view key) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    const std::string_view part =
        key.substr(start, dot == std::string_view::npos ? dot : dot - start);
    if (!is_bare_key(part)) return {};
    parts.emplace_back(part);
    if (dot == std::string_view::npos) return parts;
    start = dot + 1;
  }
}

std::string join_key(std::string_view prefix, std::string_view name) {
  return prefix.empty() ? std::string(name) : fmt::format("{}.{}", prefix, name);
}

// True if `key` is `table` or lies inside it.
bool within(std::string_view key, std::string_view table) {
  return key == table ||
         (key.size() > table.size() && key.starts_with(table) && key[table.size()] == '.');
}

std::string in_quotes(std::string_view s) { return fmt::format("\"{}\"", s); }

// A TOML value as it appears in a message: numbers as the shortest round trip (toml++ itself
// prints 0.1 as 0.10000000000000001), strings in double quotes, the rest as TOML.
std::string describe(const toml::node& node) {
  if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
  if (const auto* f = node.as_floating_point()) return fmt::format("{}", f->get());
  if (const auto* s = node.as_string()) return in_quotes(s->get());
  std::ostringstream os;
  node.visit([&os](const auto& n) { os << n; });
  return os.str();
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    default:
      return "a date/time";
  }
}

std::string unit_note(std::string_view unit) {
  return unit.empty() ? std::string() : fmt::format(" ({})", unit);
}

// Opens a file for reading; returns the reason (strerror text) if it cannot be read.
std::optional<std::string> open_input(const fs::path& path, std::ifstream& in) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return std::string(std::strerror(EISDIR));
  errno = 0;
  in.open(path, std::ios::binary);
  if (!in) return std::string(std::strerror(errno != 0 ? errno : ENOENT));
  return std::nullopt;
}

// ------------------------------------------------------------------------------------------
// The schema: one row per key, with its rule and where the value goes. The loader, the
// unknown-key check and known_keys() all work from this table, so a key is declared once.

// The ranges of the keys that are not part of the model; the model's physics rules are
// ModelDefinition::Validate's, checked once the whole definition is read.
using Range = ValueRange;
constexpr Range kFinite{};
constexpr Range kPositive{0.0, kInf, true, true};
constexpr Range kNonNegative{0.0, kInf, false, true};
constexpr Range kOpenUnit{0.0, 1.0, true, true};
constexpr Range kAlphaLimitDeg{0.0, 90.0, true, false};

/// What the keys are read into: the case, plus what is resolved once all keys are known.
struct Draft {
  Case c;
  std::optional<std::string> table_file;  // aero.polar.table_file, relative to the case file
  TypicalSectionSi si;  // the SI keys of [structure.typical_section], if any is given
  // The cantilever's alternative forms, resolved into CantileverWing once all keys are known.
  std::optional<double> elastic_axis_percent_chord, mass_centre_percent_chord;
  std::optional<double> bending_stiffness_n_m2, torsion_stiffness_n_m2;
  std::optional<std::string> modal_file;  // structure.modal.file, relative to the case file
};

/// A finite number (integers accepted) in `range`, stored times `to_si`.
struct Number {
  Range range;
  std::string_view unit;  // of the file's value, e.g. "deg"
  void (*store)(Draft&, double);
  double to_si = 1.0;
};
/// An integer >= min (and small enough for an int).
struct Integer {
  long long min;
  void (*store)(Draft&, int);
};
/// One of a few strings; stores the index. The first choice is the default.
struct Choice {
  std::vector<std::string_view> choices;
  void (*store)(Draft&, std::size_t);
};
/// Free text.
struct Text {
  void (*store)(Draft&, std::string);
};

struct KeySpec {
  std::string_view key;
  std::variant<Number, Integer, Choice, Text> rule;
};

KeySpec number(std::string_view key, Range range, std::string_view unit,
               void (*store)(Draft&, double)) {
  return {key, Number{range, unit, store}};
}
// Angles are degrees in the file and radians in the model.
KeySpec angle(std::string_view key, Range range_deg, void (*store)(Draft&, double)) {
  return {key, Number{range_deg, "deg", store, kRadPerDeg}};
}
KeySpec integer(std::string_view key, long long min, void (*store)(Draft&, int)) {
  return {key, Integer{min, store}};
}
KeySpec choice(std::string_view key, std::vector<std::string_view> choices,
               void (*store)(Draft&, std::size_t)) {
  return {key, Choice{std::move(choices), store}};
}
KeySpec text(std::string_view key, void (*store)(Draft&, std::string)) {
  return {key, Text{store}};
}

// A captureless lambda that stores a value into a field of the draft's case.
#define TO(field) [](Draft& d, auto v) { d.c.field = std::move(v); }
// The same into the draft's SI section.
#define TO_SI(field) [](Draft& d, auto v) { d.si.field = std::move(v); }

// The keys in the order of docs/cases.md.
const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> keys = {
      text("name", TO(model.name)),
      text("description", TO(description)),

      number("flow.density_kg_m3", kFinite, "kg/m^3", TO(model.air_density_kg_m3)),
      number("flow.speed_m_s", kPositive, "m/s", TO(speed_m_s)),

      number("geometry.chord_m", kFinite, "m", TO(model.chord_m)),
      angle("geometry.root_angle_deg", kFinite, TO(model.root_angle_rad)),

      choice("structure.kind", {"cantilever", "typical_section", "modal"},
             [](Draft& d, std::size_t i) {
               d.c.model.structure.kind = i == 0   ? StructureKind::kCantilever
                                          : i == 1 ? StructureKind::kTypicalSection
                                                   : StructureKind::kModal;
             }),
      number("structure.cantilever.span_m", kFinite, "m", TO(model.structure.cantilever.span_m)),
      number("structure.cantilever.mass_per_length_kg_m", kFinite, "kg/m",
             TO(model.structure.cantilever.mass_per_length_kg_m)),
      number("structure.cantilever.inertia_per_length_kg_m", kFinite, "kg m",
             TO(model.structure.cantilever.inertia_per_length_kg_m)),
      number("structure.cantilever.bending_frequency_rad_s", kFinite, "rad/s",
             TO(model.structure.cantilever.bending_frequency_rad_s)),
      number("structure.cantilever.torsion_frequency_rad_s", kFinite, "rad/s",
             TO(model.structure.cantilever.torsion_frequency_rad_s)),
      number("structure.cantilever.bending_damping_ratio", kFinite, "",
             TO(model.structure.cantilever.bending_damping_ratio)),
      number("structure.cantilever.torsion_damping_ratio", kFinite, "",
             TO(model.structure.cantilever.torsion_damping_ratio)),
      number("structure.cantilever.reference_station", kFinite, "fraction of the span",
             TO(model.structure.cantilever.reference_station)),
      number("structure.cantilever.reference_phi_h", kFinite, "",
             TO(model.structure.cantilever.reference_phi_h)),
      number("structure.cantilever.reference_phi_a", kFinite, "",
             TO(model.structure.cantilever.reference_phi_a)),
      // The n-mode Rayleigh-Ritz wing (strip theory only; check_consistency, resolve_cantilever).
      integer("structure.cantilever.bending_modes", 0, TO(model.structure.cantilever.bending_modes)),
      integer("structure.cantilever.torsion_modes", 0, TO(model.structure.cantilever.torsion_modes)),
      number("structure.cantilever.elastic_axis_a_h", kFinite, "semi-chords",
             TO(model.structure.cantilever.elastic_axis_a_h)),
      number("structure.cantilever.mass_axis_x_alpha", kFinite, "semi-chords",
             TO(model.structure.cantilever.mass_axis_x_alpha)),
      number("structure.cantilever.elastic_axis_percent_chord", kFinite, "% chord from the leading edge",
             [](Draft& d, double v) { d.elastic_axis_percent_chord = v; }),
      number("structure.cantilever.mass_centre_percent_chord", kFinite, "% chord from the leading edge",
             [](Draft& d, double v) { d.mass_centre_percent_chord = v; }),
      number("structure.cantilever.bending_stiffness_n_m2", kPositive, "N m^2",
             [](Draft& d, double v) { d.bending_stiffness_n_m2 = v; }),
      number("structure.cantilever.torsion_stiffness_n_m2", kPositive, "N m^2",
             [](Draft& d, double v) { d.torsion_stiffness_n_m2 = v; }),

      text("structure.modal.file", [](Draft& d, std::string v) { d.modal_file = std::move(v); }),
      number("structure.modal.elastic_axis_a_h", kFinite, "semi-chords",
             TO(model.structure.modal.elastic_axis_a_h)),

      // Shared by the nondimensional and the SI forms: stored in both.
      number("structure.typical_section.elastic_axis_a_h", kFinite, "semi-chords",
             [](Draft& d, double v) { d.c.model.structure.section.elastic_axis_a_h = d.si.elastic_axis_a_h = v; }),
      number("structure.typical_section.static_unbalance_x_alpha", kFinite, "semi-chords",
             [](Draft& d, double v) {
               d.c.model.structure.section.static_unbalance_x_alpha = d.si.static_unbalance_x_alpha = v;
             }),
      number("structure.typical_section.radius_of_gyration_r_alpha", kFinite, "semi-chords",
             TO(model.structure.section.radius_of_gyration_r_alpha)),
      number("structure.typical_section.frequency_ratio", kFinite, "",
             TO(model.structure.section.frequency_ratio)),
      number("structure.typical_section.mass_ratio_mu", kFinite, "",
             TO(model.structure.section.mass_ratio_mu)),
      number("structure.typical_section.pitch_frequency_rad_s", kFinite, "rad/s",
             TO(model.structure.section.pitch_frequency_rad_s)),
      number("structure.typical_section.plunge_damping_ratio", kFinite, "",
             [](Draft& d, double v) { d.c.model.structure.section.plunge_damping_ratio = d.si.plunge_damping_ratio = v; }),
      number("structure.typical_section.pitch_damping_ratio", kFinite, "",
             [](Draft& d, double v) { d.c.model.structure.section.pitch_damping_ratio = d.si.pitch_damping_ratio = v; }),
      number("structure.typical_section.heave_mass_ratio", kFinite, "",
             TO(model.structure.section.heave_mass_ratio)),
      number("structure.typical_section.plunge_c2", kFinite, "", TO(model.structure.section.plunge_c2)),
      number("structure.typical_section.plunge_c3", kFinite, "", TO(model.structure.section.plunge_c3)),
      number("structure.typical_section.pitch_c2_per_rad", kFinite, "1/rad",
             TO(model.structure.section.pitch_c2_per_rad)),
      number("structure.typical_section.pitch_c3_per_rad2", kFinite, "1/rad^2",
             TO(model.structure.section.pitch_c3_per_rad2)),
      angle("structure.typical_section.pitch_freeplay_gap_deg", kFinite, [](Draft& d, double v) {
        d.c.model.structure.section.pitch_freeplay_gap_rad = d.si.pitch_freeplay_gap_rad = v;
      }),
      angle("structure.typical_section.pitch_freeplay_offset_deg", kFinite, [](Draft& d, double v) {
        d.c.model.structure.section.pitch_freeplay_offset_rad = d.si.pitch_freeplay_offset_rad = v;
      }),
      // The SI form (TypicalSectionSi; one form or the other, check_consistency).
      number("structure.typical_section.span_m", kFinite, "m", TO_SI(span_m)),
      number("structure.typical_section.pitch_inertia_kg_m2", kFinite, "kg m^2", TO_SI(pitch_inertia_kg_m2)),
      number("structure.typical_section.wing_mass_kg", kFinite, "kg", TO_SI(wing_mass_kg)),
      number("structure.typical_section.heave_mass_kg", kFinite, "kg", TO_SI(heave_mass_kg)),
      number("structure.typical_section.plunge_stiffness_n_m", kFinite, "N/m", TO_SI(plunge_stiffness_n_m)),
      number("structure.typical_section.pitch_stiffness_n_m_rad", kFinite, "N m/rad", TO_SI(pitch_stiffness_n_m_rad)),
      number("structure.typical_section.plunge_stiffness2_n_m2", kFinite, "N/m^2", TO_SI(plunge_stiffness2_n_m2)),
      number("structure.typical_section.plunge_stiffness3_n_m3", kFinite, "N/m^3", TO_SI(plunge_stiffness3_n_m3)),
      number("structure.typical_section.pitch_stiffness2_n_m_rad2", kFinite, "N m/rad^2",
             TO_SI(pitch_stiffness2_n_m_rad2)),
      number("structure.typical_section.pitch_stiffness3_n_m_rad3", kFinite, "N m/rad^3",
             TO_SI(pitch_stiffness3_n_m_rad3)),
      number("structure.typical_section.plunge_damping_n_s_m", kFinite, "N s/m", TO_SI(plunge_damping_n_s_m)),
      number("structure.typical_section.pitch_damping_n_m_s_rad", kFinite, "N m s/rad",
             TO_SI(pitch_damping_n_m_s_rad)),

      choice("aero.spanwise", {"reference_station", "strip"},
             [](Draft& d, std::size_t i) {
               d.c.model.aero.spanwise = i == 0 ? SpanwiseKind::kReferenceStation : SpanwiseKind::kStrip;
             }),
      integer("aero.strip_stations", 1, TO(model.aero.strip_stations)),
      number("aero.strip_monitor_xi", kFinite, "fraction of the span", TO(model.aero.strip_monitor_xi)),

      number("aero.lift.s1", kFinite, "", TO(model.aero.lift.s1)),
      number("aero.lift.s2", kFinite, "", TO(model.aero.lift.s2)),
      number("aero.lift.s3", kFinite, "", TO(model.aero.lift.s3)),
      number("aero.lift.a0_per_rad", kFinite, "1/rad", TO(model.aero.lift.a0)),
      number("aero.moment.s1", kFinite, "", TO(model.aero.moment.s1)),
      number("aero.moment.s2", kFinite, "", TO(model.aero.moment.s2)),
      number("aero.moment.s3", kFinite, "", TO(model.aero.moment.s3)),
      number("aero.moment.a0_per_rad", kFinite, "1/rad", TO(model.aero.moment.a0)),

      choice("aero.lag.model", {"onera", "jones"},
             [](Draft& d, std::size_t i) {
               d.c.model.aero.lag = i == 0 ? LagKind::kOnera : LagKind::kJones;
             }),
      number("aero.lag.lambda1", kFinite, "", TO(model.aero.lambda1)),
      number("aero.lag.lambda2", kFinite, "", TO(model.aero.lambda2)),

      number("aero.stall.r10", kFinite, "", TO(model.aero.stall.r10)),
      number("aero.stall.r12", kFinite, "", TO(model.aero.stall.r12)),
      number("aero.stall.r20", kFinite, "", TO(model.aero.stall.r20)),
      number("aero.stall.r22", kFinite, "", TO(model.aero.stall.r22)),
      number("aero.stall.r30", kFinite, "", TO(model.aero.stall.r30)),
      number("aero.stall.r32", kFinite, "", TO(model.aero.stall.r32)),

      choice("aero.polar.kind", {"break_point", "table", "linear"},
             [](Draft& d, std::size_t i) {
               d.c.model.aero.polar.kind = i == 0   ? PolarDefinition::Kind::kBreakPoint
                                           : i == 1 ? PolarDefinition::Kind::kTable
                                                    : PolarDefinition::Kind::kLinear;
             }),
      angle("aero.polar.stall_angle_deg", kFinite, TO(model.aero.polar.stall_angle_rad)),
      number("aero.polar.lift_deviation_slope_per_rad", kFinite, "1/rad",
             TO(model.aero.polar.lift_deviation_slope)),
      number("aero.polar.moment_deviation_slope_per_rad", kFinite, "1/rad",
             TO(model.aero.polar.moment_deviation_slope)),
      text("aero.polar.table_file", [](Draft& d, std::string v) { d.table_file = std::move(v); }),

      number("disturbance.q1", kFinite, "", TO(disturbance.q[0])),
      number("disturbance.q2", kFinite, "", TO(disturbance.q[1])),
      number("disturbance.q1_rate_per_s", kFinite, "1/s", TO(disturbance.q_rate_per_s[0])),
      number("disturbance.q2_rate_per_s", kFinite, "1/s", TO(disturbance.q_rate_per_s[1])),
      number("disturbance.impulse_time_s", kNonNegative, "s", TO(disturbance.impulse_time_s)),
      number("disturbance.impulse_q1_rate_per_s", kFinite, "1/s",
             TO(disturbance.impulse_q_rate_per_s[0])),
      number("disturbance.impulse_q2_rate_per_s", kFinite, "1/s",
             TO(disturbance.impulse_q_rate_per_s[1])),
      number("disturbance.gust_peak_velocity_m_s", kFinite, "m/s",
             TO(disturbance.gust.peak_velocity_m_s)),
      number("disturbance.gust_start_s", kNonNegative, "s", TO(disturbance.gust.start_s)),
      number("disturbance.gust_duration_s", kNonNegative, "s", TO(disturbance.gust.duration_s)),

      number("simulation.duration_s", kPositive, "s", TO(simulation.duration_s)),
      choice("simulation.start", {"equilibrium", "undeformed"},
             [](Draft& d, std::size_t i) { d.c.simulation.start_from_equilibrium = i == 0; }),
      choice("simulation.method", {"adams", "bdf"},
             [](Draft& d, std::size_t i) {
               d.c.simulation.cvode.method = i == 0 ? CvodeMethod::kAdams : CvodeMethod::kBdf;
             }),
      number("simulation.relative_tolerance", kOpenUnit, "",
             TO(simulation.cvode.tolerances.relative)),
      number("simulation.absolute_tolerance", kPositive, "",
             TO(simulation.cvode.tolerances.absolute)),
      number("simulation.max_step_s", kNonNegative, "s", TO(max_step_s)),
      angle("simulation.alpha_limit_deg", kAlphaLimitDeg, TO(simulation.alpha_limit_rad)),
      number("simulation.modal_limit", kPositive, "", TO(simulation.modal_limit)),
      choice("simulation.section", {"q1", "q2"},
             [](Draft& d, std::size_t i) { d.c.simulation.section_mode = static_cast<int>(i); }),
      number("simulation.settle_tolerance", kPositive, "", TO(simulation.settle_tolerance)),
      integer("simulation.settle_cycles", 1, TO(simulation.settle_cycles)),
      number("simulation.decay_fraction", kOpenUnit, "", TO(simulation.decay_fraction)),
      number("simulation.output_interval_s", kNonNegative, "s", TO(simulation.output_interval_s)),
      integer("simulation.harmonic_samples", 8, TO(simulation.harmonic_samples)),
      integer("simulation.max_history_rows", 1, TO(simulation.max_history_rows)),
      integer("simulation.max_steps", 1, TO(simulation.max_steps)),
  };
  return keys;
}

#undef TO
#undef TO_SI

const KeySpec* find_spec(std::string_view key) {
  const auto& keys = schema();
  const auto it =
      std::find_if(keys.begin(), keys.end(), [key](const KeySpec& s) { return s.key == key; });
  return it == keys.end() ? nullptr : &*it;
}

// Tables of the schema ("" is the root): every proper prefix of a key.
bool is_section(std::string_view path) {
  if (path.empty()) return true;
  return std::any_of(schema().begin(), schema().end(), [path](const KeySpec& s) {
    return s.key.size() > path.size() && within(s.key, path);
  });
}

// The names allowed directly inside a table, for the unknown-key message.
std::string children_of(std::string_view table) {
  std::vector<std::string_view> names;
  for (const KeySpec& s : schema()) {
    if (table.empty() || (s.key.size() > table.size() && within(s.key, table))) {
      std::string_view rest = s.key.substr(table.empty() ? 0 : table.size() + 1);
      rest = rest.substr(0, rest.find('.'));
      if (std::find(names.begin(), names.end(), rest) == names.end()) names.push_back(rest);
    }
  }
  return fmt::format("{}", fmt::join(names, ", "));
}

/// Keys that only make sense for one value of a selector key: giving them with another
/// value is an error rather than silently ignored.
struct Applicability {
  std::string_view key;  // a key or a table
  std::string_view selector;
  std::string_view value;
};

constexpr Applicability kApplicability[] = {
    {"structure.cantilever", "structure.kind", "cantilever"},
    {"structure.typical_section", "structure.kind", "typical_section"},
    {"structure.modal", "structure.kind", "modal"},
    {"structure.cantilever.reference_station", "aero.spanwise", "reference_station"},
    {"structure.cantilever.reference_phi_h", "aero.spanwise", "reference_station"},
    {"structure.cantilever.reference_phi_a", "aero.spanwise", "reference_station"},
    {"aero.strip_stations", "aero.spanwise", "strip"},
    {"aero.strip_monitor_xi", "aero.spanwise", "strip"},
    {"aero.lag.lambda1", "aero.lag.model", "onera"},
    {"aero.lag.lambda2", "aero.lag.model", "onera"},
    {"aero.polar.stall_angle_deg", "aero.polar.kind", "break_point"},
    {"aero.polar.lift_deviation_slope_per_rad", "aero.polar.kind", "break_point"},
    {"aero.polar.moment_deviation_slope_per_rad", "aero.polar.kind", "break_point"},
    {"aero.polar.table_file", "aero.polar.kind", "table"},
};

// [aero.stall.fit]: not in the schema (it is not a scalar key, nor settable by a study), read
// and checked by CaseReader::read_stall_fit.
constexpr std::string_view kStallFitTable = "aero.stall.fit";

// ------------------------------------------------------------------------------------------
// Reading: the parsed file, the overrides merged into it, and the provenance of every value
// so that a message can name the file or the --set argument it came from.

const toml::node* lookup(const toml::table& root, std::string_view key) {
  const toml::node* node = &root;
  for (const std::string& part : split_key(key)) {
    const toml::table* table = node->as_table();
    if (table == nullptr || (node = table->get(part)) == nullptr) return nullptr;
  }
  return node == &root ? nullptr : node;
}

class CaseReader {
 public:
  CaseReader(std::string file, toml::table root)
      : file_(std::move(file)), file_root_(root), root_(std::move(root)) {}

  void apply_override(const std::string& argument);
  void check_unknown_keys() const { check_table(root_, ""); }
  [[nodiscard]] Draft read() const;
  /// The file with the overrides merged in.
  [[nodiscard]] const toml::table& merged() const { return root_; }

 private:
  void check_table(const toml::table& table, const std::string& path) const;
  void read_value(std::string_view key, const toml::node& node, const Number& rule, Draft& d) const;
  void read_value(std::string_view key, const toml::node& node, const Integer& rule,
                  Draft& d) const;
  void read_value(std::string_view key, const toml::node& node, const Choice& rule, Draft& d) const;
  void read_value(std::string_view key, const toml::node& node, const Text& rule, Draft& d) const;
  void check_applicability() const;
  void check_consistency(const Draft& d) const;
  void load_polar_table(Draft& d) const;
  void resolve_cantilever(Draft& d) const;
  void load_modal_file(Draft& d) const;
  void read_stall_fit(Draft& d) const;
  [[nodiscard]] fs::path relative_to_case(const std::string& file) const {
    fs::path path = file;
    return path.is_relative() ? fs::path(file_).parent_path() / path : path;
  }
  [[nodiscard]] std::string selected(std::string_view selector) const;
  [[nodiscard]] std::string origin(std::string_view key) const;
  [[noreturn]] void fail(std::string_view key, const std::string& message) const {
    throw CaseError(fmt::format("{}: {}", origin(key), message));
  }
  // "<origin>: key = value: why"
  [[noreturn]] void reject(std::string_view key, const toml::node& value,
                           const std::string& why) const {
    fail(key, fmt::format("{} = {}: {}", key, describe(value), why));
  }

  std::string file_;
  toml::table file_root_;  // as parsed: tells whether a value came from the file or an override
  toml::table root_;       // with the overrides merged in
  std::vector<std::pair<std::string, std::string>> overrides_;  // key, the whole argument
};

// The last override that set the key or a table around it; else the file if the key is in it;
// else the override that created the key by setting something inside it.
std::string CaseReader::origin(std::string_view key) const {
  for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
    if (within(key, it->first)) return "--set " + it->second;
  }
  if (lookup(file_root_, key) != nullptr) return file_;
  for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
    if (within(it->first, key)) return "--set " + it->second;
  }
  return file_;
}

// A --set value is a TOML value; a bare word that is not one (bdf, polars/naca.csv) is taken as
// a string so that the shell's quoting is not needed for the common case.
toml::table parse_override_value(std::string_view text, const std::string& where) {
  std::string why;
  try {
    toml::table parsed =
        toml::parse(std::string_view("v = " + std::string(text)), std::string_view("--set"));
    if (parsed.size() == 1 && parsed.contains("v")) return parsed;
    why = "more than one value";
  } catch (const toml::parse_error& e) {
    why = std::string(e.description());
  }
  const bool bare_word =
      !text.empty() && text.find_first_of(" \t\r\n\"'=#[]{},") == std::string_view::npos;
  if (bare_word) {
    toml::table parsed;
    parsed.insert("v", std::string(text));
    return parsed;
  }
  throw CaseError(fmt::format(
      "{}: '{}' is not a TOML value ({}); quote text for TOML, e.g. --set 'name=\"my case\"'",
      where, text, why));
}

void CaseReader::apply_override(const std::string& argument) {
  const std::string where = "--set " + argument;
  const std::size_t eq = argument.find('=');
  if (eq == std::string::npos) {
    throw CaseError(where + ": expected key=value, e.g. --set aero.stall.r10=0.3");
  }
  const std::string key(trim(std::string_view(argument).substr(0, eq)));
  const std::vector<std::string> parts = split_key(key);
  if (parts.empty()) {
    throw CaseError(fmt::format(
        "{}: '{}' is not a dotted key of bare names (letters, digits, _ and -)", where, key));
  }
  toml::table parsed = parse_override_value(trim(std::string_view(argument).substr(eq + 1)), where);

  // Walk down to the key's table, creating missing tables on the way.
  toml::table* table = &root_;
  std::string path;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    path = join_key(path, parts[i]);
    if (table->get(parts[i]) == nullptr) table->insert(parts[i], toml::table{});
    toml::node* next = table->get(parts[i]);
    if (!next->is_table()) {
      throw CaseError(fmt::format("{}: {} = {} is not a table", where, path, describe(*next)));
    }
    table = next->as_table();
  }
  parsed.get("v")->visit(
      [&](auto& value) { table->insert_or_assign(parts.back(), std::move(value)); });
  overrides_.emplace_back(key, argument);
}

void CaseReader::check_table(const toml::table& table, const std::string& path) const {
  for (auto&& [name, node] : table) {
    const std::string key = join_key(path, name.str());
    if (is_bare_key(name.str()) && find_spec(key) != nullptr) continue;  // type checked when read
    if (key == kStallFitTable) continue;                                  // read_stall_fit checks it
    if (is_bare_key(name.str()) && is_section(key)) {
      if (!node.is_table()) reject(key, node, fmt::format("expected a table [{}]", key));
      check_table(*node.as_table(), key);
      continue;
    }
    fail(key,
         fmt::format("unknown key '{}' (known {}: {})", key,
                     path.empty() ? std::string("at the top level") : fmt::format("in [{}]", path),
                     children_of(path)));
  }
}

void CaseReader::read_value(std::string_view key, const toml::node& node, const Number& rule,
                            Draft& d) const {
  double v = 0.0;
  if (const auto* i = node.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = node.as_floating_point()) {
    v = f->get();
  } else {
    reject(key, node,
           fmt::format("expected a number{}, got {}", unit_note(rule.unit), type_name(node)));
  }
  if (!std::isfinite(v)) reject(key, node, "must be a finite number" + unit_note(rule.unit));
  if (!rule.range.contains(v)) reject(key, node, rule.range.text() + unit_note(rule.unit));
  rule.store(d, v * rule.to_si);
}

void CaseReader::read_value(std::string_view key, const toml::node& node, const Integer& rule,
                            Draft& d) const {
  const auto* i = node.as_integer();
  if (i == nullptr) reject(key, node, "expected an integer, got " + type_name(node));
  if (i->get() > INT_MAX) {
    reject(key, node, fmt::format("out of range: must be an integer from {} to {}", rule.min, INT_MAX));
  }
  if (i->get() < rule.min) reject(key, node, fmt::format("must be an integer in [{}, {}]", rule.min, INT_MAX));
  rule.store(d, static_cast<int>(i->get()));
}

void CaseReader::read_value(std::string_view key, const toml::node& node, const Choice& rule,
                            Draft& d) const {
  const auto* s = node.as_string();
  const auto it = s == nullptr ? rule.choices.end()
                               : std::find(rule.choices.begin(), rule.choices.end(), s->get());
  if (it == rule.choices.end()) {
    std::vector<std::string> choices;
    for (std::string_view c : rule.choices) choices.push_back(in_quotes(c));
    reject(key, node, fmt::format("must be one of {}", fmt::join(choices, ", ")));
  }
  rule.store(d, static_cast<std::size_t>(it - rule.choices.begin()));
}

void CaseReader::read_value(std::string_view key, const toml::node& node, const Text& rule,
                            Draft& d) const {
  const auto* s = node.as_string();
  if (s == nullptr) reject(key, node, "expected a string, got " + type_name(node));
  rule.store(d, s->get());
}

// The selector's value in the merged table, or its default (the first choice).
std::string CaseReader::selected(std::string_view selector) const {
  if (const toml::node* node = lookup(root_, selector); node != nullptr && node->is_string()) {
    return node->as_string()->get();
  }
  return std::string(std::get<Choice>(find_spec(selector)->rule).choices.front());
}

void CaseReader::check_applicability() const {
  for (const Applicability& a : kApplicability) {
    const toml::node* node = lookup(root_, a.key);
    if (node == nullptr) continue;
    const std::string value = selected(a.selector);
    if (value == a.value) continue;
    const bool defaulted = lookup(root_, a.selector) == nullptr;
    fail(a.key, fmt::format("{} is given, but {} = {}{}: it only applies when {} = {}",
                            node->is_table() ? fmt::format("[{}]", a.key) : std::string(a.key),
                            a.selector, in_quotes(value), defaulted ? " (the default)" : "",
                            a.selector, in_quotes(a.value)));
  }
}

// The keys only the nondimensional form of [structure.typical_section] has, and those only the
// SI form has (elastic_axis_a_h, static_unbalance_x_alpha and the damping ratios are shared).
constexpr std::string_view kSectionGroupKeys[] = {
    "structure.typical_section.radius_of_gyration_r_alpha", "structure.typical_section.frequency_ratio",
    "structure.typical_section.mass_ratio_mu",              "structure.typical_section.pitch_frequency_rad_s",
    "structure.typical_section.heave_mass_ratio",           "structure.typical_section.plunge_c2",
    "structure.typical_section.plunge_c3",                  "structure.typical_section.pitch_c2_per_rad",
    "structure.typical_section.pitch_c3_per_rad2",
};
constexpr std::string_view kSectionSiKeys[] = {
    "structure.typical_section.span_m",
    "structure.typical_section.pitch_inertia_kg_m2",
    "structure.typical_section.wing_mass_kg",
    "structure.typical_section.heave_mass_kg",
    "structure.typical_section.plunge_stiffness_n_m",
    "structure.typical_section.pitch_stiffness_n_m_rad",
    "structure.typical_section.plunge_stiffness2_n_m2",
    "structure.typical_section.plunge_stiffness3_n_m3",
    "structure.typical_section.pitch_stiffness2_n_m_rad2",
    "structure.typical_section.pitch_stiffness3_n_m_rad3",
    "structure.typical_section.plunge_damping_n_s_m",
    "structure.typical_section.pitch_damping_n_m_s_rad",
};
// The SI keys without which the SI form is incomplete (no default makes physical sense).
constexpr std::string_view kSectionSiRequired[] = {
    "structure.typical_section.pitch_inertia_kg_m2",  "structure.typical_section.wing_mass_kg",
    "structure.typical_section.heave_mass_kg",        "structure.typical_section.plunge_stiffness_n_m",
    "structure.typical_section.pitch_stiffness_n_m_rad",
};

// Rules about the file that involve more than one key.
void CaseReader::check_consistency(const Draft& d) const {
  const ModelDefinition& m = d.c.model;
  const std::string_view* si_key = nullptr;
  for (const std::string_view& k : kSectionSiKeys) {
    if (si_key == nullptr && lookup(root_, k) != nullptr) si_key = &k;
  }
  if (si_key != nullptr) {
    for (const std::string_view& k : kSectionGroupKeys) {
      if (lookup(root_, k) != nullptr) {
        fail(k, fmt::format("{} (the nondimensional form) and {} (the SI form) are both given: "
                            "[structure.typical_section] takes one form or the other (docs/cases.md)",
                            k, *si_key));
      }
    }
    for (const std::string_view& k : kSectionSiRequired) {
      if (lookup(root_, k) == nullptr) {
        fail(*si_key, fmt::format("{} is given, so [structure.typical_section] is in SI and needs {} too",
                                  *si_key, k));
      }
    }
    for (const auto& [damper, ratio] :
         {std::pair{"structure.typical_section.plunge_damping_n_s_m", "structure.typical_section.plunge_damping_ratio"},
          std::pair{"structure.typical_section.pitch_damping_n_m_s_rad",
                    "structure.typical_section.pitch_damping_ratio"}}) {
      if (lookup(root_, damper) != nullptr && lookup(root_, ratio) != nullptr) {
        fail(damper, fmt::format("{} and {} are both given: the damping is one or the other", damper, ratio));
      }
    }
  }
  // The cantilever: one form of the axes and one of each stiffness.
  constexpr std::string_view kAxes[] = {"structure.cantilever.elastic_axis_a_h",
                                        "structure.cantilever.mass_axis_x_alpha"};
  constexpr std::string_view kPercent[] = {"structure.cantilever.elastic_axis_percent_chord",
                                           "structure.cantilever.mass_centre_percent_chord"};
  for (const std::string_view& p : kPercent) {
    for (const std::string_view& a : kAxes) {
      if (lookup(root_, p) != nullptr && lookup(root_, a) != nullptr) {
        fail(p, fmt::format("{} and {} are both given: the axes are given as a_h and x_alpha or as positions in % "
                            "chord, not both",
                            p, a));
      }
    }
  }
  if ((lookup(root_, kPercent[0]) != nullptr) != (lookup(root_, kPercent[1]) != nullptr)) {
    const std::string_view given = lookup(root_, kPercent[0]) != nullptr ? kPercent[0] : kPercent[1];
    fail(given, fmt::format("{} is given without {}: the positions in % chord come as a pair", given,
                            given == kPercent[0] ? kPercent[1] : kPercent[0]));
  }
  for (const auto& [stiffness, frequency] :
       {std::pair{"structure.cantilever.bending_stiffness_n_m2", "structure.cantilever.bending_frequency_rad_s"},
        std::pair{"structure.cantilever.torsion_stiffness_n_m2", "structure.cantilever.torsion_frequency_rad_s"}}) {
    if (lookup(root_, stiffness) != nullptr && lookup(root_, frequency) != nullptr) {
      fail(stiffness, fmt::format("{} and {} are both given: the stiffness is given as one or the other", stiffness,
                                  frequency));
    }
  }
  if (m.structure.kind == StructureKind::kModal && !d.modal_file) {
    fail("structure.kind", "structure.kind = \"modal\" needs structure.modal.file, a modal CSV (docs/cases.md, "
                           "\"The modal CSV\"; `stallflutter modes --out` writes one)");
  }
  if (m.aero.polar.kind == PolarDefinition::Kind::kTable && !d.table_file) {
    fail("aero.polar.kind",
         "aero.polar.kind = \"table\" needs aero.polar.table_file, a CSV file "
         "with the columns alpha_deg, cl, cm");
  }
}

// The % chord positions and the stiffnesses into CantileverWing's a_h, x_alpha and frequencies
// (a stiffness with a non-positive mass or span gives NaN, which Validate refuses by the mass's
// or the span's key first).
void CaseReader::resolve_cantilever(Draft& d) const {
  CantileverWing& w = d.c.model.structure.cantilever;
  if (d.elastic_axis_percent_chord && d.mass_centre_percent_chord) {
    const ChordwiseAxes axes = chordwise_axes_from_percent_chord(*d.elastic_axis_percent_chord, *d.mass_centre_percent_chord);
    w.elastic_axis_a_h = axes.elastic_axis_a_h;
    w.mass_axis_x_alpha = axes.mass_axis_x_alpha;
  }
  CantileverProperties p;
  p.semi_span_m = w.span_m;
  p.mass_per_length_kg_m = w.mass_per_length_kg_m;
  p.inertia_per_length_kg_m = w.inertia_per_length_kg_m;
  if (d.bending_stiffness_n_m2) {
    p.bending_stiffness_n_m2 = *d.bending_stiffness_n_m2;
    w.bending_frequency_rad_s = p.first_bending_frequency_rad_s();
  }
  if (d.torsion_stiffness_n_m2) {
    p.torsion_stiffness_n_m2 = *d.torsion_stiffness_n_m2;
    w.torsion_frequency_rad_s = p.first_torsion_frequency_rad_s();
  }
}

void CaseReader::load_modal_file(Draft& d) const {
  if (d.c.model.structure.kind != StructureKind::kModal) return;
  const std::string key = "structure.modal.file";
  const fs::path file = relative_to_case(*d.modal_file);
  try {
    d.c.model.structure.modal.model = std::make_shared<const ModalModel>(read_modal_file(file.string()));
  } catch (const ModalFileError& e) {
    fail(key, fmt::format("{} = {}: {}", key, in_quotes(*d.modal_file), e.what()));
  }
  d.c.model.structure.modal.source = in_quotes(*d.modal_file);
}

// The covariance of the fitted stall coefficients (fit --out writes it): the names are stall
// coefficients, each once; the covariance is k x k for k names, finite, symmetric and positive
// semi-definite to rounding (CorrelatedNormal::IsValid, the check of the study that draws from
// it); degrees_of_freedom, if given, an integer >= 1.
void CaseReader::read_stall_fit(Draft& d) const {
  const toml::node* node = lookup(root_, kStallFitTable);
  if (node == nullptr) return;
  const std::string t(kStallFitTable);
  if (!node->is_table()) reject(t, *node, fmt::format("expected a table [{}] (parameters, covariance, degrees_of_freedom)", t));
  const toml::table& table = *node->as_table();
  for (auto&& [name, value] : table) {
    const std::string k(name.str());
    if (k != "parameters" && k != "covariance" && k != "degrees_of_freedom") {
      fail(t + "." + k, fmt::format("unknown key '{}.{}' (known in [{}]: parameters, covariance, degrees_of_freedom)", t,
                                    k, t));
    }
  }
  StallFitCovariance fit;
  const std::string parameters_key = t + ".parameters", covariance_key = t + ".covariance";
  const toml::node* parameters = table.get("parameters");
  if (parameters == nullptr) {
    fail(t, fmt::format("[{}] needs parameters, the fitted coefficients (e.g. [\"r10\", \"r20\"])", t));
  }
  const toml::array* names = parameters->as_array();
  if (names == nullptr || names->empty()) {
    reject(parameters_key, *parameters, "expected a non-empty array of stall coefficient names (r10, r12, r20, r22, r30, r32)");
  }
  const std::array<double, 6> values = to_array(d.c.model.aero.stall);
  CorrelatedNormal distribution;
  for (const toml::node& n : *names) {
    const auto* name = n.as_string();
    const auto* it = name == nullptr ? kStallCoefficientNames.end()
                                     : std::find(kStallCoefficientNames.begin(), kStallCoefficientNames.end(), name->get());
    if (it == kStallCoefficientNames.end()) {
      reject(parameters_key, *parameters,
             fmt::format("{} is not a stall coefficient (r10, r12, r20, r22, r30, r32)", describe(n)));
    }
    if (std::find(fit.parameters.begin(), fit.parameters.end(), name->get()) != fit.parameters.end()) {
      reject(parameters_key, *parameters, fmt::format("{} appears twice: each fitted coefficient is named once", describe(n)));
    }
    fit.parameters.push_back(name->get());
    distribution.mean.push_back(values[static_cast<std::size_t>(it - kStallCoefficientNames.begin())]);
  }
  const std::size_t k = fit.parameters.size();
  const toml::node* covariance = table.get("covariance");
  if (covariance == nullptr) {
    fail(t, fmt::format("[{}] needs covariance, the {} x {} covariance of the parameters", t, k, k));
  }
  const toml::array* rows = covariance->as_array();
  if (rows == nullptr || rows->size() != k) {
    reject(covariance_key, *covariance,
           fmt::format("expected {} rows (arrays) of {} numbers, one per parameter ({} given)", k, k,
                       rows == nullptr ? std::string("not an array") : fmt::format("{} rows", rows->size())));
  }
  for (std::size_t r = 0; r < k; ++r) {
    const toml::array* row = rows->get(r)->as_array();
    std::vector<double> numbers;
    for (std::size_t c = 0; row != nullptr && c < row->size(); ++c) {
      const toml::node& cell = *row->get(c);
      if (const auto* i = cell.as_integer()) numbers.push_back(static_cast<double>(i->get()));
      else if (const auto* f = cell.as_floating_point()) numbers.push_back(f->get());
      else break;
    }
    if (row == nullptr || numbers.size() != k || row->size() != k) {
      reject(covariance_key, *covariance, fmt::format("row {} must be an array of {} numbers (a square matrix)", r + 1, k));
    }
    fit.covariance.push_back(std::move(numbers));
  }
  distribution.covariance = fit.covariance;
  if (std::string why; !distribution.IsValid(&why)) {
    reject(covariance_key, *covariance, fmt::format("not a covariance: {}", why));
  }
  if (const toml::node* dof = table.get("degrees_of_freedom")) {
    const auto* i = dof->as_integer();
    if (i == nullptr || i->get() < 1 || i->get() > INT_MAX) {
      reject(t + ".degrees_of_freedom", *dof, "must be an integer >= 1 (the residuals less the fitted coefficients)");
    }
    fit.degrees_of_freedom = static_cast<int>(i->get());
  }
  d.c.stall_fit = std::move(fit);
}

void CaseReader::load_polar_table(Draft& d) const {
  if (d.c.model.aero.polar.kind != PolarDefinition::Kind::kTable) return;
  const std::string key = "aero.polar.table_file";
  fs::path file = *d.table_file;
  if (file.is_relative()) file = fs::path(file_).parent_path() / file;
  std::ifstream in;
  if (const auto why = open_input(file, in)) {
    fail(key, fmt::format("{} = {}: cannot open '{}': {}", key, in_quotes(*d.table_file),
                          file.string(), *why));
  }
  const PolarTable table = parse_polar_table(in, file.string());
  PolarDefinition& polar = d.c.model.aero.polar;
  polar.table_alpha_rad.clear();
  for (double a : table.alpha_deg) polar.table_alpha_rad.push_back(a * kRadPerDeg);
  polar.table_cl = table.cl;
  polar.table_cm = table.cm;
}

Draft CaseReader::read() const {
  Draft d;
  for (const KeySpec& spec : schema()) {
    if (const toml::node* node = lookup(root_, spec.key)) {
      std::visit([&](const auto& rule) { read_value(spec.key, *node, rule, d); }, spec.rule);
    }
  }
  check_applicability();
  check_consistency(d);
  load_polar_table(d);
  resolve_cantilever(d);
  load_modal_file(d);
  for (const std::string_view& k : kSectionSiKeys) {
    if (lookup(root_, k) != nullptr) d.c.model.structure.section_si = d.si;
  }
  // The physics rules: the library's, so that the file and the library accept the same models.
  if (std::string why, key; !d.c.model.Validate(&why, &key)) fail(key, why);
  read_stall_fit(d);
  if (d.c.model.strip_theory()) {
    StripStructureResult strip = strip_structure_of(d.c.model);
    if (!strip.usable()) {
      const char* key = d.c.model.structure.kind == StructureKind::kModal ? "structure.modal.file" : "structure.kind";
      fail(key, fmt::format("{}: strip theory cannot be built on this structure: {}", key, strip.message));
    }
    d.c.strip = std::make_shared<const StripStructure>(std::move(strip.structure));
  }
  return d;
}

// ------------------------------------------------------------------------------------------
// Polar table CSV

[[noreturn]] void csv_fail(const std::string& name, int line, std::size_t column,
                           const std::string& message) {
  if (line == 0) throw CaseError(fmt::format("{}: {}", name, message));
  if (column == 0) throw CaseError(fmt::format("{}:{}: {}", name, line, message));
  throw CaseError(fmt::format("{}:{}:{}: {}", name, line, column, message));
}

struct PolarColumns {
  std::size_t count = 0;
  std::size_t alpha = 0, cl = 0, cm = 0;
};

PolarColumns polar_header(const std::vector<CsvField>& fields, const std::string& name, int line) {
  std::vector<std::string_view> names;
  for (const CsvField& f : fields) {
    if (std::find(names.begin(), names.end(), f.text) != names.end()) {
      csv_fail(name, line, f.column,
               fmt::format("column '{}' appears twice in the header", f.text));
    }
    names.push_back(f.text);
  }
  auto index_of = [&](std::string_view column) {
    const auto it = std::find(names.begin(), names.end(), column);
    if (it == names.end()) {
      csv_fail(name, line, 0,
               fmt::format("the header has no column '{}' (it has: {}); a polar table "
                           "needs alpha_deg, cl and cm",
                           column, fmt::join(names, ", ")));
    }
    return static_cast<std::size_t>(it - names.begin());
  };
  return {fields.size(), index_of("alpha_deg"), index_of("cl"), index_of("cm")};
}

}  // namespace

PolarTable parse_polar_table(std::istream& in, const std::string& name) {
  PolarTable table;
  std::optional<PolarColumns> columns;
  std::string line;
  int line_number = 0;
  while (read_csv_line(in, line, line_number)) {
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const std::vector<CsvField> fields = split_csv_fields(line);
    if (!columns) {
      columns = polar_header(fields, name, line_number);
      continue;
    }
    if (fields.size() != columns->count) {
      csv_fail(name, line_number, 0,
               fmt::format("expected {} fields as in the header, found {}", columns->count,
                           fields.size()));
    }
    auto number = [&](std::size_t index, std::string_view column) {
      const CsvField& f = fields[index];
      const std::optional<double> v = parse_double(f.text);
      if (!v)
        csv_fail(name, line_number, f.column,
                 fmt::format("{} = '{}': not a finite number", column, f.text));
      return *v;
    };
    const double alpha = number(columns->alpha, "alpha_deg");
    if (!table.alpha_deg.empty() && alpha <= table.alpha_deg.back()) {
      csv_fail(name, line_number, fields[columns->alpha].column,
               fmt::format("alpha_deg = {} after {}: alpha must be strictly increasing", alpha,
                           table.alpha_deg.back()));
    }
    table.alpha_deg.push_back(alpha);
    table.cl.push_back(number(columns->cl, "cl"));
    table.cm.push_back(number(columns->cm, "cm"));
  }
  if (in.bad()) csv_fail(name, 0, 0, "read error");
  if (!columns) csv_fail(name, 0, 0, "no header line (expected the columns alpha_deg, cl, cm)");
  if (table.alpha_deg.size() < 2) {
    csv_fail(
        name, 0, 0,
        fmt::format("a polar table needs at least 2 data rows, found {}", table.alpha_deg.size()));
  }
  return table;
}

namespace {

// The case file parsed, with the overrides applied in order (not yet checked).
/// The case text `text` as if read from the file `path`, with the overrides applied.
CaseReader read_text_with_overrides(const std::string& text, const std::string& path,
                                    const std::vector<std::string>& set_overrides) {
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    throw CaseError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, e.source().begin.line,
                                e.source().begin.column, e.description()));
  }

  CaseReader reader(path, std::move(root));
  for (const std::string& argument : set_overrides) reader.apply_override(argument);
  return reader;
}

CaseReader read_with_overrides(const std::string& path, const std::vector<std::string>& set_overrides) {
  std::ifstream in;
  if (const auto why = open_input(path, in)) {
    throw CaseError(fmt::format("cannot open case file '{}': {}", path, *why));
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad())
    throw CaseError(fmt::format("cannot read case file '{}': {}", path, std::strerror(errno)));
  return read_text_with_overrides(text, path, set_overrides);
}

Case case_of(const CaseReader& reader, const std::string& path) {
  reader.check_unknown_keys();
  Draft draft = reader.read();
  draft.c.source_path = path;
  return std::move(draft.c);
}

}  // namespace

Case load_case(const std::string& path, const std::vector<std::string>& set_overrides) {
  return case_of(read_with_overrides(path, set_overrides), path);
}

Case load_case_text(const std::string& text, const std::string& source_path,
                    const std::vector<std::string>& set_overrides) {
  return case_of(read_text_with_overrides(text, source_path, set_overrides), source_path);
}

SimulationOptions simulation_options_at(const Case& c, double speed_m_s) {
  SimulationOptions options = c.simulation;
  options.cvode.max_step = c.max_step_s * speed_m_s / c.model.semi_chord_m();  // tau = U t / b
  options.stop = command_stop();  // a command run from Python stops on Ctrl-C
  return options;
}

std::vector<std::string> known_keys() {
  std::vector<std::string> keys;
  for (const KeySpec& s : schema()) keys.emplace_back(s.key);
  return keys;
}

toml::table case_table(const std::string& path, const std::vector<std::string>& set_overrides) {
  return read_with_overrides(path, set_overrides).merged();
}

toml::table case_table_text(const std::string& text, const std::string& source_path,
                            const std::vector<std::string>& set_overrides) {
  return read_text_with_overrides(text, source_path, set_overrides).merged();
}

}  // namespace stallflutter
