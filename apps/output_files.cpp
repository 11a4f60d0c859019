#include "output_files.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <ostream>
#include <string>
#include <system_error>
#include <utility>

namespace stallflutter {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void cannot_write(const fs::path& path, const std::string& reason) {
  throw OutputError(fmt::format("cannot write '{}': {}", path.string(), reason));
}

std::string errno_text(int error, const char* fallback) {
  return error != 0 ? std::string(std::strerror(error)) : std::string(fallback);
}

// The temporaries open now, for the signal handler: fixed storage and lock-free flags, since
// a handler may touch nothing else. A slot is claimed (claimed), filled, then published
// (ready); the handler unlinks the published ones.
constexpr std::size_t kTemporarySlots = 16;
constexpr std::size_t kTemporaryPathBytes = 4096;
struct TemporarySlot {
  std::atomic<bool> claimed{false};
  std::atomic<bool> ready{false};
  char path[kTemporaryPathBytes] = {};
};
TemporarySlot g_temporaries[kTemporarySlots];
static_assert(std::atomic<bool>::is_always_lock_free);

// Publishes `path` for the handler; -1 if it cannot (no slot, path too long): the temporary is
// then still removed on every normal exit path, only not on a signal.
int publish_temporary(const std::string& path) {
  if (path.size() + 1 > kTemporaryPathBytes) return -1;
  for (std::size_t i = 0; i < kTemporarySlots; ++i) {
    bool expected = false;
    if (g_temporaries[i].claimed.compare_exchange_strong(expected, true)) {
      std::memcpy(g_temporaries[i].path, path.c_str(), path.size() + 1);
      g_temporaries[i].ready.store(true);
      return static_cast<int>(i);
    }
  }
  return -1;
}

void withdraw_temporary(int slot) {
  if (slot < 0) return;
  g_temporaries[slot].ready.store(false);
  g_temporaries[slot].claimed.store(false);
}

void write_text(const char* text) {
  std::size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<std::size_t>(n);
  }
}

extern "C" void remove_temporaries_and_exit(int signal_number) {
  bool removed = false;
  for (TemporarySlot& slot : g_temporaries) {
    if (slot.ready.load()) removed = ::unlink(slot.path) == 0 || removed;
  }
  const char* name = signal_number == SIGINT    ? "SIGINT"
                     : signal_number == SIGTERM ? "SIGTERM"
                     : signal_number == SIGHUP  ? "SIGHUP"
                                                : "SIGXFSZ (the file size limit)";
  write_text("stallflutter: stopped by ");
  write_text(name);
  write_text(removed ? "; the unfinished output file was removed\n" : "\n");
  ::_exit(128 + signal_number);
}

// Removes the temporary file unless released: every exit path but success cleans up.
class TemporaryFile {
 public:
  explicit TemporaryFile(fs::path path) : path_(std::move(path)), slot_(publish_temporary(path_.string())) {}
  ~TemporaryFile() {
    if (!path_.empty()) {
      std::error_code ignored;
      fs::remove(path_, ignored);
    }
    withdraw_temporary(slot_);
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }
  void release() { path_.clear(); }

 private:
  fs::path path_;
  int slot_;
};

bool is_standard_output(const fs::path& path) { return path == "-"; }

// Where a result named `-` goes: std::cout, unless the reports were sent to standard error, in
// which case this keeps standard output's own buffer.
std::ostream* g_standard_output = &std::cout;

// Follows symbolic links to what they name (a dangling link names a file to be created).
fs::path resolve_links(const fs::path& path) {
  fs::path p = path;
  std::error_code ec;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    if (hops == 40) cannot_write(path, "too many levels of symbolic links");
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) cannot_write(path, ec.message());
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  return p;
}

// A device, FIFO or socket: written in place, never replaced.
bool is_stream(const fs::path& resolved) {
  std::error_code ec;
  const fs::file_status st = fs::status(resolved, ec);
  return fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st);
}

void write_stream(const fs::path& path, std::ostream& out, const std::function<void(std::ostream&)>& write) {
  write(out);
  out.flush();
  if (!out) cannot_write(path, errno_text(errno, "write error"));
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  if (path.empty()) cannot_write(path, "the path is empty");
  errno = 0;
  if (is_standard_output(path)) {
    write_stream("standard output", *g_standard_output, write);
    return;
  }
  const fs::path target = resolve_links(path);
  if (is_stream(target)) {
    std::ofstream out(target, std::ios::binary);
    if (!out) cannot_write(path, errno_text(errno, "cannot open it"));
    write_stream(path, out, write);
    return;
  }
  produce_file_atomically(path, [&](const fs::path& temporary) {
    errno = 0;
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      cannot_write(path, fmt::format("cannot create the temporary file '{}' beside it ({})", temporary.string(),
                                     errno_text(errno, "unknown reason")));
    }
    write(out);
    out.flush();
    if (!out) cannot_write(path, errno_text(errno, "write error"));
    out.close();
    if (!out) cannot_write(path, errno_text(errno, "write error on close"));
  });
}

