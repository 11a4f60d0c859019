#pragma once
/// @file
/// Writing result files: all-or-nothing, so that a failed or interrupted run never leaves a
/// partial file where a previous good one (or nothing) was; and the CSV layout of a history.

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "simulation/time_simulation.hpp"

namespace stallflutter {

/// A result file that could not be written: "cannot write 'path': reason".
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes a result to `path` so that nothing is destroyed or left half-written:
/// - `-` is standard output;
/// - a path that names a device, a FIFO or a socket (after following symbolic links) is
///   written directly, streamed: it is never replaced by a regular file;
/// - otherwise (a regular file or nothing; a symbolic link is resolved to its target, which
///   is what gets replaced, so the link stays) `write` fills a temporary beside the target
///   (`<target>.tmp-<pid>`, same file system), which is flushed, checked and renamed onto it.
///   On any failure (including an exception from `write`) the temporary is removed and
///   OutputError is thrown; the target is then untouched. The temporary is also removed if the
///   process is stopped by SIGINT, SIGTERM, SIGHUP or SIGXFSZ
///   (install_interrupt_cleanup()).
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

/// The same guarantees for a file that another program writes (gnuplot's image): `produce`
/// writes the file at the temporary path it is given; that is then renamed onto the target
/// (a regular file or nothing, links resolved), or copied to it where the target is a device,
/// a FIFO or `-`. On failure the temporary is removed and the target untouched.
void produce_file_atomically(const std::filesystem::path& path,
                             const std::function<void(const std::filesystem::path& temporary)>& produce);

/// Throws OutputError unless `path` can be a result file: not empty, not a directory, its
/// directory exists; so that a long run is not spent on a result that cannot be saved. (It
/// cannot tell every failure in advance: the write may still fail.) `-` is always fine.
void check_output_directory(const std::filesystem::path& path);

/// One file a command reads or writes, with the option that names it (for the message).
struct NamedPath {
  std::string option;  ///< e.g. "--out", "CASE", "LOOP"
  std::filesystem::path path;
};

/// Throws OutputError if an output is the same file as an input or as another output
/// (compared after resolving links and relative paths; an existing file also by device and
/// inode), e.g. "--out 'case.toml' is the input CASE: writing it would destroy the input".
/// Empty paths are ignored, and so are device outputs (nothing is replaced); `-` may be at most
/// one output (standard output cannot carry two files).
void check_distinct_files(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

/// From now on the reports written to std::cout go to standard error, and only a result file
/// named `-` goes to standard output: for `--out -`, so that a pipe receives the file alone.
void send_reports_to_standard_error();

/// Installs the handlers that, on SIGINT, SIGTERM, SIGHUP or SIGXFSZ, remove every temporary
/// of write_file_atomically still open, say so on standard error and exit with 128 + the
/// signal's number (130 for SIGINT, 143 for SIGTERM). Called once by main().
void install_interrupt_cleanup();

/// The header of a history CSV (no newline).
inline constexpr std::string_view kHistoryCsvHeader =
    "t_s,tau,q1,q2,q1_rate_per_s,q2_rate_per_s,h_m,theta_deg,alpha_deg,cl,cm,cl2,cm2";

/// Writes the header and one row per sample, numbers with 12 significant digits.
void write_history_csv(std::ostream& out, const std::vector<HistoryRow>& history);

/// Appends the kHistoryCsvHeader fields of one row to `line` (no newline), as write_history_csv
/// writes them: for writers that add columns after them.
void append_history_fields(std::string& line, const HistoryRow& row);

}  // namespace stallflutter
