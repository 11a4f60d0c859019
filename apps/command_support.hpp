#pragma once
/// @file
/// What the subcommands share: the failures they report and how, the options every analysis of
/// a case takes (the case file and its --set overrides, positive numbers, A:B:N ranges, a result
/// file), and the progress line of long runs.

#include <CLI/CLI.hpp>
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "case_file.hpp"
#include "commands.hpp"
#include "output_files.hpp"

namespace stallflutter {

struct FloquetResult;

/// A bad option value; reported like a bad case file (exit code 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The solver ran but produced no result (exit code 3).
class SolverFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Runs a command, turning the failures any command can meet into one "error: ..." line on
/// stderr and an exit code.
int run_reporting_failures(const std::function<int()>& command);

/// A subcommand: its parser, and what runs once the whole command line has been parsed.
struct Command {
  CLI::App* parser;
  std::function<int()> run;
};

/// The case file and its --set overrides.
struct CaseInput {
  std::string path;
  std::vector<std::string> overrides;

  void add_to(CLI::App& command);
  /// The case file read with the overrides, or the command context's case_override when it has
  /// one (apps/command_context.hpp: a case the Python module already holds).
  [[nodiscard]] Case load() const;
};

/// A numeric option without a default: empty unless given. Must be finite, and > 0 if
/// `Positive`.
template <bool Positive>
struct NumberOptionOf {
  std::string flag;
  std::string unit;
  double value = 0.0;
  CLI::Option* option = nullptr;

  void add_to(CLI::App& command, const std::string& help);
  [[nodiscard]] bool given() const { return option != nullptr && option->count() > 0; }
  /// The checked value, or empty if the option was not given. Throws UsageError.
  [[nodiscard]] std::optional<double> get() const;
};

/// Finite and > 0 (a speed, a duration, an amplitude).
using PositiveOption = NumberOptionOf<true>;
/// Finite, any sign (a mean angle).
using NumberOption = NumberOptionOf<false>;

/// --speed, else the case's flow.speed_m_s.
double run_speed(const Case& c, const PositiveOption& speed);

/// Throws UsageError "<where>: speed ... m/s: ..." if ModelDefinition::ValidateSpeed refuses
/// one of `speeds` (its reduced frequencies outside the representable window); `where` names
/// the flag and its text, or the case key.
void check_speeds(const Case& c, const std::string& where, std::initializer_list<double> speeds);

/// `A:B:N`: N evenly spaced values from A to B inclusive, 0 < A <= B, N >= 1 (N = 1 gives A).
struct Range {
  double from = 0.0;
  double to = 0.0;
  int count = 1;

  /// The values, computed as from + (to - from) i / (count - 1) like the HB amplitude sweep, so
  /// that a table built from them lines up with the sweep's points digit for digit.
  [[nodiscard]] std::vector<double> values() const;
};

/// Parses `text` given to `flag` as A:B:N. Throws UsageError naming the flag and the text.
Range parse_range(std::string_view flag, const std::string& text);

/// An A:B:N option without a default: empty unless given.
struct RangeOption {
  explicit RangeOption(std::string flag_name) : flag(std::move(flag_name)) {}

  std::string flag;
  std::string text;
  CLI::Option* option = nullptr;

