#pragma once
/// @file
/// The `stallflutter` command line: subcommands, their options, and the mapping of failures
/// to messages and exit codes.

#include <string>
#include <vector>

namespace stallflutter {

/// Process exit codes of the command line.
enum ExitCode : int {
  kExitOk = 0,             ///< the analysis ran to a result (any outcome: decayed, diverged, ...)
  kExitInternalError = 1,  ///< an unexpected exception: a bug
  kExitBadInput = 2,       ///< bad case file, option, or an output file that cannot be written
  kExitSolverFailed = 3,   ///< the solver could not produce a result
};

/// Parses the arguments, runs the chosen subcommand and returns the exit code. Errors are
/// reported as one "error: <message>" line on stderr; nothing escapes as an exception.
int run_command_line(int argc, char** argv);

/// Runs one subcommand in this process, `arguments` as after the program name (e.g. {"static",
/// "case.toml", "--speeds", "5:20:4", "--json"}), with its failures thrown, not reported: a
/// parse error as UsageError with the command line's message, and the command's own CaseError,
/// UsageError, OutputError and SolverFailure. Its report goes to command_output() (a
/// ScopedCommandContext, apps/command_context.hpp, sends it elsewhere). Returns the exit code of
/// a command that ran (0). The Python module's way into the commands it has no binding of its
/// own for: one implementation of each command.
int run_subcommand(const std::vector<std::string>& arguments);

}  // namespace stallflutter
