#include "plots.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>
#include <system_error>
#include <utility>

#include "command_support.hpp"
#include "output_files.hpp"

namespace stallflutter {

namespace fs = std::filesystem;

namespace {

constexpr const char* kNoGnuplot = "gnuplot not found: install Debian's gnuplot-nox to plot";

/// Colour-blind-safe colours (Okabe-Ito), one per series, cycled.
constexpr const char* kColours[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                    "#e69f00", "#56b4e9", "#000000", "#f0e442"};

std::optional<fs::path> find_gnuplot() {
  const char* path = std::getenv("PATH");
  const std::string dirs = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t colon = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, colon - start);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "gnuplot";
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
    start = colon + 1;
  }
  return std::nullopt;
}

std::string lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

PlotFormat format_of(const fs::path& path) {
  return lowercase(path.extension().string()) == ".svg" ? PlotFormat::kSvg : PlotFormat::kPng;
}

/// `s` as a single-quoted gnuplot string (no escapes are processed in it; '' is a quote).
std::string gp_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

/// `s` as one single-quoted word for /bin/sh.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string number(double v) { return fmt::format("{:.12g}", v + 0.0); }

/// A directory of its own under the system's temporary directory, removed with its contents.
class TemporaryDirectory {
 public:
  TemporaryDirectory() {
    std::string pattern = (fs::temp_directory_path() / "stallflutter-plot-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw OutputError(fmt::format("cannot create a temporary directory for the plot under '{}'",
                                    fs::temp_directory_path().string()));
    }
    path_ = pattern;
  }
  ~TemporaryDirectory() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

[[noreturn]] void cannot_plot(const fs::path& path, const std::string& reason) {
  throw OutputError(fmt::format("cannot write '{}': {}", path.string(), reason));
}

void write_data(const fs::path& path, const fs::path& target, const std::function<void(std::ostream&)>& contents) {
  std::ofstream out(path);
  contents(out);
  out.close();
  if (!out) cannot_plot(target, fmt::format("cannot write the plot data '{}'", path.string()));
}

/// Runs gnuplot on `body` (everything after the terminal and output settings) in `dir`,
/// rendering to a temporary that becomes `path` once gnuplot succeeded (produce_file_atomically).
void render(const fs::path& path, const TemporaryDirectory& dir, int width, int height, const std::string& body) {
  const std::optional<fs::path> gnuplot = find_gnuplot();
  if (!gnuplot) throw UsageError(kNoGnuplot);
  const std::string terminal =
      format_of(path) == PlotFormat::kSvg
          ? fmt::format("set terminal svg size {},{} font 'sans,12' noenhanced background rgb 'white'\n", width, height)
          : fmt::format("set terminal pngcairo size {},{} font 'sans,11' noenhanced\n", width, height);
  const fs::path script = dir.path() / "plot.gp";
  const fs::path log = dir.path() / "gnuplot.log";
  produce_file_atomically(path, [&](const fs::path& image) {
    write_data(script, path, [&](std::ostream& os) {
      os << terminal << "set output " << gp_quote(image.string()) << '\n' << body << "unset output\n";
    });
    const std::string command = shell_quote(gnuplot->string()) + " " + shell_quote(script.string()) + " >" +
                                shell_quote(log.string()) + " 2>&1";
    const int status = std::system(command.c_str());
    if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::ifstream in(log);
      std::string first_lines, line;
      for (int i = 0; i < 4 && std::getline(in, line); ++i) {
        if (line.empty()) continue;
        first_lines += (first_lines.empty() ? "" : " | ") + line;
      }
      cannot_plot(path, fmt::format("gnuplot failed (exit status {}){}{}",
                                    status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                                    first_lines.empty() ? "" : ": ", first_lines));
    }
    std::error_code ec;
    if (!fs::is_regular_file(image, ec) || fs::file_size(image, ec) == 0) cannot_plot(path, "gnuplot wrote no image");
  });
}

/// The branch split into runs of equal stability (1 stable, 0 unstable, -1 unknown), each run
/// ending on the first point of the next so that the curve has no gaps.
std::vector<std::pair<int, std::vector<BifurcationSeries::BranchPoint>>> stability_runs(
    const std::vector<BifurcationSeries::BranchPoint>& branch) {
  auto kind = [](const BifurcationSeries::BranchPoint& p) { return p.stable ? (*p.stable ? 1 : 0) : -1; };
  std::vector<std::pair<int, std::vector<BifurcationSeries::BranchPoint>>> runs;
  for (const BifurcationSeries::BranchPoint& p : branch) {
    if (!std::isfinite(p.speed_m_s) || !std::isfinite(p.alpha_amplitude_deg)) continue;
    if (runs.empty() || runs.back().first != kind(p)) {
      if (!runs.empty()) runs.back().second.push_back(p);
      runs.push_back({kind(p), {}});
    }
    runs.back().second.push_back(p);
  }
  return runs;
}

