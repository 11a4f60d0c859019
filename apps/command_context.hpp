#pragma once
/// @file
/// A command run from within another program (the Python module, python/): where it prints its
/// report, the case it works on and whether it should stop. Outside such a run (the command
/// line), the report goes to standard output, the case is read from its file and nothing stops.
///
/// The context is per thread, so that several commands run at once on several threads, each
/// with its own.

#include <functional>
#include <iosfwd>

#include "case_file.hpp"

namespace stallflutter {

struct CommandContext {
  /// Where the command prints its text or --json report; null: standard output.
  std::ostream* output = nullptr;
  /// The case every CaseInput::load of the command returns (already read and validated, e.g.
  /// from a Python dict), instead of reading its CASE argument; null: read the file.
  const Case* case_override = nullptr;
  /// Becomes SimulationOptions::stop of the command's time-domain runs (empty: none).
  std::function<bool()> stop;
  /// Takes the place of the progress line on the terminal (ProgressLine::callback): the
  /// command's run reports (t_s, duration_s) here; empty: no progress.
  std::function<void(double t_s, double duration_s)> progress;
};

/// Makes `context` this thread's for its lifetime; restores the previous one when destroyed.
class ScopedCommandContext {
 public:
  explicit ScopedCommandContext(const CommandContext& context);
  ~ScopedCommandContext();
  ScopedCommandContext(const ScopedCommandContext&) = delete;
  ScopedCommandContext& operator=(const ScopedCommandContext&) = delete;

 private:
  const CommandContext* previous_;
};

/// This thread's context, or null outside a ScopedCommandContext.
const CommandContext* current_command_context();

/// The context's output, else std::cout: where every command prints its report.
std::ostream& command_output();

/// The context's stop, else empty.
std::function<bool()> command_stop();

}  // namespace stallflutter
