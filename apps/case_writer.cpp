#include "case_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <filesystem>
#include <ostream>
#include <sstream>
#include <string_view>
#include <utility>

#include "case_table.hpp"
#include "identification/onera_fit.hpp"

namespace stallflutter {
namespace {

namespace fs = std::filesystem;

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) {
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(ch)));
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string toml_key(std::string_view k) { return is_bare_key(k) ? std::string(k) : toml_string(k); }

/// A value as TOML; floats as the shortest text that reads back to the same double.
std::string toml_value(const toml::node& node) {
  if (const auto* s = node.as_string()) return toml_string(s->get());
  if (const auto* f = node.as_floating_point()) {
    std::string text = fmt::format("{}", f->get());
    if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
    return text;
  }
  if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = node.as_array()) {
    std::string text = "[";
    for (std::size_t i = 0; i < a->size(); ++i) text += (i == 0 ? "" : ", ") + toml_value(*a->get(i));
    return text + "]";
  }
  if (const auto* t = node.as_table()) {
    std::string text = "{";
    bool first = true;
    for (auto&& [k, v] : *t) {
      text += (first ? " " : ", ") + toml_key(k.str()) + " = " + toml_value(v);
      first = false;
    }
    return text + " }";
  }
  std::ostringstream os;
  node.visit([&os](const auto& n) { os << n; });
  return os.str();
}

// An array of arrays (a matrix) one row a line; any other value on one line.
std::string toml_value_lines(const toml::node& node) {
  const toml::array* a = node.as_array();
  const auto is_array = [](const toml::node& n) { return n.is_array(); };
  if (a == nullptr || a->empty() || !std::all_of(a->begin(), a->end(), is_array)) return toml_value(node);
  std::string text = "[\n";
  for (const toml::node& row : *a) text += "  " + toml_value(row) + ",\n";
  return text + "]";
}

void emit_table(std::ostream& os, const toml::table& table, const std::string& path) {
  for (auto&& [k, v] : table) {
    if (!v.is_table()) os << toml_key(k.str()) << " = " << toml_value_lines(v) << '\n';
  }
  for (auto&& [k, v] : table) {
    if (!v.is_table()) continue;
    const std::string sub = path.empty() ? toml_key(k.str()) : path + "." + toml_key(k.str());
    os << "\n[" << sub << "]\n";
    emit_table(os, *v.as_table(), sub);
  }
}

}  // namespace

std::string case_text_with_stall(const Case& c, const std::vector<std::string>& overrides,
                                 const OneraStallCoefficients& r, const std::string& out_path,
                                 const std::string& header, const StallFitCovariance* fit) {
  toml::table root = case_table(c.source_path, overrides);
  if (root.get("aero") == nullptr) root.insert("aero", toml::table{});
  toml::table& aero = *root.get("aero")->as_table();
  toml::table stall;
  const std::array<double, 6> values = to_array(r);
  for (std::size_t j = 0; j < 6; ++j) stall.insert(kStallCoefficientNames[j], values[j]);
  if (fit != nullptr) {
    toml::table table;
    toml::array names, rows;
    for (const std::string& p : fit->parameters) names.push_back(p);
    for (const std::vector<double>& row : fit->covariance) {
      toml::array cells;
      for (double v : row) cells.push_back(v);
      rows.push_back(std::move(cells));
    }
    table.insert("parameters", std::move(names));
    table.insert("covariance", std::move(rows));
    if (fit->degrees_of_freedom > 0) table.insert("degrees_of_freedom", fit->degrees_of_freedom);
    stall.insert("fit", std::move(table));
  }
  aero.insert_or_assign("stall", std::move(stall));
  // A polar table named relative to the input case: name it relative to the new file.
  if (toml::table* polar = aero.get("polar") != nullptr ? aero.get("polar")->as_table() : nullptr) {
    if (const toml::node* file = polar->get("table_file"); file != nullptr && file->is_string()) {
      const fs::path table = file->as_string()->get();
      if (table.is_relative()) {
        const fs::path resolved = fs::absolute(fs::path(c.source_path).parent_path() / table).lexically_normal();
        const fs::path out_dir = fs::absolute(fs::path(out_path)).parent_path().lexically_normal();
        fs::path relative = resolved.lexically_relative(out_dir);
        if (relative.empty()) relative = resolved;
        polar->insert_or_assign("table_file", relative.generic_string());
      }
    }
  }
  std::ostringstream os;
  os << header;
  emit_table(os, root, "");
  return os.str();
}

}  // namespace stallflutter
