// `mpirun -n 2 stallflutter study` (apps/study_mpi.hpp): the samples' file is the same, byte
// for byte, as one process with one thread and with two; a study killed under mpirun and
// resumed without it ends with the uninterrupted run's file; a bad study ends every rank with
// rank 0's message. And the packing of a sample into a message keeps every bit. The mpirun
// tests (label `mpi`) are skipped when the binary was built without MPI or mpirun is missing.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.hpp"
#include "study_mpi.hpp"

extern char** environ;

namespace stallflutter {
namespace {

namespace fs = std::filesystem;
using stallflutter::testing::read_text;
using stallflutter::testing::shell_quote;

std::uint64_t bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

TEST(StudySamplePacking, ASampleComesBackBitForBitWithItsNaNsOutcomesAndMessage) {
  StudySample s;
  s.index = 123456789012L;
  s.ok = false;
  s.inputs = {154.6, -0.0, std::numeric_limits<double>::denorm_min(), 0.1 + 0.2};
  s.outputs = {std::nan("7"), INFINITY, 22.799312345678901, -1e-300};
  s.outcomes = {"limit_cycle", "", "refused"};
  s.message = "aero.stall.r10 = \"0.2\",\nnot admissible";
  const std::optional<StudySample> back = unpack_study_sample(pack_study_sample(s));
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->index, s.index);
  EXPECT_EQ(back->ok, s.ok);
  ASSERT_EQ(back->inputs.size(), s.inputs.size());
  ASSERT_EQ(back->outputs.size(), s.outputs.size());
  // Bits, not values: NaN's payload and the sign of zero must survive for the CSV to match.
  for (std::size_t j = 0; j < s.inputs.size(); ++j) EXPECT_EQ(bits(back->inputs[j]), bits(s.inputs[j])) << j;
  for (std::size_t k = 0; k < s.outputs.size(); ++k) EXPECT_EQ(bits(back->outputs[k]), bits(s.outputs[k])) << k;
  EXPECT_EQ(back->outcomes, s.outcomes);
  EXPECT_EQ(back->message, s.message);

  const StudySample empty;  // no inputs, outputs or outcomes at all
  const std::optional<StudySample> e = unpack_study_sample(pack_study_sample(empty));
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(e->inputs.empty() && e->outputs.empty() && e->outcomes.empty() && e->message.empty());
}

TEST(StudySamplePacking, CutOrPaddedBytesAreRefusedNotMisread) {
  StudySample s;
  s.index = 3;
  s.ok = true;
  s.inputs = {1.0, 2.0};
  s.outputs = {3.0};
  s.outcomes = {"decayed"};
  const std::string bytes = pack_study_sample(s);
  for (std::size_t n = 0; n < bytes.size(); ++n) EXPECT_FALSE(unpack_study_sample(bytes.substr(0, n))) << n;
  EXPECT_FALSE(unpack_study_sample(bytes + '\0'));
  std::string huge_count = bytes;  // the input count (after index and ok) far beyond the bytes
  huge_count[9 + 7] = '\x7f';
  EXPECT_FALSE(unpack_study_sample(huge_count));
}

class StudyMpiTest : public stallflutter::testing::CliRunnerTest {
 protected:
  StudyMpiTest() : CliRunnerTest("stallflutter_study_mpi_") {}

  void SetUp() override {
    CliRunnerTest::SetUp();
    if (!study_built_with_mpi()) GTEST_SKIP() << "stallflutter was built without MPI (libopenmpi-dev not found, or a sanitizer build)";
    if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun is not on the PATH";
  }

  // The shipped study with `samples` samples, its case given by its absolute path.
  fs::path study_with(int samples) const {
    std::string text = read_text(stallflutter::testing::shipped_case("study-stall-flutter.toml"));
    const auto replace = [&text](const std::string& from, const std::string& to) {
      const std::size_t at = text.find(from);
      ASSERT_NE(at, std::string::npos) << from;
      text.replace(at, from.size(), to);
    };
    replace("case = \"stall-flutter-lco.toml\"",
            "case = \"" + stallflutter::testing::shipped_case("stall-flutter-lco.toml") + "\"");
    replace("samples = 64", "samples = " + std::to_string(samples));
    const fs::path path = dir_ / "study.toml";
    std::ofstream(path) << text;
    return path;
  }

