#include "study_file.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

#include "case_file.hpp"
#include "command_support.hpp"
#include "identification/onera_fit.hpp"

namespace stallflutter {
namespace {

std::string read_bytes(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaseError(fmt::format("cannot open {} '{}'", what, path));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint64_t fnv1a(std::uint64_t h, const std::string& bytes) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001B3ULL;
  }
  return h;
}

// The keys a table may hold, refused otherwise with the file and the key.
void check_keys(const std::string& file, const toml::table& table, const std::string& prefix,
                const std::set<std::string>& allowed) {
  for (const auto& [key, node] : table) {
    const std::string k(key.str());
    if (!allowed.contains(k)) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw CaseError(fmt::format("{}: unknown key '{}{}' (allowed: {})", file, prefix, k, list));
    }
  }
}

// A string or number value of the study file as a refusal quotes it.
std::string toml_text(const toml::node& n) {
  if (const auto text = n.value_exact<std::string>()) return fmt::format("\"{}\"", *text);
  if (const auto x = n.value<double>()) return fmt::format("{}", *x);
  return "(neither a string nor a number)";
}

double number_at(const std::string& file, const toml::table& t, const std::string& name, const std::string& where) {
  const toml::node* n = t.get(name);
  if (n == nullptr) throw CaseError(fmt::format("{}: {}.{} is missing", file, where, name));
  if (const auto v = n->value<double>(); v && std::isfinite(*v)) return *v;
  throw CaseError(fmt::format("{}: {}.{} must be a finite number", file, where, name));
}

Distribution distribution_of(const std::string& file, const toml::table& t, const std::string& where) {
  Distribution d;
  const std::string kind = t["distribution"].value_or(std::string());
  static const std::vector<std::pair<std::string, DistributionKind>> kinds = {
      {"normal", DistributionKind::kNormal},
      {"lognormal", DistributionKind::kLognormal},
      {"uniform", DistributionKind::kUniform},
      {"truncated_normal", DistributionKind::kTruncatedNormal},
      {"list", DistributionKind::kList}};
  const auto it = std::find_if(kinds.begin(), kinds.end(), [&](const auto& k) { return k.first == kind; });
  if (it == kinds.end()) {
    throw CaseError(fmt::format("{}: {}.distribution = '{}' is not allowed (normal, lognormal, uniform, "
                                "truncated_normal, list)",
                                file, where, kind));
  }
  d.kind = it->second;
  std::set<std::string> allowed = {"key", "distribution"};
  switch (d.kind) {
    case DistributionKind::kNormal:
    case DistributionKind::kLognormal:
      allowed.insert({"mean", "standard_deviation"});
      d.mean = number_at(file, t, "mean", where);
      d.standard_deviation = number_at(file, t, "standard_deviation", where);
      break;
    case DistributionKind::kUniform:
      allowed.insert({"lower", "upper"});
      d.lower = number_at(file, t, "lower", where);
      d.upper = number_at(file, t, "upper", where);
      break;
    case DistributionKind::kTruncatedNormal:
      allowed.insert({"mean", "standard_deviation", "lower", "upper"});
      d.mean = number_at(file, t, "mean", where);
      d.standard_deviation = number_at(file, t, "standard_deviation", where);
      d.lower = number_at(file, t, "lower", where);
      d.upper = number_at(file, t, "upper", where);
      break;
    case DistributionKind::kList: {
      allowed.insert("values");
      const toml::array* values = t["values"].as_array();
      if (values == nullptr) throw CaseError(fmt::format("{}: {}.values must be an array of numbers", file, where));
      for (const toml::node& v : *values) {
        const auto x = v.value<double>();
        if (!x) throw CaseError(fmt::format("{}: {}.values must be an array of numbers", file, where));
        d.values.push_back(*x);
      }
      break;
    }
  }
  check_keys(file, t, where + ".", allowed);
  if (std::string why; !d.IsValid(&why)) throw CaseError(fmt::format("{}: {}: {}", file, where, why));
  return d;
}

