#pragma once
/// @file
/// `mpirun -n R stallflutter study STUDY.toml ...` (issue 14; docs/studies.md, "MPI"): the
/// study's samples farmed out to R processes. Rank 0 reads the study, writes the samples' file
/// and the summary (the threads path's file logic, apps/study_command.cpp) and hands the
/// samples out through run_uncertainty_study's scheduler hook; ranks 1..R-1 are workers that
/// ask rank 0 for the next sample index whenever one of their threads is idle (dynamic load
/// balancing: samples differ in cost; a worker holds one index more than its threads, the next
/// one at hand), evaluate it with evaluate_study_sample and send the
/// StudySample back. The samples are the same doubles wherever they run, so the file is the
/// same, byte for byte, as one process with one thread.
///
/// --threads N under MPI: N evaluating threads on every rank, rank 0 included (its main thread
/// coordinates besides, looking for messages every millisecond); 0 (the default) means 1 per
/// rank, since mpirun places one rank per core.
///
/// MPI is initialised only when an MPI launcher started the process (its environment:
/// OMPI_COMM_WORLD_SIZE for Open MPI's mpirun, PMIX_RANK or PMI_RANK for srun and other
/// launchers), and only by the study command: every other command, and a plain
/// `stallflutter study`, never touches MPI. Without MPI at build time (STALLFLUTTER_HAVE_MPI
/// undefined) the same command runs on threads alone, and refuses to run as one of several
/// ranks (each would write the same file).
///
/// Every rank reads the study file and its case (on a file system they all see, as they see
/// the binary); rank 0 refuses a worker whose study hash differs from its own. An error on any
/// rank ends the study: rank 0 prints the reason ("error: rank 2: ..."), then MPI_Abort ends
/// every rank with the command's exit code. This header does not include mpi.h.

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "studies/uncertainty_study.hpp"

namespace stallflutter {

/// Whether this binary was built with MPI (STALLFLUTTER_HAVE_MPI).
bool study_built_with_mpi();

/// Whether an MPI launcher started this process, from its environment (see the file comment).
bool launched_by_mpi_launcher();

/// A sample as bytes for a message, and back: the index, ok, the inputs and outputs as the
/// doubles' own bytes (so that NaN and every last bit survive; the ranks share one binary and
/// one byte order), the outcomes and the message. unpack_study_sample returns nothing when the
/// bytes are not one whole packed sample.
std::string pack_study_sample(const StudySample& sample);
std::optional<StudySample> unpack_study_sample(std::string_view bytes);

/// The MPI side of one `study` run. Construction initialises MPI when launched by an MPI
/// launcher (MPI_THREAD_FUNNELED: only the main thread calls MPI); destruction finalises it.
class StudyMpi {
 public:
  /// Throws UsageError when launched as one of several ranks by a binary built without MPI.
  StudyMpi();
  ~StudyMpi();
  StudyMpi(const StudyMpi&) = delete;
  StudyMpi& operator=(const StudyMpi&) = delete;

  /// MPI is initialised and there is more than one rank: the study runs across them.
  [[nodiscard]] bool active() const;
  [[nodiscard]] int rank() const;

  /// Ranks 1..R-1: reads the study at `study_path`, then evaluates the sample indices rank 0
  /// sends on `threads` threads (0: 1) until it has none left. Returns the exit code; an error
  /// is sent to rank 0 (which prints it and aborts every rank), never printed here.
  int run_worker(const std::string& study_path, int threads);

  /// Rank 0: the scheduler for UncertaintyStudyOptions: the indices handed out to the workers
  /// as they ask and to `threads` threads of rank 0 (0: 1), each sample handed back as it
  /// arrives. `study_hash` is StudyDefinition::hash, which every worker must have read too.
  /// A worker's error is thrown (UsageError, SolverFailure or std::runtime_error, as the
  /// worker's exit code was 2, 3 or other), "rank W: ...".
  StudySampleScheduler coordinator(const std::string& study_hash, int threads);

  /// Rank 0 after a successful study: tells every worker that has not been told yet that there
  /// is nothing left (a study whose samples were all on file never asked them). Throws as
  /// coordinator's scheduler does.
  void finish();

  /// Ends every rank with `exit_code` (MPI_Abort), after rank 0 has printed the reason.
  [[noreturn]] void abort(int exit_code);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace stallflutter