std::string speed_note(const char* name, double u) { return fmt::format("{} {:.4g} m/s", name, u); }

constexpr int kLift = 0, kMoment = 1;

const std::vector<double>& load_of(const LoadCurve& c, int load) { return load == kLift ? c.cl : c.cm; }

/// One entry of a key drawn apart from the curves: the style of its sample and its text.
struct KeyEntry {
  std::string style;  ///< e.g. "with lines lw 2 lc rgb '#0072b2'"
  std::string title;
};

/// The two load panels, CL against alpha and CM against alpha: their plot clauses (untitled)
/// and arrows, and the key they share.
struct LoadPanels {
  std::array<std::vector<std::string>, 2> curves;
  std::array<std::string, 2> arrows;  ///< "set arrow" lines
  std::vector<KeyEntry> key;
  int key_group = 1;  ///< consecutive key entries kept in one column
};

/// Writes alpha and one load of `c`, the first point again at the end if `closed`.
void write_load_curve(const fs::path& file, const fs::path& target, const LoadCurve& c, int load, bool closed) {
  const std::vector<double>& v = load_of(c, load);
  write_data(file, target, [&](std::ostream& os) {
    for (std::size_t i = 0; i < v.size(); ++i) os << number(c.alpha_deg[i]) << ' ' << number(v[i]) << '\n';
    if (closed && !v.empty()) os << number(c.alpha_deg.front()) << ' ' << number(v.front()) << '\n';
  });
}

/// Arrow heads on a closed loop in the direction it is run through, where it crosses the middle
/// of its alpha range on the upstroke and on the downstroke.
std::string direction_arrows(const LoadCurve& c, int load, const std::string& colour) {
  const std::vector<double>& v = load_of(c, load);
  const std::size_t n = std::min(c.alpha_deg.size(), v.size());
  if (n < 4) return {};
  const auto [lo, hi] = std::minmax_element(c.alpha_deg.begin(), c.alpha_deg.begin() + static_cast<std::ptrdiff_t>(n));
  const double middle = 0.5 * (*lo + *hi);
  std::string arrows;
  bool up = false, down = false;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + 1) % n;
    const double a = c.alpha_deg[i], b = c.alpha_deg[j];
    const bool rising = a <= middle && b > middle, falling = a >= middle && b < middle;
    if ((rising && up) || (falling && down) || !(rising || falling)) continue;
    (rising ? up : down) = true;
    if (!std::isfinite(v[i]) || !std::isfinite(v[j])) continue;
    arrows += fmt::format(
        "set arrow from {}, {} to {}, {} head filled size screen 0.016, 22 fixed lw 1.5 lc rgb '{}' front\n",
        number(a), number(v[i]), number(b), number(v[j]), colour);
  }
  return arrows;
}

/// The static polar in both panels, a thin dashed grey line drawn behind the curves already
/// added, its key entry after theirs.
void add_static_polar(LoadPanels& panels, const TemporaryDirectory& dir, const fs::path& path, const LoadCurve& polar,
                      bool moment) {
  constexpr const char* kStyle = "lw 1.2 dt 2 lc rgb '#555555'";
  for (const int load : {kLift, kMoment}) {
    if (load == kMoment && (!moment || polar.cm.empty())) continue;
    const fs::path file = dir.path() / fmt::format("static_polar_{}.dat", load);
    write_load_curve(file, path, polar, load, false);
    std::vector<std::string>& curves = panels.curves[load];
    curves.insert(curves.begin(), fmt::format("{} using 1:2 with lines {} notitle", gp_quote(file.string()), kStyle));
  }
  panels.key.push_back({fmt::format("with lines {}", kStyle), "static polar"});
}

std::string plot_command(const std::vector<std::string>& curves) {
  if (curves.empty()) return "plot [0:1] [0:1] NaN notitle\n";  // an empty frame
  std::string p = "plot ";
  for (std::size_t i = 0; i < curves.size(); ++i) p += (i == 0 ? "" : ", \\\n     ") + curves[i];
  return p + "\n";
}

