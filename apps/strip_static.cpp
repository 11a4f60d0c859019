#include "strip_static.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <ostream>
#include <vector>

#include "command_context.hpp"
#include "csv_text.hpp"
#include "json_output.hpp"
#include "model/linear_stability.hpp"
#include "model/strip_aeroelastic_system.hpp"
#include "numerics/angles.hpp"

namespace stallflutter {
namespace {

struct StripStaticPoint {
  double speed_m_s = 0.0;
  bool found = false;
  std::string message;
  Eigen::VectorXd q;
  double alpha_tip_deg = 0.0, alpha_monitor_deg = 0.0;
  int stalled_stations = 0;
};

}  // namespace

int run_strip_static(const Case& c, const Range& speeds, const FileOption& out, bool json) {
  const StripStructure& structure = *c.strip;
  const int n = structure.mode_count(), stations = structure.station_count();
  const int monitor = nearest_strip_station(structure, c.model.aero.strip_monitor_xi);
  const double root = c.model.root_angle_rad, limit = c.simulation.alpha_limit_rad;
  std::vector<StripStaticPoint> points;
  Eigen::VectorXd start = Eigen::VectorXd::Zero(n);
  std::vector<StripStationOutputs> station(static_cast<std::size_t>(stations));
  for (const double u : speeds.values()) {
    StripAeroelasticSystem system(structure, c.model.aero, root, u);
    const StripEquilibrium e = strip_static_equilibrium(system, start);
    StripStaticPoint p{u, e.found, e.message, e.q};
    if (e.found) {
      const std::vector<double> y = system.steady_state(e.q);
      system.station_outputs(0.0, y, station);
      double alpha_max = 0.0;
      for (const StripStationOutputs& o : station) {
        p.stalled_stations += o.stalled ? 1 : 0;
        alpha_max = std::max(alpha_max, std::abs(o.alpha));
      }
      p.alpha_tip_deg = station.back().alpha * kDegPerRad;
      p.alpha_monitor_deg = station[static_cast<std::size_t>(monitor)].alpha * kDegPerRad;
      if (!(alpha_max < limit)) {
        p.found = false;
        p.message = fmt::format("beyond the alpha limit: |alpha| reaches {:.6g} deg (simulation.alpha_limit_deg = {:.6g})",
                                alpha_max * kDegPerRad, limit * kDegPerRad);
      } else {
        start = e.q;  // the next speed starts from this one
      }
    }
    points.push_back(std::move(p));
  }
  const double divergence = divergence_speed(structure, c.model.aero);
  // The onset may lie beyond the swept speeds; the scan stops at the divergence speed anyway.
  const StallOnset onset = strip_stall_onset_speed(structure, c.model.aero, root, 10.0 * speeds.to);

  out.write([&](std::ostream& os) {
    os << "speed_m_s,found,q1,q2,alpha_deg,twist_deg,stalled";
    for (int k = 3; k <= n; ++k) os << ",q" << k;
    os << ",alpha_tip_deg,stalled_stations\n";
    for (const StripStaticPoint& p : points) {
      std::vector<std::string> row{csv_number(p.speed_m_s), p.found ? "1" : "0"};
      auto cell = [&](double v) { row.push_back(p.found ? csv_number(v) : std::string()); };
      cell(p.q[0]);
      cell(n > 1 ? p.q[1] : 0.0);
      cell(p.alpha_monitor_deg);
      cell(p.alpha_monitor_deg - root * kDegPerRad);
      row.push_back(p.found ? (p.stalled_stations > 0 ? "1" : "0") : "");
      for (int k = 2; k < n; ++k) cell(p.q[k]);
      cell(p.alpha_tip_deg);
      row.push_back(p.found ? std::to_string(p.stalled_stations) : "");
      write_csv_row(os, row);
    }
  });
  if (json) {
    nlohmann::ordered_json array = nlohmann::ordered_json::array();
    for (const StripStaticPoint& p : points) {
      nlohmann::ordered_json j;
      j["speed_m_s"] = p.speed_m_s;
      j["found"] = p.found;
      j["q"] = p.found ? nlohmann::ordered_json(std::vector<double>(p.q.data(), p.q.data() + n)) : nlohmann::ordered_json();
      j["alpha_deg"] = p.found ? nlohmann::ordered_json(p.alpha_monitor_deg) : nlohmann::ordered_json();
      j["twist_deg"] = p.found ? nlohmann::ordered_json(p.alpha_monitor_deg - root * kDegPerRad) : nlohmann::ordered_json();
      j["alpha_tip_deg"] = p.found ? nlohmann::ordered_json(p.alpha_tip_deg) : nlohmann::ordered_json();
      j["stalled_stations"] = p.found ? nlohmann::ordered_json(p.stalled_stations) : nlohmann::ordered_json();
      j["message"] = p.found ? nlohmann::ordered_json() : nlohmann::ordered_json(p.message);
      array.push_back(std::move(j));
    }
    nlohmann::ordered_json j;
    j["divergence_speed_m_s"] = finite_or_null(divergence);
    j["stall_onset_speed_m_s"] = onset.found() ? nlohmann::ordered_json(onset.speed_m_s) : nlohmann::ordered_json();
    j["strip_modes"] = n;
    j["strip_stations"] = stations;
    j["points"] = std::move(array);
    print_json(j);
    return kExitOk;
  }
  std::string s = fmt::format("Strip theory      {} modes, {} stations; monitor station xi = {:.6g}\n", n, stations,
                              structure.xi[monitor]);
  s += fmt::format("Divergence        {}\nStall onset       {}\n", speed_text(std::isfinite(divergence), divergence),
                   speed_text(onset.found(), onset.speed_m_s));
  s += fmt::format("{:>10} {:>12} {:>12} {:>10} {:>10} {:>13}  {}\n", "speed_m_s", "q1", "q2", "alpha_deg", "twist_deg",
                   "alpha_tip_deg", "stalled stations");
  for (const StripStaticPoint& p : points) {
    if (!p.found) {
      s += fmt::format("{:>10.6g}  no equilibrium: {}\n", p.speed_m_s, p.message);
      continue;
    }
    s += fmt::format("{:>10.6g} {:>12.6g} {:>12.6g} {:>10.6g} {:>10.6g} {:>13.6g}  {} of {}\n", p.speed_m_s, p.q[0],
                     n > 1 ? p.q[1] : 0.0, p.alpha_monitor_deg, p.alpha_monitor_deg - root * kDegPerRad,
                     p.alpha_tip_deg, p.stalled_stations, stations);
  }
  command_output() << s;
  return kExitOk;
}

}  // namespace stallflutter
