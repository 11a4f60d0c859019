#pragma once
// What every section of the validation program shares: the report it writes into, and the
// case and CSV helpers.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "case_file.hpp"
#include "output_files.hpp"

namespace stallflutter::validation {

namespace fs = std::filesystem;

struct Report {
  std::string text;
  int checks = 0, failures = 0;
  std::vector<std::string> failed;

  void line(const std::string& s = "") { text += s + "\n"; }
  // A checked quantity: |value - reference| <= tolerance (absolute).
  std::string check(const std::string& what, double error, double tolerance) {
    ++checks;
    const bool pass = std::isfinite(error) && std::abs(error) <= tolerance;
    if (!pass) {
      ++failures;
      failed.push_back(what);
    }
    return pass ? "pass" : "**FAIL**";
  }
};

inline double relative(double value, double reference) { return (value - reference) / reference; }

inline Case load(const fs::path& root, const std::string& name) {
  return load_case((root / "cases" / (name + ".toml")).string());
}

inline void write_csv(const fs::path& path, const std::string& header, const std::vector<std::vector<double>>& rows) {
  write_file_atomically(path, [&](std::ostream& os) {
    os << header << '\n';
    for (const std::vector<double>& r : rows) {
      for (std::size_t i = 0; i < r.size(); ++i) os << (i ? "," : "") << fmt::format("{:.12g}", r[i]);
      os << '\n';
    }
  });
}

}  // namespace stallflutter::validation