/// CL and CM against alpha side by side (CL alone without a moment) with their key in a strip
/// below, rendered to `path`.
void render_load_panels(const fs::path& path, const TemporaryDirectory& dir, const std::string& title,
                        const LoadPanels& panels, bool moment) {
  // The key: groups side by side, as many columns as the longest text allows (gnuplot makes
  // them equally wide; about 9 px a character and 90 px for the sample), rows of about 22 px.
  const int width = moment ? 1300 : 1000;
  std::size_t longest = 0;
  for (const KeyEntry& e : panels.key) longest = std::max(longest, e.title.size());
  // Blank entries complete the last group and the last column, so that gnuplot, filling column
  // by column, never splits a group.
  const auto group = static_cast<std::size_t>(std::max(panels.key_group, 1));
  std::vector<KeyEntry> key = panels.key;
  const KeyEntry blank{"with lines lc rgb '#ffffff'", " "};
  while (key.size() % group != 0) key.push_back(blank);
  const std::size_t groups = std::max<std::size_t>(key.size() / group, 1);
  const double column_px = 9.0 * static_cast<double>(longest) + 90.0;
  const auto across = std::min<std::size_t>(std::clamp(static_cast<int>(0.96 * width / column_px), 1, 3), groups);
  const std::size_t rows = group * ((groups + across - 1) / across);
  while (key.size() < rows * across) key.push_back(blank);
  const int height = (moment ? 600 : 660) + 22 * static_cast<int>(rows);
  const double strip = (22.0 * static_cast<double>(rows) + 16.0) / height;  // the key
  const double bottom = strip + 62.0 / height;  // the x tics and label above it
  const double top = 1.0 - 48.0 / height;       // the title
  auto margins = [&](double left, double right) {
    return fmt::format("set lmargin at screen {:.4f}\nset rmargin at screen {:.4f}\nset bmargin at screen {:.4f}\n"
                       "set tmargin at screen {:.4f}\n",
                       left, right, bottom, top);
  };
  std::string s;
  s += "set encoding utf8\nset grid back lt 1 lw 1 lc rgb '#e2e2e2'\n";
  s += "set autoscale fix\nset offsets graph 0.03, graph 0.03, graph 0.06, graph 0.06\nset mxtics\nset mytics\n";
  s += fmt::format("set multiplot title {} font ',13'\n", gp_quote(title));
  s += "unset key\nset xlabel 'angle of attack alpha at the quarter chord (deg)'\n";
  s += "set ylabel 'lift coefficient CL (-)'\n" + (moment ? margins(0.065, 0.49) : margins(0.085, 0.975));
  s += panels.arrows[kLift] + plot_command(panels.curves[kLift]);
  if (moment) {
    s += "unset arrow\nset ylabel 'moment coefficient CM about the quarter chord (-)'\n" + margins(0.575, 0.985);
    s += panels.arrows[kMoment] + plot_command(panels.curves[kMoment]);
  }
  // The key alone in a frameless plot across the whole width.
  s += "unset arrow\nunset grid\nunset border\nunset tics\nunset xlabel\nunset ylabel\nunset offsets\n";
  s += fmt::format("set lmargin at screen 0.02\nset rmargin at screen 0.98\nset bmargin at screen 0.005\n"
                   "set tmargin at screen {:.4f}\n",
                   strip);
  s += fmt::format("set key center center vertical maxrows {} maxcols {} reverse Left width 2 spacing 1.2 samplen 3 "
                   "box lc rgb '#b0b0b0'\n",
                   rows, across);
  std::vector<std::string> entries = {"NaN notitle"};
  for (const KeyEntry& e : key) entries.push_back(fmt::format("keyentry {} title {}", e.style, gp_quote(e.title)));
  s += "set xrange [0:1]\nset yrange [0:1]\n" + plot_command(entries);
  s += "unset multiplot\n";
  render(path, dir, width, height, s);
}

}  // namespace

PlotFormat check_plot_target(std::string_view flag, const fs::path& path) {
  const std::string extension = lowercase(path.extension().string());
  if (extension != ".png" && extension != ".svg") {
    throw UsageError(fmt::format("{} {}: unsupported image type '{}' (expected FILE.png or FILE.svg)", flag,
                                 path.string(), path.extension().string()));
  }
  check_output_directory(path);
  if (!find_gnuplot()) throw UsageError(kNoGnuplot);
  return format_of(path);
}

