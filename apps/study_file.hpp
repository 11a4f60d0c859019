#pragma once
/// @file
/// The study file of `stallflutter study` (docs/studies.md): the base case, the sampling, the
/// uncertain inputs (a case key and a distribution each) and the analyses per sample.

#include <cstdint>
#include <string>
#include <vector>

#include "studies/uncertainty_study.hpp"

namespace stallflutter {

struct StudyInputKey {
  std::string key;  ///< a case key as `--set` names it, e.g. "aero.stall.r10"
  Distribution distribution;
};

struct StudyDefinition {
  std::string path;       ///< the study file as given
  std::string case_path;  ///< the base case, relative paths taken from the study file's folder
  std::vector<std::string> case_overrides;  ///< `set = ["key=value", ...]` on the base case
  SamplingOptions sampling;
  StudyAnalyses analyses;
  std::vector<StudyInputKey> inputs;
  /// FNV-1a of the study file's and the base case's bytes, as 16 hex digits: written into the
  /// samples' CSV so that --resume refuses a file of another study.
  std::string hash;

  [[nodiscard]] std::vector<Distribution> distributions() const;
};

/// Reads and checks a study file. Throws CaseError naming the file, the key, the value and
/// what is allowed (an unknown key, a distribution with a negative standard deviation, an
/// empty input list, an input key the case does not know, a base case that does not load).
StudyDefinition load_study(const std::string& path);

/// The base case with sample inputs set: the case reader with `key=value` overrides, so that a
/// draw the case rules refuse is a refused sample with the reader's sentence.
StudyCaseBuilder study_case_builder(const StudyDefinition& study);

}  // namespace stallflutter