// `[[inputs]] from_fit = "..."`: the fitted file's [aero.stall.fit] as a correlated group,
// its mean the file's fitted values.
StudyFitGroup fit_group_of(const std::string& file, const toml::table& t, const std::string& where) {
  StudyFitGroup g;
  const auto name = t["from_fit"].value<std::string>();
  if (!name) throw CaseError(fmt::format("{}: {}.from_fit must be a string, the fitted case file", file, where));
  for (const auto& [key, node] : t) {
    if (key.str() != "from_fit") {
      throw CaseError(fmt::format("{}: {}.from_fit = \"{}\" and {}.{} are both given: a from_fit input draws the "
                                  "fitted coefficients from the fit's covariance and takes no other key (key, "
                                  "distribution, ...)",
                                  file, where, *name, where, key.str()));
    }
  }
  const std::filesystem::path fitted(*name);
  g.path = fitted.is_absolute() ? fitted.string()
                                : (std::filesystem::path(file).parent_path() / fitted).lexically_normal().string();
  g.where = fmt::format("{} (from_fit = \"{}\")", where, *name);
  Case c;
  try {
    c = load_case(g.path);
  } catch (const CaseError& e) {
    throw CaseError(fmt::format("{}: {}.from_fit = \"{}\": the fitted file does not load: {}", file, where, *name,
                                e.what()));
  }
  if (!c.stall_fit) {
    throw CaseError(fmt::format("{}: {}.from_fit = \"{}\": {} has no [aero.stall.fit] table (the covariance of the "
                                "fitted coefficients): write it with `stallflutter fit ... --out`",
                                file, where, *name, g.path));
  }
  const std::array<double, 6> fitted_values = to_array(c.model.aero.stall);
  for (const std::string& p : c.stall_fit->parameters) {
    const auto* it = std::find(kStallCoefficientNames.begin(), kStallCoefficientNames.end(), p);
    g.keys.push_back("aero.stall." + p);
    g.distribution.mean.push_back(fitted_values[static_cast<std::size_t>(it - kStallCoefficientNames.begin())]);
  }
  g.distribution.covariance = c.stall_fit->covariance;
  if (std::string why; !g.distribution.IsValid(&why)) {
    throw CaseError(fmt::format("{}: {}.from_fit = \"{}\": {}", file, where, *name, why));
  }
  return g;
}

}  // namespace

SampleInputs StudyDefinition::sample_inputs() const {
  SampleInputs s;
  for (std::size_t j = 0; j < inputs.size(); ++j) {
    const int g = inputs[j].group;
    if (g < 0) {
      s.add(inputs[j].distribution);
    } else if (j == 0 || inputs[j - 1].group != g) {
      s.add(fit_groups[static_cast<std::size_t>(g)].distribution, fit_groups[static_cast<std::size_t>(g)].where);
    }
  }
  return s;
}