void plot_bifurcation(const fs::path& path, const BifurcationPlot& plot) {
  const TemporaryDirectory dir;
  double low = plot.speed_min_m_s, high = plot.speed_max_m_s;
  if (!(high > low)) {
    low -= 0.5;
    high += 0.5;
  } else {
    const double pad = 0.02 * (high - low);
    low -= pad;
    high += pad;
  }
  auto inside = [&](double u) { return std::isfinite(u) && u >= low && u <= high; };

  std::string s;
  s += "set encoding utf8\n";
  s += fmt::format("set title {}\n", gp_quote(plot.title));
  s += "set xlabel 'airspeed U (m/s)'\n";
  s += "set ylabel 'alpha amplitude at the reference station, first harmonic (deg)'\n";
  s += "set grid lc rgb '#d0d0d0'\n";
  s += fmt::format("set xrange [{}:{}]\n", number(low), number(high));
  s += "set bmargin 5\n";

  std::vector<std::string> curves;
  bool any_data = false;
  std::vector<std::string> beyond;  // marked speeds off the axis
  // A dash-dotted vertical line (flutter and the stall onsets; divergence dash-dot-dotted), named
  // in the key: labels on the plot would cross the curves.
  std::vector<std::string> markers;
  auto vertical = [&](double u, const std::string& text, const std::string& colour, int dash = 4) {
    s += fmt::format("set arrow from {0}, graph 0 to {0}, graph 1 nohead dt {2} lw 1.5 lc rgb '{1}' back\n",
                     number(u), colour, dash);
    markers.push_back(
        fmt::format("keyentry with lines dt {} lw 1.5 lc rgb '{}' title {}", dash, colour, gp_quote(text)));
  };
  if (plot.flutter_speed_m_s) {
    if (inside(*plot.flutter_speed_m_s)) {
      vertical(*plot.flutter_speed_m_s, speed_note("linear flutter", *plot.flutter_speed_m_s), "#444444");
    } else {
      beyond.push_back(speed_note("linear flutter", *plot.flutter_speed_m_s));
    }
  }
  if (plot.divergence_speed_m_s) {
    if (inside(*plot.divergence_speed_m_s)) {
      vertical(*plot.divergence_speed_m_s, speed_note("divergence", *plot.divergence_speed_m_s), "#444444", 5);
    } else {
      beyond.push_back(speed_note("divergence", *plot.divergence_speed_m_s));
    }
  }

  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const BifurcationSeries& series = plot.series[k];
    const std::string colour = kColours[k % std::size(kColours)];
    if (series.stall_onset_speed_m_s) {
      const std::string text = fmt::format("stall onset, {}: {:.4g} m/s", series.label, *series.stall_onset_speed_m_s);
      if (inside(*series.stall_onset_speed_m_s)) {
        vertical(*series.stall_onset_speed_m_s, text, colour);
      } else {
        beyond.push_back(text);
      }
    }
    // The branch: one file per stability kind, runs separated by blank lines (a break in the line).
    const auto runs = stability_runs(series.branch);
    struct Style {
      int kind;
      const char* style;
      const char* name;
    };
    for (const Style& st : {Style{1, "lw 2.5", "stable"}, Style{0, "lw 2.5 dt 2", "unstable"},
                            Style{-1, "lw 2 dt 3", "stability unknown"}}) {
      std::string rows;
      for (const auto& [kind, points] : runs) {
        if (kind != st.kind) continue;
        for (const BifurcationSeries::BranchPoint& p : points) {
          rows += number(p.speed_m_s) + " " + number(p.alpha_amplitude_deg) + "\n";
        }
        rows += "\n";
      }
      if (rows.empty()) continue;
      any_data = true;
      const fs::path file = dir.path() / fmt::format("branch_{}_{}.dat", k, st.kind + 1);
      write_data(file, path, [&](std::ostream& os) { os << rows; });
      const std::string title = gp_quote(fmt::format("{}: {} branch, {}", series.label, plot.branch_name, st.name));
      if (st.kind != -1) {
        curves.push_back(fmt::format("{} using 1:2 with lines {} lc rgb '{}' title {}", gp_quote(file.string()),
                                     st.style, colour, title));
        continue;
      }
      // Points of unknown stability are few (shooting missed the orbit): open circles on them.
      const fs::path marks = dir.path() / fmt::format("branch_{}_unknown_points.dat", k);
      write_data(marks, path, [&](std::ostream& os) {
        for (const BifurcationSeries::BranchPoint& p : series.branch) {
          if (!p.stable) os << number(p.speed_m_s) << ' ' << number(p.alpha_amplitude_deg) << '\n';
        }
      });
      curves.push_back(fmt::format("{} using 1:2 with lines {} lc rgb '{}' notitle", gp_quote(file.string()),
                                   st.style, colour));
      curves.push_back(fmt::format("{} using 1:2 with points pt 6 ps 1.2 lc rgb '{}' notitle",
                                   gp_quote(marks.string()), colour));
      curves.push_back(fmt::format("keyentry with linespoints {} pt 6 ps 1.2 lc rgb '{}' title {}", st.style,
                                   colour, title));
    }
    if (series.time_domain.empty() && series.branch.empty()) {
      curves.push_back(fmt::format("keyentry with points pt 1 ps 0 lc rgb '{}' title {}", colour,
                                   gp_quote(series.label + ": no limit cycle in the range")));
    }
    if (!series.time_domain.empty()) {
      any_data = true;
      const fs::path file = dir.path() / fmt::format("time_domain_{}.dat", k);
      write_data(file, path, [&](std::ostream& os) {
        for (const BifurcationSeries::Dot& d : series.time_domain) {
          os << number(d.speed_m_s) << ' ' << number(d.alpha_amplitude_deg) << '\n';
        }
      });
      curves.push_back(fmt::format("{} using 1:2 with points pt 7 ps 1.3 lc rgb '{}' title {}", gp_quote(file.string()),
                                   colour, gp_quote(fmt::format("{}: time domain, settled cycles", series.label))));
    }
  }
  curves.insert(curves.end(), markers.begin(), markers.end());
  if (any_data) {
    s += "set yrange [0:*]\nset offsets 0, 0, graph 0.3, 0\n";
  } else {
    s += "set yrange [0:1]\n";
    s += "set label 'no limit cycle in the speed range' at graph 0.5, graph 0.5 center font ',14'\n";
    curves.insert(curves.begin(), "NaN notitle");
  }
  if (!beyond.empty()) {
    std::string note = "not on the axis: ";
    for (std::size_t i = 0; i < beyond.size(); ++i) note += (i == 0 ? "" : "; ") + beyond[i];
    s += fmt::format("set label {} at screen 0.99, screen 0.02 right font ',9' textcolor rgb '#444444'\n",
                     gp_quote(note));
  }
  const auto entries = std::count_if(curves.begin(), curves.end(), [](const std::string& c) {
    return c.find(" notitle") == std::string::npos;
  });
  const bool key_outside = entries > 9;  // more would cover the curves
  s += key_outside ? "set key outside right top\n" : "set key top left opaque box lc rgb '#b0b0b0'\n";
  s += "plot ";
  for (std::size_t i = 0; i < curves.size(); ++i) s += (i == 0 ? "" : ", \\\n     ") + curves[i];
  s += "\n";
  render(path, dir, key_outside ? 1250 : 1000, 650, s);
}

