// `stallflutter study STUDY.toml`: an uncertainty study (issue 14; docs/studies.md). The
// samples are written to FILE.part as they complete, one flushed row each, in sample order;
// the finished file is renamed to FILE. --resume goes on from FILE.part (a killed study loses
// only the samples in flight). The summary and the --plot figure are computed from the file.
#include "study_command.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "command_context.hpp"
#include "csv_text.hpp"
#include "json_output.hpp"
#include "output_files.hpp"
#include "plots.hpp"
#include "study_file.hpp"
#include "study_mpi.hpp"
#include "studies/sample_statistics.hpp"

namespace stallflutter {
namespace {

namespace fs = std::filesystem;

struct StudyArguments {
  std::string path;
  std::string out;
  int threads = 0;
  std::string plot;
  bool resume = false;
  bool json = false;
};

std::string quoted(const std::string& text) {
  std::string q = "\"";
  for (char c : text) q += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return q + "\"";
}

std::string cell(double v) { return std::isfinite(v) ? fmt::format("{:.12g}", v) : std::string(); }

std::string header_line(const StudyDefinition& s) {
  std::string h = "sample,status";
  for (const StudyInputKey& i : s.inputs) h += "," + i.key;
  for (const std::string& o : study_output_names(s.analyses)) h += "," + o;
  for (double u : s.analyses.lco_speeds_m_s) h += fmt::format(",outcome_at_{:g}", u);
  return h + ",message";
}

std::string row_line(const StudySample& s) {
  std::string r = fmt::format("{},{}", s.index, s.ok ? "ok" : s.rejected() ? "rejected" : "refused");
  for (double x : s.inputs) r += "," + cell(x);
  for (double y : s.outputs) r += "," + cell(y);
  for (const std::string& o : s.outcomes) r += "," + o;
  return r + "," + (s.message.empty() ? std::string() : quoted(s.message)) + "\n";
}

// The rows of a samples file: its hash line, its header, and the sample rows (a last line
// without its newline, cut by a kill, is dropped and the file truncated before it).
struct SamplesFile {
  std::string hash_line, header;
  std::vector<std::string> rows;
};

SamplesFile read_samples(const fs::path& path, bool truncate_partial) {
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  if (truncate_partial && complete < text.size()) {
    in.close();
    fs::resize_file(path, complete);
  }
  text.resize(complete);
  SamplesFile f;
  std::size_t start = 0;
  for (int line = 0; start < text.size(); ++line) {
    const std::size_t end = text.find('\n', start);
    const std::string l = text.substr(start, end - start);
    if (line == 0) f.hash_line = l;
    else if (line == 1) f.header = l;
    else f.rows.push_back(l);
    start = end + 1;
  }
  return f;
}

// Splits a row into cells, a quoted last cell (the message) kept whole.
std::vector<std::string> cells_of(const std::string& row) {
  std::vector<std::string> c;
  std::size_t start = 0;
  while (start <= row.size()) {
    if (start < row.size() && row[start] == '"') {
      c.push_back(row.substr(start));
      break;
    }
    const std::size_t comma = row.find(',', start);
    c.push_back(row.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return c;
}

// Per from_fit group: its draws and how many it rejected (the rows with status "rejected"
// whose message names the group; evaluate_study_sample attributes a rejection to one group).
nlohmann::ordered_json from_fit_json(const StudyDefinition& study, const SamplesFile& file) {
  nlohmann::ordered_json groups = nlohmann::ordered_json::array();
  for (const StudyFitGroup& g : study.fit_groups) {
    long rejected = 0;
    const std::string quoted_prefix = quoted(g.where + ":");  // the message's cell starts so, less its closing quote
    for (const std::string& row : file.rows) {
      const std::vector<std::string> c = cells_of(row);
      const std::string_view prefix(quoted_prefix.data(), quoted_prefix.size() - 1);
      if (c.size() > 1 && c[1] == "rejected" && std::string_view(c.back()).starts_with(prefix)) ++rejected;
    }
    groups.push_back({{"input", g.where}, {"file", g.path}, {"parameters", g.keys},
                      {"draws", file.rows.size()}, {"rejected", rejected}});
  }
  return groups;
}

std::string from_fit_text(const nlohmann::ordered_json& j) {
  std::string s;
  for (const auto& g : j["from_fit"]) {
    s += fmt::format("From fit          {}: {} of {} draws rejected (inadmissible)\n", g["input"].get<std::string>(),
                     g["rejected"].get<long>(), g["draws"].get<long>());
  }
  return s;
}

// The columns of a samples file: per input its values (NaN for a refused sample), per output
// its values (NaN for an empty cell). A rejected draw (status "rejected") is not a draw of the
// admissible distribution: counted, not in the columns.
struct StudyColumns {
  std::vector<std::vector<double>> x, y;
  long refused = 0, rejected = 0;
};

StudyColumns columns_of(const StudyDefinition& study, const SamplesFile& file) {
  const std::size_t outputs = study_output_names(study.analyses).size();
  const std::size_t first_input = 2, first_output = first_input + study.inputs.size();
  StudyColumns t;
  t.x.resize(study.inputs.size());
  t.y.resize(outputs);
  for (const std::string& row : file.rows) {
    const std::vector<std::string> c = cells_of(row);
    if (c.size() < first_output + outputs) continue;
    if (c[1] == "rejected") {
      ++t.rejected;
      continue;
    }
    if (c[1] != "ok") ++t.refused;
    auto value = [](const std::string& s) { return parse_double(s).value_or(NAN); };
    for (std::size_t j = 0; j < t.x.size(); ++j) t.x[j].push_back(c[1] == "ok" ? value(c[first_input + j]) : NAN);
    for (std::size_t k = 0; k < t.y.size(); ++k) t.y[k].push_back(value(c[first_output + k]));
  }
  return t;
}

// The LCO amplitude's quantiles at each speed over the samples with a cycle there (the
// summary's quantiles of alpha_amplitude_deg_at_U); empty with fewer than two speeds.
std::vector<StudyPlot::BandPoint> amplitude_band(const StudyDefinition& study, const StudyColumns& t) {
  std::vector<StudyPlot::BandPoint> band;
  const std::vector<double>& speeds = study.analyses.lco_speeds_m_s;
  if (speeds.size() < 2) return band;
  const std::vector<std::string> outputs = study_output_names(study.analyses);
  for (double u : speeds) {
    const auto it = std::find(outputs.begin(), outputs.end(), fmt::format("alpha_amplitude_deg_at_{:g}", u));
    const OutputStatistics s = output_statistics(t.y[static_cast<std::size_t>(it - outputs.begin())]);
    StudyPlot::BandPoint p;
    p.speed_m_s = u;
    p.cycles = s.samples;
    p.q5 = s.samples > 0 ? s.quantiles[0].value : NAN;
    p.q50 = s.samples > 0 ? s.quantiles[1].value : NAN;
    p.q95 = s.samples > 0 ? s.quantiles[2].value : NAN;
    band.push_back(p);
  }
  return band;
}

// The figure's data: per output its values and its scatter against the input of largest
// |rank correlation|, and the amplitude's band.
StudyPlot study_plot(const StudyDefinition& study, const StudyColumns& t) {
  StudyPlot plot;
  plot.title = fmt::format("Study {}: {} samples ({} sampling), limit cycles by {}", study.path,
                           t.y.empty() ? 0 : t.y.front().size(), to_string(study.sampling.method),
                           to_string(study.analyses.lco_method));
  const std::vector<std::string> outputs = study_output_names(study.analyses);
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    StudyPlot::Output o;
    o.name = outputs[k];
    for (double v : t.y[k]) {
      if (std::isfinite(v)) o.values.push_back(v);
      else ++o.missing;
    }
    std::optional<std::size_t> best;
    for (std::size_t j = 0; j < t.x.size(); ++j) {
      const double r = rank_correlation(t.x[j], t.y[k]);
      if (std::isfinite(r) && (!best || std::abs(r) > std::abs(o.rank_correlation))) {
        best = j;
        o.rank_correlation = r;
      }
    }
    if (best) {
      o.input = study.inputs[*best].key;
      for (std::size_t i = 0; i < t.y[k].size(); ++i) {
        const double x = t.x[*best][i], y = t.y[k][i];
        if (std::isfinite(x) && std::isfinite(y)) o.scatter.emplace_back(x, y);
      }
    }
    plot.outputs.push_back(std::move(o));
  }
  plot.band = amplitude_band(study, t);
  return plot;
}

nlohmann::ordered_json summary_json(const StudyDefinition& study, const SamplesFile& file) {
  const std::vector<std::string> outputs = study_output_names(study.analyses);
  const StudyColumns t = columns_of(study, file);
  const std::vector<std::vector<double>>& x = t.x;
  const std::vector<std::vector<double>>& y = t.y;
  const long refused = t.refused, rejected = t.rejected;
  nlohmann::ordered_json j;
  j["study"] = study.path;
  j["hash"] = study.hash;
  j["sampling"] = to_string(study.sampling.method);
  j["samples"] = file.rows.size();
  j["refused"] = refused;
  j["rejected"] = rejected;
  j["from_fit"] = from_fit_json(study, file);
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const OutputStatistics s = output_statistics(y[k]);
    nlohmann::ordered_json o;
    o["count"] = s.samples;
    o["missing"] = s.failed;
    o["mean"] = finite_or_null(s.mean);
    o["mean_error"] = finite_or_null(s.mean_standard_error);
    o["standard_deviation"] = finite_or_null(s.standard_deviation);
    o["standard_deviation_error"] = finite_or_null(s.standard_deviation_error);
    for (const QuantileEstimate& q : s.quantiles) {
      o[fmt::format("q{:g}", 100.0 * q.probability)] = {{"value", finite_or_null(q.value)},
                                                        {"error", finite_or_null(q.standard_error)}};
    }
    nlohmann::ordered_json sens = nlohmann::ordered_json::object();
    for (std::size_t jn = 0; jn < x.size(); ++jn) {
      nlohmann::ordered_json e;
      e["rank_correlation"] = finite_or_null(rank_correlation(x[jn], y[k]));
      if (study.sampling.method == SamplingMethod::kSobol) {
        e["first_order_sobol_index"] = finite_or_null(first_order_sobol_index(x[jn], y[k], false));
      }
      sens[study.inputs[jn].key] = e;
    }
    o["sensitivity"] = sens;
    out[outputs[k]] = o;
  }
  j["outputs"] = out;
  const std::vector<StudyPlot::BandPoint> band = amplitude_band(study, t);
  if (!band.empty()) {
    nlohmann::ordered_json b = nlohmann::ordered_json::array();
    for (const StudyPlot::BandPoint& p : band) {
      b.push_back({{"speed_m_s", p.speed_m_s},
                   {"cycles", p.cycles},
                   {"q5", finite_or_null(p.q5)},
                   {"q50", finite_or_null(p.q50)},
                   {"q95", finite_or_null(p.q95)}});
    }
    j["lco_amplitude_band"] = b;
  }
  return j;
}

std::string summary_text(const nlohmann::ordered_json& j) {
  std::string s = fmt::format("Study             {} ({} sampling, {} samples, {} refused, {} rejected)\n",
                              j["study"].get<std::string>(), j["sampling"].get<std::string>(), j["samples"].get<long>(),
                              j["refused"].get<long>(), j["rejected"].get<long>());
  s += from_fit_text(j);
  auto num = [](const nlohmann::ordered_json& v) { return v.is_null() ? std::string("-") : fmt::format("{:.6g}", v.get<double>()); };
  for (const auto& [name, o] : j["outputs"].items()) {
    s += fmt::format("{:<30} mean {} +- {}, sd {}, 5/50/95 % {} / {} / {} ({} values, {} missing)\n", name, num(o["mean"]),
                     num(o["mean_error"]), num(o["standard_deviation"]), num(o["q5"]["value"]), num(o["q50"]["value"]),
                     num(o["q95"]["value"]), o["count"].get<long>(), o["missing"].get<long>());
    for (const auto& [input, e] : o["sensitivity"].items()) {
      s += fmt::format("  {:<28} rank correlation {}{}\n", input, num(e["rank_correlation"]),
                       e.contains("first_order_sobol_index") ? ", first-order Sobol index " + num(e["first_order_sobol_index"])
                                                             : std::string());
    }
  }
  return s;
}

// The study on this process's threads, or under MPI as rank 0 (`mpi` active): the same file
// logic either way, only the samples' scheduler differs.
int run_study_here(const StudyArguments& a, StudyMpi& mpi) {
  const StudyDefinition study = load_study(a.path);
  const fs::path out = a.out.empty() ? fs::path(a.path).replace_extension(".samples.csv") : fs::path(a.out);
  const fs::path part = fs::path(out.string() + ".part");
  check_outputs({{"STUDY", a.path}, {"case", study.case_path}}, {{"--out", out}, {"--plot", a.plot}});
  if (!a.plot.empty()) check_plot_target("--plot", a.plot);
  const std::string hash_line = "# stallflutter study " + study.hash;
  const std::string header = header_line(study);

  std::set<long> done;
  if (a.resume && fs::exists(part)) {
    const SamplesFile f = read_samples(part, true);
    if (f.hash_line != hash_line || f.header != header) {
      throw UsageError(fmt::format("--resume: {} is not from this study ({}: its first line is '{}', this study's '{}')",
                                   part.string(), a.path, f.hash_line, hash_line));
    }
    for (const std::string& r : f.rows) done.insert(std::stol(r.substr(0, r.find(','))));
  } else if (fs::exists(part) && !a.resume) {
    throw UsageError(fmt::format("{} holds an unfinished run of a study: go on with --resume, or remove it",
                                 part.string()));
  }
  {
    std::ofstream file(part, done.empty() ? std::ios::binary | std::ios::trunc : std::ios::binary | std::ios::app);
    if (!file) throw OutputError(fmt::format("--out: cannot write {}", part.string()));
    if (done.empty()) file << hash_line << '\n' << header << '\n' << std::flush;
    UncertaintyStudyOptions options;
    options.sampling = study.sampling;
    options.analyses = study.analyses;
    options.threads = a.threads;
    options.stop = command_stop();  // run from Python: Ctrl-C (the samples under way finish)
    if (mpi.active()) options.scheduler = mpi.coordinator(study.hash, a.threads);
    const UncertaintyStudyResult r = run_uncertainty_study(
        options, study.sample_inputs(), study_case_builder(study), [&done](long i) { return done.contains(i); },
        [&file](const StudySample& s) { file << row_line(s) << std::flush; });
    if (!file) throw OutputError(fmt::format("--out: writing {} failed", part.string()));
    if (!r.usable()) throw SolverFailure(r.BriefReport());
  }
  fs::rename(part, out);
  const SamplesFile samples = read_samples(out, false);
  const nlohmann::ordered_json summary = summary_json(study, samples);
  // The figure from the file, as the summary: a resumed or MPI run draws the same.
  if (!a.plot.empty()) plot_study(a.plot, study_plot(study, columns_of(study, samples)));
  if (a.json) {
    print_json(summary);
  } else {
    command_output() << summary_text(summary) << fmt::format("Written           {}\n", out.string());
    if (!a.plot.empty()) command_output() << fmt::format("Plot              {}\n", a.plot);
  }
  return kExitOk;
}

// Under mpirun (apps/study_mpi.hpp): rank 0 runs the study and hands the samples out, the other
// ranks are its workers; an error on any rank is printed by rank 0, then every rank is aborted.
int run_study(const StudyArguments& a) {
  StudyMpi mpi;  // initialises MPI only when an MPI launcher started this process
  if (!mpi.active()) return run_study_here(a, mpi);
  if (mpi.rank() > 0) return mpi.run_worker(a.path, a.threads);
  const int code = run_reporting_failures([&] {
    const int c = run_study_here(a, mpi);
    mpi.finish();
    return c;
  });
  if (code != kExitOk) mpi.abort(code);
  return code;
}

}  // namespace

Command add_study(CLI::App& app) {
  auto args = std::make_shared<StudyArguments>();
  CLI::App* cmd = app.add_subcommand(
      "study",
      "An uncertainty study: the case's inputs drawn from distributions (Monte Carlo, Latin hypercube, Sobol), "
      "the same analyses on every sample, each sample a CSV row as it completes, and the spread and sensitivity "
      "of every output");
  cmd->add_option("STUDY", args->path, "The study file (docs/studies.md)")->required()->type_name("STUDY.toml");
  add_output_option(*cmd, "--out", args->out, "The samples' CSV (default: STUDY.samples.csv beside the study file)",
                    "FILE.csv");
  cmd->add_option("--threads", args->threads,
                  "Worker threads (0: the hardware's); under mpirun, per rank (0: 1), rank 0's included")->check(CLI::NonNegativeNumber);
  add_output_option(*cmd, "--plot", args->plot,
                    "Draw the study with gnuplot into this PNG or SVG file: each output's histogram and scatter "
                    "against its most influential input, the LCO amplitude's median and 5-95 % band against speed",
                    "FILE.png|svg");
  cmd->add_flag("--resume", args->resume, "Go on from FILE.csv.part, the samples an interrupted run wrote");
  cmd->add_flag("--json", args->json, "Print the summary as one JSON object");
  return {cmd, [args] { return run_study(*args); }};
}

}  // namespace stallflutter
