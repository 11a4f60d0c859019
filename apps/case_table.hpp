#pragma once
/// @file
/// The case file as TOML, for what writes a case back (`fit --out`): the parsed file with the
/// `--set` overrides applied exactly as load_case applies them (the same parsing of keys and
/// values, the same errors), and the case reader's notion of a bare key. Kept out of
/// case_file.hpp so that only the few files that need toml++ include it.

#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace stallflutter {

/// A TOML bare key: letters, digits, '_' and '-' (the keys of the schema are all bare).
bool is_bare_key(std::string_view s);

/// The case file at `path` with `set_overrides` applied in order, not checked against the
/// schema (load the case first for that). Throws CaseError as load_case does.
toml::table case_table(const std::string& path, const std::vector<std::string>& set_overrides = {});

/// The same for the case text `text` read as if from `source_path` (load_case_text's case).
toml::table case_table_text(const std::string& text, const std::string& source_path,
                            const std::vector<std::string>& set_overrides = {});

}  // namespace stallflutter