void plot_time_history(const fs::path& path, const std::vector<HistoryRow>& history, const std::string& title) {
  const TemporaryDirectory dir;
  const fs::path data = dir.path() / "history.csv";
  write_data(data, path, [&](std::ostream& os) { write_history_csv(os, history); });
  const std::string f = gp_quote(data.string());
  std::string s;
  s += "set datafile separator ','\n";
  s += fmt::format("set multiplot layout 2, 1 title {} font ',13'\n", gp_quote(title));
  s += "set grid lc rgb '#d0d0d0'\n";
  // Time history: alpha on the left axis, q1 on the right.
  s += "set xlabel 't (s)'\nset autoscale xfix\n";
  s += "set ylabel 'alpha at the reference station (deg)' textcolor rgb '#0072b2'\n";
  s += "set y2label 'q1, bending (modal)' textcolor rgb '#d55e00'\n";
  s += "set ytics nomirror textcolor rgb '#0072b2'\nset y2tics textcolor rgb '#d55e00'\n";
  s += "set key outside top right horizontal\n";
  s += fmt::format("plot {0} skip 1 using 1:9 with lines lw 1 lc rgb '#0072b2' title 'alpha (left axis)', \\\n"
                   "     {0} skip 1 using 1:3 axes x1y2 with lines lw 1 lc rgb '#d55e00' title 'q1 (right axis)'\n",
                   f);
  // Phase portrait: q1 against its rate, coloured by time (the transient fades into the cycle).
  s += "unset y2tics\nunset y2label\nunset key\nset ytics mirror textcolor rgb 'black'\n";
  s += "set xlabel 'q1, bending (modal)'\nset autoscale x\n";
  s += "set ylabel 'dq1/dt (1/s)' textcolor rgb 'black'\n";
  s += "set cblabel 't (s)'\nset palette rgb 33,13,10\n";
  s += fmt::format("plot {0} skip 1 using 3:5:1 with lines lw 1 lc palette notitle\n", f);
  s += "unset multiplot\n";
  render(path, dir, 1000, 900, s);
}