void produce_file_atomically(const fs::path& path, const std::function<void(const fs::path& temporary)>& produce) {
  if (path.empty()) cannot_write(path, "the path is empty");
  const std::string suffix = ".tmp-" + std::to_string(::getpid());
  const fs::path target = is_standard_output(path) ? path : resolve_links(path);
  if (is_standard_output(path) || is_stream(target)) {
    // Produced in the system's temporary directory, then copied: a device is never replaced.
    TemporaryFile temporary(fs::temp_directory_path() / ("stallflutter-output" + suffix));
    produce(temporary.path());
    write_file_atomically(path, [&](std::ostream& out) {
      std::ifstream in(temporary.path(), std::ios::binary);
      if (!in) cannot_write(path, fmt::format("cannot read back '{}'", temporary.path().string()));
      out << in.rdbuf();
    });
    return;
  }
  // Beside the target: rename() is atomic only within one file system.
  TemporaryFile temporary(fs::path(target.string() + suffix));
  produce(temporary.path());
  std::error_code ec;
  fs::rename(temporary.path(), target, ec);
  if (ec) cannot_write(path, ec.message());
  temporary.release();
}

void check_output_directory(const fs::path& path) {
  if (path.empty()) cannot_write(path, "the path is empty");
  if (is_standard_output(path)) return;
  const fs::path target = resolve_links(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) cannot_write(path, "it is a directory");
  if (is_stream(target)) return;
  const fs::path directory = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(directory, ec)) {
    cannot_write(path, fmt::format("directory '{}' does not exist", directory.string()));
  }
}

namespace {

// The same file, whether or not it exists yet: by device and inode when both exist, else by
// their resolved absolute paths.
bool same_file_on_disk(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  const fs::path ra = resolve_links(a), rb = resolve_links(b);
  if (fs::exists(ra, ec) && fs::exists(rb, ec)) return fs::equivalent(ra, rb, ec) && !ec;
  return fs::weakly_canonical(ra, ec) == fs::weakly_canonical(rb, ec);
}

bool may_replace(const NamedPath& output) {
  return !output.path.empty() && !is_standard_output(output.path) && !is_stream(resolve_links(output.path));
}

bool same_file_on_disk(const fs::path& a, const fs::path& b);

}  // namespace

void check_distinct_files(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& out = outputs[i];
    if (is_standard_output(out.path)) {
      for (std::size_t j = 0; j < i; ++j) {
        if (is_standard_output(outputs[j].path)) {
          throw OutputError(fmt::format("{} and {} are both '-': standard output can carry one file",
                                        outputs[j].option, out.option));
        }
      }
      continue;
    }
    if (!may_replace(out)) continue;
    for (const NamedPath& in : inputs) {
      if (!in.path.empty() && !is_standard_output(in.path) && same_file_on_disk(out.path, in.path)) {
        throw OutputError(fmt::format("{} '{}' is the same file as the input {} '{}': writing it would destroy the input",
                                      out.option, out.path.string(), in.option, in.path.string()));
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (may_replace(outputs[j]) && same_file_on_disk(out.path, outputs[j].path)) {
        throw OutputError(fmt::format("{} '{}' and {} '{}' are the same file: one result would overwrite the other",
                                      outputs[j].option, outputs[j].path.string(), out.option, out.path.string()));
      }
    }
  }
}

void send_reports_to_standard_error() {
  if (g_standard_output != &std::cout) return;
  static std::ostream standard_output(std::cout.rdbuf());
  g_standard_output = &standard_output;
  std::cout.flush();
  std::cout.rdbuf(std::cerr.rdbuf());
}

void install_interrupt_cleanup() {
  struct sigaction action {};
  action.sa_handler = remove_temporaries_and_exit;
  sigemptyset(&action.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGXFSZ}) sigaddset(&action.sa_mask, s);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGXFSZ}) ::sigaction(s, &action, nullptr);
}

void append_history_fields(std::string& line, const HistoryRow& r) {
  // "+ 0.0" turns a negative zero into 0: "-0" is a valid number but looks like a sign bug.
  auto z = [](double v) { return v + 0.0; };
  fmt::format_to(std::back_inserter(line),
                 "{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},"
                 "{:.12g},{:.12g},{:.12g}",
                 z(r.t_s), z(r.tau), z(r.q1), z(r.q2), z(r.q1_rate_per_s), z(r.q2_rate_per_s), z(r.h_m),
                 z(r.theta_deg), z(r.alpha_deg), z(r.cl), z(r.cm), z(r.cl2), z(r.cm2));
}

void write_history_csv(std::ostream& out, const std::vector<HistoryRow>& history) {
  out << kHistoryCsvHeader << '\n';
  std::string line;
  for (const HistoryRow& r : history) {
    line.clear();
    append_history_fields(line, r);
    line += '\n';
    out.write(line.data(), static_cast<std::streamsize>(line.size()));
  }
}

}  // namespace stallflutter