  // mpirun's arguments for R ranks of the binary (as root on CI, more ranks than cores here).
  static std::vector<std::string> mpirun(int ranks, const std::vector<std::string>& args) {
    std::vector<std::string> a = {"mpirun", "--oversubscribe", "--allow-run-as-root", "-n", std::to_string(ranks),
                                  STALLFLUTTER_CLI_PATH};
    a.insert(a.end(), args.begin(), args.end());
    return a;
  }

  // Runs a command line through the shell, bounded to 120 s so that a hang fails the test.
  stallflutter::testing::RunResult shell(const std::vector<std::string>& argv) const {
    std::string command = "timeout -k 5 120";
    for (const std::string& a : argv) command.append(" ").append(shell_quote(a));
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    command.append(" >").append(shell_quote(out.string())).append(" 2>").append(shell_quote(err.string()));
    const int status = std::system(command.c_str());
    stallflutter::testing::RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }

  static long lines_of(const fs::path& path) {
    const std::string text = read_text(path);
    return static_cast<long>(std::count(text.begin(), text.end(), '\n'));
  }
};

TEST_F(StudyMpiTest, TwoRanksWriteTheSameFileByteForByteAsOneAndTwoThreads) {
  const fs::path study = study_with(24);
  const fs::path one = dir_ / "one.csv", two = dir_ / "two.csv", ranks = dir_ / "ranks.csv";
  ASSERT_EQ(run({"study", study.string(), "--out", one.string(), "--threads", "1"}).exit_code, 0);
  ASSERT_EQ(run({"study", study.string(), "--out", two.string(), "--threads", "2"}).exit_code, 0);
  const auto r = shell(mpirun(2, {"study", study.string(), "--out", ranks.string(), "--threads", "1"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("24 samples, 0 refused"), std::string::npos) << r.out;  // one summary, rank 0's
  EXPECT_EQ(r.out.find("Study "), r.out.rfind("Study ")) << r.out;
  const std::string expected = read_text(one);
  EXPECT_EQ(lines_of(one), 2 + 24);  // the hash line, the header, a row per sample
  EXPECT_EQ(read_text(two), expected);
  EXPECT_EQ(read_text(ranks), expected);
  EXPECT_FALSE(fs::exists(ranks.string() + ".part"));

  // Three ranks of two threads each: more hands, the same bytes.
  const fs::path more = dir_ / "more.csv";
  ASSERT_EQ(shell(mpirun(3, {"study", study.string(), "--out", more.string(), "--threads", "2"})).exit_code, 0);
  EXPECT_EQ(read_text(more), expected);
}

TEST_F(StudyMpiTest, AStudyKilledUnderMpirunAndResumedWithoutItEndsWithTheUninterruptedFile) {
  const fs::path study = study_with(120);  // about 1.5 s on two ranks: long enough to be killed mid-way
  const fs::path out = dir_ / "samples.csv", part = dir_ / "samples.csv.part";
  std::vector<std::string> args = mpirun(2, {"study", study.string(), "--out", out.string(), "--threads", "1"});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawnp(&pid, "mpirun", &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  // SIGTERM once a few rows are on file: a run in mid-flight.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (lines_of(part) < 2 + 5 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  ASSERT_FALSE(fs::exists(out)) << "the study finished before it was killed: nothing was tested";
  ASSERT_TRUE(fs::exists(part));
  const long kept = lines_of(part) - 2;
  EXPECT_GE(kept, 5);
  EXPECT_LT(kept, 120);

  const auto resumed = run({"study", study.string(), "--out", out.string(), "--threads", "2", "--resume"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  const fs::path whole = dir_ / "whole.csv";
  ASSERT_EQ(run({"study", study.string(), "--out", whole.string(), "--threads", "2"}).exit_code, 0);
  EXPECT_EQ(read_text(out), read_text(whole));
  EXPECT_FALSE(fs::exists(part));
}

TEST_F(StudyMpiTest, ABadStudyEndsEveryRankWithRankZerosMessageAndLeavesNothing) {
  const fs::path study = study_with(8);
  std::ofstream(study, std::ios::app) << "\n[sampling.extra]\nbogus = 1\n";
  const fs::path out = dir_ / "samples.csv";
  const auto r = shell(mpirun(2, {"study", study.string(), "--out", out.string()}));
  EXPECT_EQ(r.exit_code, 2) << r.err;  // the command's exit code, through MPI_Abort
  EXPECT_NE(r.err.find("error: " + study.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sampling.extra"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out.string() + ".part"));
}

}  // namespace
}  // namespace stallflutter
