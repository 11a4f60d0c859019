#pragma once
/// @file
/// Figures through gnuplot: the data and a generated script go to a temporary directory,
/// `gnuplot` (found on the PATH) renders the image to a temporary next to the target, which is
/// then renamed onto it, so that a failed plot leaves neither a partial image nor a temporary;
/// the temporary directory is always removed. PNG through the `pngcairo` terminal, SVG through
/// `svg`, chosen by the file's extension.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "identification/loop_physics.hpp"
#include "simulation/time_simulation.hpp"

namespace stallflutter {

enum class PlotFormat { kPng, kSvg };

/// Checks a plot file given to `flag` before the analysis runs: the extension is .png or .svg
/// (UsageError naming the flag otherwise), its directory exists (OutputError) and gnuplot is on
/// the PATH (UsageError "gnuplot not found: install Debian's gnuplot-nox to plot").
PlotFormat check_plot_target(std::string_view flag, const std::filesystem::path& path);

/// One root angle of a bifurcation diagram.
struct BifurcationSeries {
  std::string label;  ///< e.g. "8 deg"
  struct Dot {
    double speed_m_s, alpha_amplitude_deg;
  };
  std::vector<Dot> time_domain;  ///< settled limit cycles
  struct BranchPoint {
    double speed_m_s, alpha_amplitude_deg;
    std::optional<bool> stable;  ///< empty: not known
  };
  std::vector<BranchPoint> branch;  ///< in branch order
  std::optional<double> stall_onset_speed_m_s;
};

struct BifurcationPlot {
  std::string title;
  std::string branch_name;  ///< e.g. "HB-8"
  double speed_min_m_s = 0.0, speed_max_m_s = 0.0;  ///< the x range (padded if equal)
  std::vector<BifurcationSeries> series;
  std::optional<double> flutter_speed_m_s, divergence_speed_m_s;
};

/// Alpha amplitude against airspeed: per series the branch (stable solid, unstable dashed,
/// unknown dotted) and the time domain's cycles as dots; vertical lines at the linear flutter,
/// divergence and stall-onset speeds inside the x range (those outside are named in a note).
/// Throws OutputError if it cannot be rendered or written.
void plot_bifurcation(const std::filesystem::path& path, const BifurcationPlot& plot);

/// Two panels: alpha at the reference station and q1 against time, and the phase portrait q1
/// against its rate coloured by time. Throws OutputError.
void plot_time_history(const std::filesystem::path& path, const std::vector<HistoryRow>& history,
                       const std::string& title);

/// Loads against the angle of attack: the points of a curve in order, CM empty if there is none.
/// Loads against the quarter-chord angle of attack, cm about the quarter chord.
using LoadCurve = PolarCurve;

/// One hysteresis loop: one cycle of the motion in the order of its phase (it is closed for
/// the plot, the last point joined to the first).
struct HysteresisLoop {
  std::string label;  ///< e.g. "k = 0.1, alpha = 12 +- 6 deg"
  LoadCurve loads;
};

struct HysteresisPlot {
  std::string title;
  std::vector<HysteresisLoop> loops;
  std::optional<LoadCurve> static_polar;  ///< the reference the loops circle about
};

/// CL and CM against alpha side by side (CL alone if no loop has a moment): each loop a closed
/// solid curve with arrows in the direction it is run through, the static polar thin and
/// dashed. Throws OutputError.
void plot_hysteresis_loops(const std::filesystem::path& path, const HysteresisPlot& plot);

/// One loop fitted: the measured points and the fitted model's loop over the whole cycle.
struct FittedLoopSeries {
  std::string label;  ///< e.g. the loop file's name
  LoadCurve measured;  ///< in the file's order; cm empty: the moment was not fitted
  LoadCurve fitted;    ///< one cycle in the order of the phase (closed for the plot)
  double rms_cl = 0.0;
  std::optional<double> rms_cm;
};

struct FitPlot {
  std::string title;
  std::vector<FittedLoopSeries> loops;
  std::optional<LoadCurve> static_polar;
};

/// CL (and CM, if a loop's moment was fitted) against alpha: per loop the measured points and
/// the fitted loop as a solid line in one colour, with arrows in the direction of the fitted
/// loop, the static polar thin and dashed. Throws OutputError.
void plot_fitted_loops(const std::filesystem::path& path, const FitPlot& plot);

/// The figure of an uncertainty study (`study --plot`), from its samples file.
struct StudyPlot {
  std::string title;
  struct Output {
    std::string name;            ///< the output's column
    std::vector<double> values;  ///< its finite values
    long missing = 0;            ///< its empty cells
    /// Its most influential input: the largest |rank correlation|; empty if none is finite.
    std::string input;
    double rank_correlation = 0.0;
    std::vector<std::pair<double, double>> scatter;  ///< (that input, the output), both finite
  };
  std::vector<Output> outputs;
  /// The LCO amplitude's band against speed: per speed its quantiles over the samples with a
  /// cycle there (NaN without any).
  struct BandPoint {
    double speed_m_s = 0.0;
    long cycles = 0;
    double q5 = 0.0, q50 = 0.0, q95 = 0.0;
  };
  std::vector<BandPoint> band;  ///< fewer than two speeds: no band panel
};

/// On top, when the band has two speeds or more, the LCO amplitude's median (a line through
/// points labelled with their number of cycles) and its 5-95 % envelope (shaded) against
/// airspeed; below, two outputs a row, per output its histogram (ceil(sqrt(n)) bins, 1 to 30)
/// and its scatter against its most influential input, the rank correlation in the panel's
/// title. Throws OutputError.
void plot_study(const std::filesystem::path& path, const StudyPlot& plot);

}  // namespace stallflutter