  void add_to(CLI::App& command, const std::string& help);
  [[nodiscard]] bool given() const { return option != nullptr && option->count() > 0; }
  /// The checked range, or empty if the option was not given. Throws UsageError.
  [[nodiscard]] std::optional<Range> get() const;
};

/// An interval `A:B` with 0 < A < B.
struct Interval {
  double low = 0.0;
  double high = 0.0;
};

/// Parses `text` given to `flag` as A:B. Throws UsageError naming the flag and the text.
Interval parse_interval(std::string_view flag, const std::string& text);

/// A number in a CSV cell: 12 significant digits, like the history CSV.
std::string csv_number(double value);

/// One CSV line from its cells.
void write_csv_row(std::ostream& os, const std::vector<std::string>& cells);

/// A speed that may be infinite or absent, for the text reports: "12.3 m/s" or "none".
std::string speed_text(bool exists, double speed_m_s);

/// The case's name, or its file if it has none (the title of a plot or a table).
std::string case_title(const Case& c);

/// "Stability ...": a settled cycle's Floquet verdict in the text reports of `simulate` (both
/// systems) and `crosscheck`.
std::string stability_line(const FloquetResult& f);

/// The same file named two ways (equal once lexically normalised).
bool same_file(const std::string& a, const std::string& b);

/// --integrator NAME: cvode, dopri5 or fehlberg78. Throws UsageError naming the flag.
IntegratorKind parse_integrator(const std::string& name);

/// Refuses (UsageError, exit 2) a run check_run refuses, in the command line's words: the flag
/// or case-file key behind the number (--speed or flow.speed_m_s, --duration or
/// simulation.duration_s, simulation.output_interval_s, simulation.max_step_s, the root angle),
/// the number it implies, the bound and how to raise it. `options` as the run gets them.
void check_run_or_refuse(const Case& c, double speed_m_s, bool speed_from_flag, bool duration_from_flag,
                         const SimulationOptions& options);

/// `simulate`'s run options at `speed_m_s`: the case's (simulation_options_at) with --duration,
/// --no-early-stop, --allow-unstable-aero, --integrator and whether the history is recorded.
SimulationOptions simulate_options(const Case& c, double speed_m_s, std::optional<double> duration_s,
                                   bool no_early_stop, bool allow_unstable_aero, const std::string& integrator,
                                   bool record_history);

/// Throws SolverFailure ("simulation failed: ...", exit 3) for a run that failed, saying how to
/// raise the bound on its work where that stopped it; returns for every other outcome.
void refuse_failed_run(const SimulationSummary& summary);

/// The default bound on the speeds of `sweep` and `static` (--max-speeds).
inline constexpr int kDefaultMaxSpeeds = 100000;

/// Throws UsageError "<flag> A:B:N: N = ... speeds exceed --max-speeds = M ..." if range.count > max_speeds.
void check_speed_count(std::string_view flag, const std::string& text, int count, int max_speeds);

/// The range of --harmonics (N of HB-N) on the command line.
inline constexpr int kMinHarmonics = 1, kMaxHarmonics = 64;

/// Throws UsageError "--harmonics N: ..." unless kMinHarmonics <= N <= kMaxHarmonics.
void check_harmonics(int harmonics);

/// Throws UsageError "<case>: the polar is a table (or linear): <needs>" unless the case has the
/// break-point polar, which the report's closed forms are for.
void require_break_point_polar(const Case& c, std::string_view needs);

/// What `loop --model report` and `fit --model report` need.
inline constexpr std::string_view kReportModelNeeds =
    "--model report needs the break-point polar (aero.polar.kind = \"break_point\"), its closed forms are for it";

/// Registers an output-file option (--out, --plot, --loops-out): an empty path is refused as
/// the command line is parsed ("--out: the path is empty"), never taken as "not given".
CLI::Option* add_output_option(CLI::App& command, const std::string& flag, std::string& path,
                               const std::string& help, const std::string& type_name);

/// An optional result file (--out FILE.csv, --loops-out FILE.csv, --out FILE.toml): checked
/// before the run with the command's other files (check_outputs), written atomically
/// (write_file_atomically); `-` is standard output.
struct FileOption {
  std::string flag = "--out";
  std::string type = "FILE.csv";
  std::string path;

  void add_to(CLI::App& command, const std::string& help);
  [[nodiscard]] bool given() const { return !path.empty(); }
  /// `{flag, path}`, for check_outputs.
  [[nodiscard]] NamedPath named() const { return {flag, path}; }
  /// Writes the file atomically (see write_file_atomically); no-op if not given.
  void write(const std::function<void(std::ostream&)>& contents) const;
};

/// Checks every file a command will write before the run, so that no run is spent on a result
/// that cannot be saved and no input is destroyed: each given output's directory exists
/// (check_output_directory), no output is an input or another output (check_distinct_files).
/// An output `-` (standard output) sends the text and JSON reports to standard error, so that
/// standard output carries the file alone. Outputs with an empty path are not given. Throws
/// OutputError.
void check_outputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

/// A single updating "t = ... / ... s" line on stderr, only when stderr is a terminal (a log
/// file would fill with carriage returns).
class ProgressLine {
 public:
  ProgressLine();
  ~ProgressLine() { clear(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// The callback for SimulationOptions::progress (empty when disabled).
  std::function<void(double, double)> callback();
  void clear();
  /// Whether stderr is a terminal (else nothing is shown).
  [[nodiscard]] bool enabled() const { return enabled_; }
  /// Shows `line` in place of the previous one (when enabled).
  void show_text(const std::string& line);

 private:
  void show(double t_s, double duration_s);

  bool enabled_;
  std::size_t width_ = 0;
};

}  // namespace stallflutter
