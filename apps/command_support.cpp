#include "command_support.hpp"

#include "command_context.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <ostream>
#include <system_error>

#include "output_files.hpp"
#include "stability/floquet.hpp"

namespace stallflutter {

namespace {

int report(std::string_view message, int exit_code) {
  // One write of the whole line: under mpirun, Open MPI's own note on the abort that follows
  // goes to the same terminal and must not land inside it.
  std::cerr << fmt::format("error: {}\n", message) << std::flush;
  return exit_code;
}

/// The ':'-separated fields of `text` (an empty text is one empty field).
std::vector<std::string_view> split_fields(std::string_view text) {
  std::vector<std::string_view> fields;
  for (std::size_t start = 0;;) {
    const std::size_t colon = text.find(':', start);
    fields.push_back(text.substr(start, colon - start));
    if (colon == std::string_view::npos) return fields;
    start = colon + 1;
  }
}

/// The whole field as a number, or empty (from_chars: no locale, no leading blanks or '+').
template <class T>
std::optional<T> parse_number(std::string_view field) {
  T value{};
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

/// The ':'-separated fields of an option's text and their checks; every failure is a
/// UsageError("<flag> <text>: <why> (expected <form>)").
class FieldParser {
 public:
  FieldParser(std::string_view flag, const std::string& text, std::string_view form)
      : flag_(flag), text_(text), form_(form) {}

  [[nodiscard]] UsageError error(std::string_view why) const {
    return UsageError(fmt::format("{} {}: {} (expected {})", flag_, text_, why, form_));
  }

  [[nodiscard]] std::vector<std::string_view> fields(std::size_t count) const {
    std::vector<std::string_view> f = split_fields(text_);
    if (f.size() != count) throw error(fmt::format("not {} numbers separated by ':'", count));
    return f;
  }

  [[nodiscard]] double positive(std::string_view field) const {
    const std::optional<double> v = parse_number<double>(field);
    if (!v) throw error(fmt::format("'{}' is not a number", field));
    if (!std::isfinite(*v)) throw error(fmt::format("'{}' is not finite", field));
    if (*v <= 0.0) throw error(fmt::format("'{}' must be > 0", field));
    return *v;
  }

  [[nodiscard]] int count(std::string_view field) const {
    const std::optional<long long> n = parse_number<long long>(field);
    const bool digits = !field.empty() && std::all_of(field.begin(), field.end(), [](char ch) {
      return std::isdigit(static_cast<unsigned char>(ch)) != 0;
    });
    if ((n && *n > INT_MAX) || (!n && digits)) {
      throw error(fmt::format("N = '{}' is out of range: an integer from 1 to {}", field, INT_MAX));
    }
    if (!n || *n < 1) throw error(fmt::format("N = '{}' must be an integer >= 1", field));
    return static_cast<int>(*n);
  }

 private:
  std::string_view flag_;
  const std::string& text_;
  std::string_view form_;
};

}  // namespace

int run_reporting_failures(const std::function<int()>& command) {
  try {
    return command();
  } catch (const CaseError& e) {
    return report(e.what(), kExitBadInput);
  } catch (const UsageError& e) {
    return report(e.what(), kExitBadInput);
  } catch (const OutputError& e) {
    return report(e.what(), kExitBadInput);
  } catch (const SolverFailure& e) {
    return report(e.what(), kExitSolverFailed);
  } catch (const std::exception& e) {
    return report(fmt::format("internal error: {}", e.what()), kExitInternalError);
  }
}

Case CaseInput::load() const {
  if (const CommandContext* context = current_command_context(); context != nullptr && context->case_override != nullptr) {
    return *context->case_override;
  }
  return load_case(path, overrides);
}

void CaseInput::add_to(CLI::App& command) {
  command.add_option("case", path, "Case file (TOML, keys in docs/cases.md)")
      ->required()
      ->type_name("CASE.toml");
  command
      .add_option(
          "--set", overrides,
          "Override a case-file key before validation, e.g. --set aero.stall.r10=0.3 or "
          "--set simulation.method=bdf (a TOML value; a bare word is a string; repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false)  // one value per --set: `--set k=v CASE.toml` keeps the case
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

template <bool Positive>
void NumberOptionOf<Positive>::add_to(CLI::App& command, const std::string& help) {
  option = command.add_option(flag, value, fmt::format("{} ({})", help, unit))->type_name("NUMBER");
}

template <bool Positive>
std::optional<double> NumberOptionOf<Positive>::get() const {
  if (!given()) return std::nullopt;
  if (Positive && (!std::isfinite(value) || value <= 0.0)) {
    throw UsageError(fmt::format("{} {}: must be a finite number > 0 ({})", flag, value, unit));
  }
  if (!std::isfinite(value)) throw UsageError(fmt::format("{} {}: must be a finite number ({})", flag, value, unit));
  return value;
}

template struct NumberOptionOf<true>;
template struct NumberOptionOf<false>;

double run_speed(const Case& c, const PositiveOption& speed) {
  if (const std::optional<double> u = speed.get()) return *u;
  if (c.speed_m_s) return *c.speed_m_s;
  throw UsageError(
      fmt::format("no speed: give --speed or set flow.speed_m_s in {}", c.source_path));
}

void check_speeds(const Case& c, const std::string& where, std::initializer_list<double> speeds) {
  for (const double u : speeds) {
    if (std::string why; !c.model.ValidateSpeed(u, &why)) throw UsageError(fmt::format("{}: {}", where, why));
  }
}

std::vector<double> Range::values() const {
  std::vector<double> v;
  for (int i = 0; i < count; ++i) v.push_back(count == 1 ? from : from + (to - from) * i / (count - 1));
  return v;
}

Range parse_range(std::string_view flag, const std::string& text) {
  const FieldParser parser(flag, text, "A:B:N with 0 < A <= B and an integer N >= 1");
  const std::vector<std::string_view> f = parser.fields(3);
  const Range range{parser.positive(f[0]), parser.positive(f[1]), parser.count(f[2])};
  if (range.from > range.to) {
    throw parser.error(fmt::format("A = {} exceeds B = {}", range.from, range.to));
  }
  return range;
}

void RangeOption::add_to(CLI::App& command, const std::string& help) {
  option = command.add_option(flag, text, help)->type_name("A:B:N");
}

std::optional<Range> RangeOption::get() const {
  if (!given()) return std::nullopt;
  return parse_range(flag, text);
}

Interval parse_interval(std::string_view flag, const std::string& text) {
  const FieldParser parser(flag, text, "A:B with 0 < A < B");
  const std::vector<std::string_view> f = parser.fields(2);
  const Interval interval{parser.positive(f[0]), parser.positive(f[1])};
  if (interval.low >= interval.high) {
    throw parser.error(fmt::format("A = {} must be below B = {}", interval.low, interval.high));
  }
  return interval;
}

std::string csv_number(double value) { return fmt::format("{:.12g}", value); }

void write_csv_row(std::ostream& os, const std::vector<std::string>& cells) {
  for (std::size_t i = 0; i < cells.size(); ++i) os << (i == 0 ? "" : ",") << cells[i];
  os << '\n';
}

std::string speed_text(bool exists, double speed_m_s) {
  return exists ? fmt::format("{:.6g} m/s", speed_m_s) : std::string("none");
}

std::string case_title(const Case& c) { return c.model.name.empty() ? c.source_path : c.model.name; }

std::string stability_line(const FloquetResult& f) {
  if (!f.usable()) return "Stability         not determined: " + f.message;
  std::complex<double> largest = 0.0;
  for (const std::complex<double>& m : f.multipliers) {
    if (m != f.trivial && std::abs(m) > std::abs(largest)) largest = m;
  }
  return fmt::format("Stability         {} (largest Floquet multiplier |mu| = {:.6g}, {:.6g}{:+.6g}i; trivial one - 1 = {:.1e})",
                     f.stable ? "stable" : "unstable", std::abs(largest), largest.real(), largest.imag(),
                     std::abs(f.trivial - 1.0));
}

bool same_file(const std::string& a, const std::string& b) {
  if (a == b) return true;
  return std::filesystem::path(a).lexically_normal() == std::filesystem::path(b).lexically_normal();
}

SimulationOptions simulate_options(const Case& c, double speed_m_s, std::optional<double> duration_s,
                                   bool no_early_stop, bool allow_unstable_aero, const std::string& integrator,
                                   bool record_history) {
  SimulationOptions options = simulation_options_at(c, speed_m_s);
  if (duration_s) options.duration_s = *duration_s;
  options.early_stop = !no_early_stop;
  options.allow_unstable_aero = allow_unstable_aero;
  options.integrator = parse_integrator(integrator);
  options.record_history = record_history;
  return options;
}

void refuse_failed_run(const SimulationSummary& summary) {
  if (summary.outcome != Outcome::kFailed) return;
  throw SolverFailure("simulation failed: " + summary.termination +
                      (summary.step_limit ? " (the bound on the work of one run; raise it with --set "
                                            "simulation.max_steps=N)"
                                          : ""));
}

IntegratorKind parse_integrator(const std::string& name) {
  for (const IntegratorKind kind : {IntegratorKind::kCvode, IntegratorKind::kDopri5, IntegratorKind::kFehlberg78}) {
    if (name == to_string(kind)) return kind;
  }
  throw UsageError(fmt::format("--integrator {}: unknown integrator (expected cvode, dopri5 or fehlberg78)", name));
}

void check_run_or_refuse(const Case& c, double speed_m_s, bool speed_from_flag, bool duration_from_flag,
                         const SimulationOptions& options) {
  const RunCheck check = check_run(c.model, speed_m_s, c.disturbance, options);
  const std::string speed = speed_from_flag ? fmt::format("--speed {}", speed_m_s)
                                            : fmt::format("{}: flow.speed_m_s = {}", c.source_path, speed_m_s);
  const std::string duration = duration_from_flag
                                   ? fmt::format("--duration {}", options.duration_s)
                                   : fmt::format("{}: simulation.duration_s = {}", c.source_path, options.duration_s);
  switch (check.refusal) {
    case RunRefusal::kNone: return;
    case RunRefusal::kSpeed:
      throw UsageError(fmt::format("{}: {}", speed, check.message));
    case RunRefusal::kTauSpan:
      throw UsageError(fmt::format("{} s at {} m/s spans tau = U t / b = {:.4g}, above {:g}: the time could not "
                                   "resolve a step; shorten the duration",
                                   duration, speed_m_s, check.implied, check.bound));
    case RunRefusal::kHistoryRows:
      throw UsageError(fmt::format(
          "{} s gives {:.4g} history rows (duration / simulation.output_interval_s + 1, interval {:.4g} s), above "
          "simulation.max_history_rows = {:.0f}; raise it with --set simulation.max_history_rows=N, lengthen the "
          "interval or shorten the duration",
          duration, check.implied, options.duration_s / std::max(check.implied - 1.0, 1.0), check.bound));
    case RunRefusal::kSteps:
      throw UsageError(fmt::format("{} s with simulation.max_step_s = {} s needs at least {:.4g} steps, above "
                                   "simulation.max_steps = {:.0f}; raise it with --set simulation.max_steps=N",
                                   duration, c.max_step_s, check.implied, check.bound));
    case RunRefusal::kStartAlpha:
      throw UsageError(fmt::format("{}: geometry.root_angle_deg = {:.6g}: at or beyond the divergence bound "
                                   "simulation.alpha_limit_deg = {:.6g}, the run would start diverged (the bound "
                                   "may be raised up to 90 deg)",
                                   c.source_path, check.implied, check.bound));
    case RunRefusal::kStartModal:
      throw UsageError(fmt::format("{}: the disturbance |(disturbance.q1, disturbance.q2)| = {:.6g}: at or beyond the "
                                   "divergence bound simulation.modal_limit = {:.6g}, the run would start diverged",
                                   c.source_path, check.implied, check.bound));
  }
}

void check_speed_count(std::string_view flag, const std::string& text, int count, int max_speeds) {
  if (count > max_speeds) {
    throw UsageError(fmt::format("{} {}: N = {} speeds exceed the bound of {} (--max-speeds); raise it with "
                                 "--max-speeds {}",
                                 flag, text, count, max_speeds, count));
  }
}

void check_harmonics(int harmonics) {
  if (harmonics < kMinHarmonics || harmonics > kMaxHarmonics) {
    throw UsageError(fmt::format("--harmonics {}: must be an integer from {} to {}", harmonics, kMinHarmonics,
                                 kMaxHarmonics));
  }
}

void require_break_point_polar(const Case& c, std::string_view needs) {
  if (c.model.aero.polar.kind != PolarDefinition::Kind::kBreakPoint) {
    throw UsageError(fmt::format("{}: the polar is {}: {}", c.source_path,
                                 c.model.aero.polar.kind == PolarDefinition::Kind::kTable ? "a table" : "linear", needs));
  }
}

CLI::Option* add_output_option(CLI::App& command, const std::string& flag, std::string& path,
                               const std::string& help, const std::string& type_name) {
  const CLI::Validator not_empty(
      [](std::string& value) { return value.empty() ? std::string("the path is empty") : std::string(); }, "",
      "not empty");
  return command.add_option(flag, path, help)->type_name(type_name)->check(not_empty);
}

void FileOption::add_to(CLI::App& command, const std::string& help) { add_output_option(command, flag, path, help, type); }

void FileOption::write(const std::function<void(std::ostream&)>& contents) const {
  if (given()) write_file_atomically(path, contents);
}

void check_outputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  std::vector<NamedPath> given;
  for (const NamedPath& o : outputs) {
    if (o.path.empty()) continue;
    check_output_directory(o.path);
    given.push_back(o);
  }
  check_distinct_files(inputs, given);
  if (std::any_of(given.begin(), given.end(), [](const NamedPath& o) { return o.path == "-"; })) {
    send_reports_to_standard_error();
  }
}

ProgressLine::ProgressLine() : enabled_(::isatty(::fileno(stderr)) != 0) {}

std::function<void(double, double)> ProgressLine::callback() {
  // A command run from Python reports to the module's callback, not to the terminal.
  if (const CommandContext* context = current_command_context(); context != nullptr) return context->progress;
  if (!enabled_) return {};
  return [this](double t_s, double duration_s) { show(t_s, duration_s); };
}

void ProgressLine::clear() {
  if (width_ == 0) return;
  std::fprintf(stderr, "\r%*s\r", static_cast<int>(width_), "");
  std::fflush(stderr);
  width_ = 0;
}

void ProgressLine::show(double t_s, double duration_s) { show_text(fmt::format("  t = {:.1f} / {:g} s", t_s, duration_s)); }

void ProgressLine::show_text(const std::string& line) {
  if (!enabled_) return;
  width_ = std::max(width_, line.size());
  std::fprintf(stderr, "\r%-*s", static_cast<int>(width_), line.c_str());
  std::fflush(stderr);
}

}  // namespace stallflutter