StudyDefinition load_study(const std::string& path) {
  StudyDefinition s;
  s.path = path;
  const std::string text = read_bytes(path, "study file");
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    throw CaseError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, e.source().begin.line, e.source().begin.column,
                                e.description()));
  }
  check_keys(path, root, "", {"case", "set", "sampling", "analyses", "inputs"});
  const auto case_name = root["case"].value<std::string>();
  if (!case_name) throw CaseError(fmt::format("{}: case (the base case file) is missing", path));
  const std::filesystem::path case_file(*case_name);
  s.case_path = case_file.is_absolute() ? case_file.string()
                                        : (std::filesystem::path(path).parent_path() / case_file).lexically_normal().string();
  if (const toml::array* set = root["set"].as_array()) {
    for (const toml::node& n : *set) {
      const auto o = n.value<std::string>();
      if (!o) throw CaseError(fmt::format("{}: set must be an array of \"key=value\" strings", path));
      s.case_overrides.push_back(*o);
    }
  }

  if (const toml::table* sampling = root["sampling"].as_table()) {
    check_keys(path, *sampling, "sampling.", {"method", "samples", "seed"});
    const std::string method = (*sampling)["method"].value_or(std::string("monte_carlo"));
    if (method == "monte_carlo") s.sampling.method = SamplingMethod::kMonteCarlo;
    else if (method == "latin_hypercube") s.sampling.method = SamplingMethod::kLatinHypercube;
    else if (method == "sobol") s.sampling.method = SamplingMethod::kSobol;
    else {
      throw CaseError(fmt::format("{}: sampling.method = '{}' is not allowed (monte_carlo, latin_hypercube, sobol)", path,
                                  method));
    }
    const auto samples = (*sampling)["samples"].value<std::int64_t>();
    if (sampling->contains("samples") && !samples) throw CaseError(fmt::format("{}: sampling.samples must be an integer", path));
    if (samples) s.sampling.samples = static_cast<long>(*samples);
    const auto seed = (*sampling)["seed"].value<std::int64_t>();
    if (sampling->contains("seed") && !(seed && *seed >= 0)) {
      throw CaseError(fmt::format("{}: sampling.seed must be an integer >= 0", path));
    }
    if (seed) s.sampling.seed = static_cast<std::uint64_t>(*seed);
  }
  if (std::string why; !s.sampling.IsValid(&why)) throw CaseError(fmt::format("{}: sampling: {}", path, why));

  if (const toml::table* a = root["analyses"].as_table()) {
    check_keys(path, *a, "analyses.", {"linear", "lco_speeds_m_s", "stability", "lco_method", "harmonics", "stability_loss"});
    s.analyses.linear = (*a)["linear"].value_or(true);
    s.analyses.stability = (*a)["stability"].value_or(true);
    s.analyses.stability_loss = (*a)["stability_loss"].value_or(false);
    if (const toml::node* m = a->get("lco_method")) {
      const std::string method = m->value_or(std::string());
      if (method == "time_domain") s.analyses.lco_method = LcoMethod::kTimeDomain;
      else if (method == "hbn") s.analyses.lco_method = LcoMethod::kHbn;
      else {
        throw CaseError(fmt::format("{}: analyses.lco_method = {} is not allowed (\"time_domain\" or \"hbn\")", path,
                                    toml_text(*m)));
      }
    }
    if (const toml::node* h = a->get("harmonics")) {
      const auto n = h->value_exact<std::int64_t>();
      if (!n || *n < kMinHarmonics || *n > kMaxHarmonics) {
        throw CaseError(fmt::format("{}: analyses.harmonics = {} is not allowed (an integer from {} to {}, as sweep's "
                                    "--harmonics)",
                                    path, toml_text(*h), kMinHarmonics, kMaxHarmonics));
      }
      s.analyses.harmonics = static_cast<int>(*n);
    }
    if (const toml::array* speeds = (*a)["lco_speeds_m_s"].as_array()) {
      for (const toml::node& n : *speeds) {
        const auto u = n.value<double>();
        if (!u || !(*u > 0.0) || !std::isfinite(*u)) {
          throw CaseError(fmt::format("{}: analyses.lco_speeds_m_s must hold positive speeds (m/s)", path));
        }
        s.analyses.lco_speeds_m_s.push_back(*u);
      }
    }
  }

  const toml::array* inputs = root["inputs"].as_array();
  if (inputs == nullptr || inputs->empty()) {
    throw CaseError(fmt::format("{}: inputs is empty: give at least one [[inputs]] table (key, distribution, ...)", path));
  }
  const std::vector<std::string> keys = known_keys();
  std::vector<std::string> given_by;  // per input: the entry that gave it, for the twice-given message
  std::string fit_bytes;
  for (std::size_t j = 0; j < inputs->size(); ++j) {
    const toml::table* t = (*inputs)[j].as_table();
    const std::string where = fmt::format("inputs[{}]", j + 1);
    if (t == nullptr) throw CaseError(fmt::format("{}: {} must be a table", path, where));
    std::vector<StudyInputKey> entry;
    std::string entry_name;
    if (t->contains("from_fit")) {
      StudyFitGroup g = fit_group_of(path, *t, where);
      fit_bytes += read_bytes(g.path, "fitted case file");
      for (const std::string& k : g.keys) entry.push_back({k, Distribution{}, static_cast<int>(s.fit_groups.size())});
      entry_name = g.where;
      s.fit_groups.push_back(std::move(g));
    } else {
      StudyInputKey input;
      input.key = (*t)["key"].value_or(std::string());
      if (std::find(keys.begin(), keys.end(), input.key) == keys.end()) {
        throw CaseError(
            fmt::format("{}: {}.key = '{}' is not a case key (docs/cases.md lists them)", path, where, input.key));
      }
      input.distribution = distribution_of(path, *t, where);
      entry.push_back(std::move(input));
      entry_name = where;
    }
    for (StudyInputKey& input : entry) {
      for (std::size_t k = 0; k < s.inputs.size(); ++k) {
        if (s.inputs[k].key == input.key) {
          throw CaseError(fmt::format("{}: {} gives {}, which {} gives already: each case key is one input", path,
                                      entry_name, input.key, given_by[k]));
        }
      }
      s.inputs.push_back(std::move(input));
      given_by.push_back(entry_name);
    }
  }
  UncertaintyStudyOptions options;
  options.sampling = s.sampling;
  options.analyses = s.analyses;
  if (std::string why; !options.IsValid(&why)) throw CaseError(fmt::format("{}: {}", path, why));

  // The base case must load as it is: its errors are the study's.
  (void)load_case(s.case_path, s.case_overrides);
  s.hash = fmt::format("{:016x}", fnv1a(fnv1a(fnv1a(0xCBF29CE484222325ULL, text), read_bytes(s.case_path, "case file")),
                                        fit_bytes));
  return s;
}

StudyCaseBuilder study_case_builder(const StudyDefinition& study) {
  return [study](const std::vector<double>& inputs, StudyCase* out, std::string* why) {
    std::vector<std::string> overrides = study.case_overrides;
    for (std::size_t j = 0; j < inputs.size() && j < study.inputs.size(); ++j) {
      if (!std::isnan(inputs[j])) overrides.push_back(fmt::format("{}={:.17g}", study.inputs[j].key, inputs[j]));
    }
    try {
      const Case c = load_case(study.case_path, overrides);
      out->model = c.model;
      out->strip = c.strip;
      out->disturbance = c.disturbance;
      out->simulation = c.simulation;
      out->max_step_s = c.max_step_s;
      return true;
    } catch (const CaseError& e) {
      *why = e.what();
      return false;
    }
  };
}

}  // namespace stallflutter