void plot_hysteresis_loops(const fs::path& path, const HysteresisPlot& plot) {
  const TemporaryDirectory dir;
  const bool moment = std::any_of(plot.loops.begin(), plot.loops.end(),
                                  [](const HysteresisLoop& l) { return !l.loads.cm.empty(); });
  LoadPanels panels;
  for (std::size_t k = 0; k < plot.loops.size(); ++k) {
    const HysteresisLoop& loop = plot.loops[k];
    const std::string style = fmt::format("lw 2.5 lc rgb '{}'", kColours[k % std::size(kColours)]);
    for (const int load : {kLift, kMoment}) {
      if (load == kMoment && loop.loads.cm.empty()) continue;
      const fs::path file = dir.path() / fmt::format("loop_{}_{}.dat", k, load);
      write_load_curve(file, path, loop.loads, load, true);
      panels.curves[load].push_back(fmt::format("{} using 1:2 with lines {} notitle", gp_quote(file.string()), style));
      panels.arrows[load] += direction_arrows(loop.loads, load, kColours[k % std::size(kColours)]);
    }
    panels.key.push_back({"with lines " + style, loop.label});
  }
  if (plot.static_polar) add_static_polar(panels, dir, path, *plot.static_polar, moment);
  render_load_panels(path, dir, plot.title, panels, moment);
}

void plot_fitted_loops(const fs::path& path, const FitPlot& plot) {
  const TemporaryDirectory dir;
  auto has_moment = [](const FittedLoopSeries& l) { return !l.measured.cm.empty() && !l.fitted.cm.empty(); };
  const bool moment = std::any_of(plot.loops.begin(), plot.loops.end(), has_moment);
  LoadPanels panels;
  panels.key_group = 2;  // measured above fitted
  for (std::size_t k = 0; k < plot.loops.size(); ++k) {
    const FittedLoopSeries& loop = plot.loops[k];
    const std::string colour = kColours[k % std::size(kColours)];
    const std::string points = fmt::format("with points pt 6 ps 1.3 lw 1.5 lc rgb '{}'", colour);
    // Dense loops (a computed one, 256 points) would be a band of circles: about 90 of them drawn.
    const std::size_t n = loop.measured.cl.size(), every = std::max<std::size_t>(1, (n + 89) / 90);
    const std::string line = fmt::format("with lines lw 2.5 lc rgb '{}'", colour);
    for (const int load : {kLift, kMoment}) {
      if (load == kMoment && !has_moment(loop)) continue;
      const fs::path measured = dir.path() / fmt::format("measured_{}_{}.dat", k, load);
      const fs::path fitted = dir.path() / fmt::format("fitted_{}_{}.dat", k, load);
      write_load_curve(measured, path, loop.measured, load, false);
      write_load_curve(fitted, path, loop.fitted, load, true);
      panels.curves[load].push_back(fmt::format("{} using 1:2 {} notitle", gp_quote(fitted.string()), line));
      panels.curves[load].push_back(
          fmt::format("{} every {} using 1:2 {} notitle", gp_quote(measured.string()), every, points));
      panels.arrows[load] += direction_arrows(loop.fitted, load, colour);
    }
    std::string rms = fmt::format("RMS CL {:.3g}", loop.rms_cl);
    if (loop.rms_cm && has_moment(loop)) rms += fmt::format(", CM {:.3g}", *loop.rms_cm);
    const std::string shown = every > 1 ? fmt::format(" (1 in {} of {} points)", every, n) : "";
    panels.key.push_back({points, loop.label + ": measured" + shown});
    panels.key.push_back({line, fmt::format("{}: fitted ({})", loop.label, rms)});
  }
  if (plot.static_polar) add_static_polar(panels, dir, path, *plot.static_polar, moment);
  render_load_panels(path, dir, plot.title, panels, moment);
}

