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
  Distribution distribution;  ///< a scalar input's (unused when `group` >= 0)
  int group = -1;             ///< >= 0: a coordinate of StudyDefinition::fit_groups[group]
};

/// `[[inputs]] from_fit = "fitted.toml"`: the stall coefficients that file's fit determined
/// (its [aero.stall.fit]), drawn together from N(the fitted values, their covariance); they set
/// aero.stall.<name> of the study's base case for the fitted names only.
struct StudyFitGroup {
  std::string where;  ///< `inputs[2] (from_fit = "fitted.toml")`, as messages name it
  std::string path;   ///< the fitted file, relative paths taken from the study file's folder
  std::vector<std::string> keys;  ///< aero.stall.<name> of each parameter, in the covariance's order
  CorrelatedNormal distribution;
};

struct StudyDefinition {
  std::string path;       ///< the study file as given
  std::string case_path;  ///< the base case, relative paths taken from the study file's folder
  std::vector<std::string> case_overrides;  ///< `set = ["key=value", ...]` on the base case
  SamplingOptions sampling;
  StudyAnalyses analyses;
  /// One per design coordinate, in order: a scalar input, or one parameter of a from_fit group
  /// (the group's parameters consecutive).
  std::vector<StudyInputKey> inputs;
  std::vector<StudyFitGroup> fit_groups;
  /// FNV-1a of the study file's, the base case's and the from_fit files' bytes, as 16 hex
  /// digits: written into the samples' CSV so that --resume refuses a file of another study.
  std::string hash;

  /// The inputs for the design: the scalar distributions and the correlated groups, in order.
  [[nodiscard]] SampleInputs sample_inputs() const;
};

/// Reads and checks a study file. Throws CaseError naming the file, the key, the value and
/// what is allowed (an unknown key, a distribution with a negative standard deviation, an
/// empty input list, an input key the case does not know, a base case that does not load; a
/// from_fit file that does not load or has no [aero.stall.fit], from_fit beside distribution
/// keys, an input key given twice, e.g. by a from_fit group and as a separate input).
StudyDefinition load_study(const std::string& path);

/// The base case with sample inputs set: the case reader with `key=value` overrides, so that a
/// draw the case rules refuse is a refused sample with the reader's sentence. A NaN input is
/// not set (StudyCaseBuilder).
StudyCaseBuilder study_case_builder(const StudyDefinition& study);

}  // namespace stallflutter
