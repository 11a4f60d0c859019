// `stallflutter study` (issue 14): the samples' file is the same, byte for byte, with one or two
// threads; a study killed (SIGTERM, then SIGKILL, mid-row too) and resumed ends with the file
// of an uninterrupted run; the summary is the statistics of the file's columns; bad study
// files are refused with the file, the key and the value.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

namespace {

using stallflutter::testing::read_text;
using stallflutter::testing::shipped_case;

class StudyCliTest : public stallflutter::testing::CliRunnerTest {
 protected:
  StudyCliTest() : CliRunnerTest("stallflutter_study_cli_test_") {}

  // The shipped study with `samples` samples, its case given by absolute path, in the temp dir.
  std::string study(int samples, const std::string& extra = "") const {
    std::string text = read_text(shipped_case("study-stall-flutter.toml"));
    text.replace(text.find("samples = 64"), 12, "samples = " + std::to_string(samples));
    text.replace(text.find("case = \"stall-flutter-lco.toml\""), 31, "case = \"" + shipped_case("stall-flutter-lco.toml") + "\"");
    const std::string path = (dir_ / "study.toml").string();
    std::ofstream(path) << text << extra;
    return path;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Starts the binary with `args` (output to /dev/null); returns its pid.
  static pid_t spawn(const std::vector<std::string>& args) {
    std::string cli = STALLFLUTTER_CLI_PATH;
    std::vector<std::string> copies = args;
    std::vector<char*> argv{cli.data()};
    for (std::string& a : copies) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, STDOUT_FILENO);
      ::dup2(devnull, STDERR_FILENO);
      ::execv(cli.c_str(), argv.data());
      ::_exit(98);
    }
    return pid;
  }
  // Waits (up to 120 s) until `file` holds at least `lines` lines.
  static bool wait_for_lines(const std::string& file, std::size_t lines) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < deadline) {
      const std::string text = read_text(file);
      if (static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) >= lines) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }
};

TEST_F(StudyCliTest, TheSamplesFileIsTheSameByteForByteWithOneOrTwoThreads) {
  const std::string s = study(10);
  ASSERT_EQ(run({"study", s, "--out", path("one.csv"), "--threads", "1"}).exit_code, 0);
  ASSERT_EQ(run({"study", s, "--out", path("two.csv"), "--threads", "2"}).exit_code, 0);
  const std::string one = read_text(path("one.csv")), two = read_text(path("two.csv"));
  EXPECT_EQ(one, two);
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 12);  // hash line, header, 10 samples
  EXPECT_EQ(one.rfind("# stallflutter study ", 0), 0u);
  EXPECT_FALSE(std::filesystem::exists(path("one.csv.part")));
}

TEST_F(StudyCliTest, AStudyKilledAndResumedEndsWithTheFileOfAnUninterruptedRun) {
  const std::string s = study(30);
  ASSERT_EQ(run({"study", s, "--out", path("whole.csv"), "--threads", "1"}).exit_code, 0);
  const std::string whole = read_text(path("whole.csv"));
  for (int signal_number : {SIGTERM, SIGKILL}) {
    const std::string out = path("resumed.csv"), part = out + ".part";
    std::filesystem::remove(out);
    const pid_t pid = spawn({"study", s, "--out", out, "--threads", "1"});
    ASSERT_TRUE(wait_for_lines(part, 6)) << "the study never wrote its rows";
    ::kill(pid, signal_number);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_FALSE(std::filesystem::exists(out)) << "signal " << signal_number;
    std::string partial = read_text(part);
    ASSERT_LT(partial.size(), whole.size());
    EXPECT_EQ(whole.compare(0, partial.size(), partial), 0) << "the killed file is not a prefix";
    if (signal_number == SIGKILL) {
      // A kill in the middle of a row: the resumed run drops the cut row and writes it again.
      partial.resize(partial.size() - 7);
      std::ofstream(part, std::ios::trunc) << partial;
    }
    const stallflutter::testing::RunResult r = run({"study", s, "--out", out, "--threads", "2", "--resume"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(read_text(out), whole) << "signal " << signal_number;
  }
}

TEST_F(StudyCliTest, TheSummaryIsTheStatisticsOfTheFilesColumns) {
  const std::string s = study(20);
  const nlohmann::json j = run_json({"study", s, "--out", path("s.csv")});
  EXPECT_EQ(j["samples"].get<int>(), 20);
  EXPECT_EQ(j["refused"].get<int>(), 0);
  // The mean and the median of the flutter speed column, computed here from the file.
  std::ifstream in(path("s.csv"));
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  std::vector<double> speeds;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::string cell;
    for (int k = 0; k < 6; ++k) std::getline(cells, cell, ',');  // sample, status, 3 inputs, flutter speed
    speeds.push_back(std::stod(cell));
  }
  ASSERT_EQ(speeds.size(), 20u);
  double mean = 0.0;
  for (double v : speeds) mean += v / 20.0;
  std::sort(speeds.begin(), speeds.end());
  const nlohmann::json& f = j["outputs"]["flutter_speed_m_s"];
  EXPECT_NEAR(f["mean"].get<double>(), mean, 1e-9 * mean);  // the file's 12 digits
  EXPECT_NEAR(f["q50"]["value"].get<double>(), 0.5 * (speeds[9] + speeds[10]), 1e-9 * mean);
  // The flutter speed rises with the torsion frequency: the strongest rank correlation.
  EXPECT_GT(f["sensitivity"]["structure.cantilever.torsion_frequency_rad_s"]["rank_correlation"].get<double>(), 0.9);
}

TEST_F(StudyCliTest, BadStudyFilesAreRefusedWithTheFileTheKeyAndTheValue) {
  run_failing({"study", study(4, "\n[extra]\nx = 1\n")}, 2, "unknown key 'extra'");
  const std::string s = study(4);
  std::string text = read_text(s);
  auto refused_with = [&](const std::string& from, const std::string& to, const std::string& message) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    std::ofstream(path("bad.toml")) << t;
    run_failing({"study", path("bad.toml")}, 2, message);
  };
  refused_with("standard_deviation = 4.6", "standard_deviation = -4.6",
               "bad.toml: inputs[1]: Distribution (normal): standard_deviation = -4.6 must be positive");
  refused_with("key = \"aero.stall.r10\"", "key = \"aero.stall.r99\"",
               "inputs[3].key = 'aero.stall.r99' is not a case key");
  refused_with("distribution = \"uniform\"", "distribution = \"cauchy\"", "inputs[3].distribution = 'cauchy' is not allowed");
  refused_with("method = \"latin_hypercube\"", "method = \"grid\"", "sampling.method = 'grid' is not allowed");
  std::ofstream(path("empty.toml")) << "case = \"" << shipped_case("stall-flutter-lco.toml") << "\"\n";
  run_failing({"study", path("empty.toml")}, 2, "empty.toml: inputs is empty");
  // A part file of another study is not resumed; an unfinished one is not overwritten.
  std::ofstream(path("s.csv.part")) << "# stallflutter study 0000000000000000\nsample\n";
  run_failing({"study", s, "--out", path("s.csv"), "--resume"}, 2, "is not from this study");
  run_failing({"study", s, "--out", path("s.csv")}, 2, "holds an unfinished run of a study: go on with --resume");
}

}  // namespace