namespace {

/// A panel of the study's figure at (x, y) of size (w, h), in screen fractions.
std::string panel_at(double x, double y, double w, double h) {
  return fmt::format("set origin {:.4f}, {:.4f}\nset size {:.4f}, {:.4f}\n", x, y, w, h);
}

/// The settings one study panel may leave behind, cleared before the next.
constexpr const char* kClearPanel =
    "unset label\nunset title\nset boxwidth\nset style fill empty\nset autoscale xy\n"
    "set offsets 0, 0, 0, 0\nset xrange [*:*]\nset yrange [*:*]\nunset xlabel\nunset ylabel\n";

/// An empty frame saying why a panel has nothing to show.
std::string empty_panel(const std::string& why) {
  return fmt::format("set label {} at graph 0.5, graph 0.5 center\nplot [0:1] [0:1] NaN notitle\n", gp_quote(why));
}

/// The histogram of `values` (finite, at least one): ceil(sqrt(n)) bins, 1 to 30, over their range.
std::string histogram_panel(const TemporaryDirectory& dir, const fs::path& path, std::size_t k,
                            const StudyPlot::Output& o) {
  const auto [lo_it, hi_it] = std::minmax_element(o.values.begin(), o.values.end());
  const double lo = *lo_it, hi = *hi_it;
  const int bins = hi > lo ? std::clamp(static_cast<int>(std::ceil(std::sqrt(static_cast<double>(o.values.size())))), 1, 30) : 1;
  // A constant output: one bin 1 % of its magnitude wide (1e-9 if it is zero).
  const double width = hi > lo ? (hi - lo) / bins : std::max(0.01 * std::abs(lo), 1e-9);
  std::vector<long> counts(static_cast<std::size_t>(bins), 0);
  for (double v : o.values) {
    const int b = hi > lo ? std::min(static_cast<int>((v - lo) / width), bins - 1) : 0;
    ++counts[static_cast<std::size_t>(b)];
  }
  const fs::path file = dir.path() / fmt::format("histogram_{}.dat", k);
  write_data(file, path, [&](std::ostream& os) {
    for (int b = 0; b < bins; ++b) {
      os << number(hi > lo ? lo + (b + 0.5) * width : lo) << ' ' << counts[static_cast<std::size_t>(b)] << '\n';
    }
  });
  std::string s = fmt::format("set title {} font ',10'\n", gp_quote(fmt::format("{}: {} values{}", o.name, o.values.size(),
                                                                      o.missing > 0 ? fmt::format(", {} empty", o.missing)
                                                                                    : std::string())));
  s += fmt::format("set xlabel {}\nset ylabel 'samples'\nset boxwidth {} absolute\nset style fill solid 0.6 border "
                   "lc rgb '#333333'\nset yrange [0:*]\nset offsets graph 0.05, graph 0.05, graph 0.1, 0\n",
                   gp_quote(o.name), number(width * 0.95));
  s += fmt::format("plot {} using 1:2 with boxes lc rgb '{}' notitle\n", gp_quote(file.string()), kColours[0]);
  return s;
}

/// The output against its most influential input.
std::string scatter_panel(const TemporaryDirectory& dir, const fs::path& path, std::size_t k,
                          const StudyPlot::Output& o) {
  const fs::path file = dir.path() / fmt::format("scatter_{}.dat", k);
  write_data(file, path, [&](std::ostream& os) {
    for (const auto& [x, y] : o.scatter) os << number(x) << ' ' << number(y) << '\n';
  });
  // The input is the x label: a title naming both would overrun the panel.
  std::string s = fmt::format("set title {} font ',10'\nset xlabel {}\nset ylabel {}\nset offsets graph 0.03, graph "
                              "0.03, graph 0.05, graph 0.05\n",
                              gp_quote(fmt::format("its most influential input: rank correlation {:.3f}",
                                                   o.rank_correlation)),
                              gp_quote(o.input), gp_quote(o.name));
  s += fmt::format("plot {} using 1:2 with points pt 7 ps 0.7 lc rgb '{}' notitle\n", gp_quote(file.string()), kColours[1]);
  return s;
}

/// The LCO amplitude's median and 5-95 % envelope against speed, each point labelled with its
/// number of cycles; speeds without a cycle break the curves.
std::string band_panel(const TemporaryDirectory& dir, const fs::path& path, const std::vector<StudyPlot::BandPoint>& band) {
  std::vector<StudyPlot::BandPoint> sorted = band;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.speed_m_s < b.speed_m_s; });
  const fs::path file = dir.path() / "band.dat";
  bool any = false;
  write_data(file, path, [&](std::ostream& os) {
    for (const StudyPlot::BandPoint& p : sorted) {
      if (p.cycles == 0 || !std::isfinite(p.q50)) {
        os << '\n';  // a break in the curves
        continue;
      }
      any = true;
      os << number(p.speed_m_s) << ' ' << p.cycles << ' ' << number(p.q5) << ' ' << number(p.q50) << ' '
         << number(p.q95) << '\n';
    }
  });
  std::string s = "set title 'LCO alpha amplitude (first harmonic) against airspeed over the samples with a cycle'\n";
  s += "set xlabel 'airspeed U (m/s)'\nset ylabel 'alpha amplitude (deg)'\n";
  // 4 % of the speeds' span beyond each end: room for the labels of the first and last points
  // (offsets do not widen a fixed range).
  const double pad = 0.04 * std::max(sorted.back().speed_m_s - sorted.front().speed_m_s, 1.0);
  s += fmt::format("set xrange [{}:{}]\nset offsets 0, 0, graph 0.15, 0\n", number(sorted.front().speed_m_s - pad),
                   number(sorted.back().speed_m_s + pad));
  if (!any) return s + empty_panel("no limit cycle at any speed");
  const std::string f = gp_quote(file.string());
  s += "set key top left opaque box lc rgb '#b0b0b0'\n";
  s += fmt::format("plot {0} using 1:3:5 with filledcurves fc rgb '{1}' fs transparent solid 0.25 noborder "
                   "title '5-95 % envelope', \\\n"
                   "     {0} using 1:3 with lines lw 1 lc rgb '{1}' notitle, \\\n"
                   "     {0} using 1:5 with lines lw 1 lc rgb '{1}' notitle, \\\n"
                   "     {0} using 1:4 with linespoints lw 2.5 pt 7 ps 1.2 lc rgb '{1}' title 'median', \\\n"
                   "     {0} using 1:5:(sprintf('%d cycles', $2)) with labels offset 0, 1 font ',9' notitle\n",
                   f, kColours[0]);
  s += "unset key\n";
  return s;
}

}  // namespace

