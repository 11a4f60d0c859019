#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <ostream>
#include <string>
#include <utility>

#include "analysis_commands.hpp"
#include "case_file.hpp"
#include "command_context.hpp"
#include "json_output.hpp"
#include "model/aeroelastic_system.hpp"
#include "model/static_equilibrium.hpp"
#include "numerics/angles.hpp"
#include "strip_static.hpp"

namespace stallflutter {

namespace {

struct StaticArguments {
  CaseInput input;
  RangeOption speeds{"--speeds"};
  bool json = false;
  int max_speeds = kDefaultMaxSpeeds;
  FileOption out;
};

StaticSweep static_sweep(const Case& c, const Range& speeds) {
  StaticSweep sweep;
  sweep.divergence_speed_m_s = divergence_speed(c.model);
  // The onset may lie beyond the swept speeds; the scan stops at the divergence speed anyway.
  sweep.stall_onset = stall_onset_speed(c.model, 10.0 * speeds.to);
  for (const double u : speeds.values()) {
    const AeroelasticSystem system(c.model, u);
    StaticPoint p{u, solve_static_equilibrium(system, c.simulation.alpha_limit_rad), 0.0};
    p.twist_rad = p.equilibrium.alpha_reference - c.model.root_angle_rad;
    sweep.points.push_back(std::move(p));
  }
  return sweep;
}

constexpr const char* kStaticCsvHeader = "speed_m_s,found,q1,q2,alpha_deg,twist_deg,stalled";

void write_static_csv(std::ostream& os, const StaticSweep& sweep) {
  os << kStaticCsvHeader << '\n';
  for (const StaticPoint& p : sweep.points) {
    const StaticEquilibrium& e = p.equilibrium;
    if (!e.found()) {  // no equilibrium: no numbers to give, the cells stay empty
      write_csv_row(os, {csv_number(p.speed_m_s), "0", "", "", "", "", ""});
      continue;
    }
    write_csv_row(os, {csv_number(p.speed_m_s), "1", csv_number(e.q[0]), csv_number(e.q[1]),
                       csv_number(e.alpha_reference * kDegPerRad),
                       csv_number(p.twist_rad * kDegPerRad), e.stalled ? "1" : "0"});
  }
}

std::string static_table(const StaticSweep& sweep) {
  std::string s = fmt::format(
      "Divergence        {}\nStall onset       {}\n",
      speed_text(std::isfinite(sweep.divergence_speed_m_s), sweep.divergence_speed_m_s),
      speed_text(sweep.stall_onset.found(), sweep.stall_onset.speed_m_s));
  s += fmt::format("{:>10} {:>12} {:>12} {:>10} {:>10}  {}\n", "speed_m_s", "q1", "q2",
                   "alpha_deg", "twist_deg", "flow");
  for (const StaticPoint& p : sweep.points) {
    const StaticEquilibrium& e = p.equilibrium;
    if (!e.found()) {
      const bool beyond = e.termination == StaticEquilibriumTermination::kBeyondAlphaLimit;
      s += fmt::format("{:>10.6g}  {}: {}\n", p.speed_m_s, beyond ? "beyond the alpha limit" : "no equilibrium",
                       e.message);
      continue;
    }
    s += fmt::format("{:>10.6g} {:>12.6g} {:>12.6g} {:>10.6g} {:>10.6g}  {}\n", p.speed_m_s, e.q[0],
                     e.q[1], e.alpha_reference * kDegPerRad, p.twist_rad * kDegPerRad,
                     e.stalled ? "stalled" : "attached");
  }
  return s;
}

int run_static(const StaticArguments& a) {
  const Range speeds = *a.speeds.get();  // a required option
  check_speed_count(a.speeds.flag, a.speeds.text, speeds.count, a.max_speeds);
  const Case c = a.input.load();
  // The groups are monotonic in U: the ends suffice.
  check_speeds(c, fmt::format("{} {}", a.speeds.flag, a.speeds.text), {speeds.from, speeds.to});
  check_outputs({{"CASE", a.input.path}}, {a.out.named()});
  if (c.strip) return run_strip_static(c, speeds, a.out, a.json);
  const StaticSweep sweep = static_sweep(c, speeds);
  a.out.write([&](std::ostream& os) { write_static_csv(os, sweep); });
  if (a.json) {
    print_json(static_sweep_json(sweep));
  } else {
    command_output() << static_table(sweep);
  }
  return kExitOk;  // a speed without an equilibrium is a result (found = 0), not a failure
}

}  // namespace

Command add_static(CLI::App& app) {
  auto args = std::make_shared<StaticArguments>();
  CLI::App* cmd = app.add_subcommand(
      "static",
      "The static aeroelastic equilibrium with stall at each of a range of speeds, with the "
      "divergence and stall-onset speeds");
  args->input.add_to(*cmd);
  args->speeds.add_to(*cmd, "N speeds from A to B m/s (0 < A <= B)");
  args->speeds.option->required();
  cmd->add_flag("--json", args->json, "Print the result as one JSON object");
  args->out.add_to(*cmd, "Write one row per speed to this CSV file");
  cmd->add_option("--max-speeds", args->max_speeds, "Bound on the N of --speeds, >= 1")
      ->capture_default_str()
      ->check(CLI::PositiveNumber)
      ->type_name("N");
  return {cmd, [args] { return run_static(*args); }};
}

}  // namespace stallflutter