void plot_study(const fs::path& path, const StudyPlot& plot) {
  const TemporaryDirectory dir;
  constexpr int kWidth = 1800, kTitlePx = 50, kBandPx = 460, kRowPx = 330;
  const bool band = plot.band.size() >= 2;
  const std::size_t rows = (plot.outputs.size() + 1) / 2;
  const int height = kTitlePx + (band ? kBandPx : 0) + static_cast<int>(std::max<std::size_t>(rows, 1)) * kRowPx;
  const double h = static_cast<double>(height);
  std::string s = "set encoding utf8\nset grid lc rgb '#d0d0d0'\nset mxtics\nset mytics\nunset key\n";
  s += fmt::format("set multiplot title {} font ',14'\n", gp_quote(plot.title));
  double top = 1.0 - kTitlePx / h;
  if (band) {
    s += kClearPanel + panel_at(0.0, top - kBandPx / h, 1.0, kBandPx / h) + band_panel(dir, path, plot.band);
    top -= kBandPx / h;
  }
  if (plot.outputs.empty()) s += kClearPanel + panel_at(0.0, top - kRowPx / h, 1.0, kRowPx / h) + empty_panel("no output");
  for (std::size_t k = 0; k < plot.outputs.size(); ++k) {
    const StudyPlot::Output& o = plot.outputs[k];
    const double y = top - static_cast<double>(k / 2 + 1) * kRowPx / h, x = (k % 2) * 0.5;
    s += kClearPanel + panel_at(x, y, 0.25, kRowPx / h);
    s += o.values.empty() ? empty_panel(o.name + ": no value") : histogram_panel(dir, path, k, o);
    s += kClearPanel + panel_at(x + 0.25, y, 0.25, kRowPx / h);
    s += o.input.empty() || o.scatter.empty() ? empty_panel(o.name + ": no rank correlation")
                                              : scatter_panel(dir, path, k, o);
  }
  s += "unset multiplot\n";
  render(path, dir, kWidth, height, s);
}

}  // namespace stallflutter
