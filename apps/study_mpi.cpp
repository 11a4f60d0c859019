// The study's MPI driver (apps/study_mpi.hpp). The only file that includes mpi.h; built with
// STALLFLUTTER_HAVE_MPI when CMake found MPI, as a stub that runs nothing across ranks
// otherwise.
#include "study_mpi.hpp"

#include <fmt/format.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "case_file.hpp"
#include "command_support.hpp"
#include "commands.hpp"
#include "study_file.hpp"

#ifdef STALLFLUTTER_HAVE_MPI
#include <mpi.h>
#endif

namespace stallflutter {
namespace {

// --- packing ------------------------------------------------------------------------------

template <class T>
void put(std::string& bytes, T value) {
  bytes.append(reinterpret_cast<const char*>(&value), sizeof value);
}

void put_text(std::string& bytes, const std::string& text) {
  put<std::uint64_t>(bytes, text.size());
  bytes += text;
}

// Reads what put and put_text wrote, in order; `ok` turns false at the first short read.
struct Unpacker {
  std::string_view bytes;
  std::size_t at = 0;
  bool ok = true;

  template <class T>
  T get() {
    T value{};
    if (!ok || bytes.size() - at < sizeof value) {
      ok = false;
      return value;
    }
    std::memcpy(&value, bytes.data() + at, sizeof value);
    at += sizeof value;
    return value;
  }
  std::string text() {
    const auto n = get<std::uint64_t>();
    if (!ok || bytes.size() - at < n) {
      ok = false;
      return {};
    }
    std::string t(bytes.substr(at, n));
    at += n;
    return t;
  }
  // A count of items of at least `item_size` bytes each, refused if the bytes cannot hold them.
  std::size_t count(std::size_t item_size) {
    const auto n = get<std::uint64_t>();
    if (ok && n > (bytes.size() - at) / item_size) ok = false;
    return ok ? static_cast<std::size_t>(n) : 0;
  }
};

}  // namespace

std::string pack_study_sample(const StudySample& s) {
  std::string b;
  put<std::int64_t>(b, s.index);
  put<std::uint8_t>(b, s.ok ? 1 : 0);
  for (const std::vector<double>* values : {&s.inputs, &s.outputs}) {
    put<std::uint64_t>(b, values->size());
    for (double v : *values) put<double>(b, v);
  }
  put<std::uint64_t>(b, s.outcomes.size());
  for (const std::string& o : s.outcomes) put_text(b, o);
  put_text(b, s.message);
  put<std::int32_t>(b, s.rejected_group);
  return b;
}

std::optional<StudySample> unpack_study_sample(std::string_view bytes) {
  Unpacker u{bytes};
  StudySample s;
  s.index = static_cast<long>(u.get<std::int64_t>());
  const auto ok = u.get<std::uint8_t>();
  s.ok = ok == 1;
  if (ok > 1) return std::nullopt;
  for (std::vector<double>* values : {&s.inputs, &s.outputs}) {
    values->resize(u.count(sizeof(double)));
    for (double& v : *values) v = u.get<double>();
  }
  s.outcomes.resize(u.count(sizeof(std::uint64_t)));
  for (std::string& o : s.outcomes) o = u.text();
  s.message = u.text();
  s.rejected_group = u.get<std::int32_t>();
  if (!u.ok || u.at != bytes.size()) return std::nullopt;
  return s;
}

bool launched_by_mpi_launcher() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

#ifndef STALLFLUTTER_HAVE_MPI

bool study_built_with_mpi() { return false; }

namespace {

// An environment variable as a number (-1 when unset or not a number).
long environment_number(const char* name) {
  const char* v = std::getenv(name);
  if (v == nullptr || *v == '\0') return -1;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  return *end == '\0' ? n : -1;
}

}  // namespace

struct StudyMpi::State {};

StudyMpi::StudyMpi() {
  const bool several = environment_number("OMPI_COMM_WORLD_SIZE") > 1 || environment_number("PMI_SIZE") > 1 ||
                       environment_number("PMIX_RANK") > 0 || environment_number("PMI_RANK") > 0;
  if (launched_by_mpi_launcher() && several) {
    throw UsageError(
        "study: launched by mpirun as one of several ranks, but this stallflutter was built without MPI (every rank "
        "would write the same file): run it without mpirun (--threads N), or rebuild with libopenmpi-dev installed");
  }
}
StudyMpi::~StudyMpi() = default;
bool StudyMpi::active() const { return false; }
int StudyMpi::rank() const { return 0; }
int StudyMpi::run_worker(const std::string&, int) { return kExitInternalError; }
StudySampleScheduler StudyMpi::coordinator(const std::string&, int) { return {}; }
void StudyMpi::finish() {}
void StudyMpi::abort(int exit_code) { std::exit(exit_code); }

#else  // STALLFLUTTER_HAVE_MPI

bool study_built_with_mpi() { return true; }

namespace {

// Messages: a worker asks (kRequest: how many indices it wants, its threads + 1 so that the
// next one is at hand when a sample finishes, and the study hash), returns a sample
// (kResult, which asks for one more index) or reports its failure (kError: exit code and
// text); rank 0 answers every kRequest and kResult with one kAssign (0 or more indices).
enum Tag : int { kRequest = 1, kResult = 2, kError = 3, kAssign = 4 };

// How long the main threads wait for a local sample to finish before they look for messages
// again: MPI's blocking calls spin, which on a machine with as many ranks as cores would take a
// core from the samples. A finished local sample wakes them at once; a message waits up to
// this, which costs no worker time since every worker holds one index more than its threads
// (a sample takes tens of milliseconds). Each wake costs an MPI progress call and a context
// switch: bench/study_scaling.sh measured 2 ranks at +5.6 % over 2 threads with 1 ms, +3.4 % with
// 10 ms.
constexpr std::chrono::microseconds kIdleWait{10000};

struct Message {
  int source = 0;
  int tag = 0;
  std::string bytes;
};

void send(int destination, Tag tag, const std::string& bytes) {
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, destination, tag, MPI_COMM_WORLD);
}

// The next message from `source` (MPI_ANY_SOURCE: anyone), if one has arrived.
std::optional<Message> try_receive(int source) {
  int flag = 0;
  MPI_Status status;
  MPI_Iprobe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
  if (flag == 0) return std::nullopt;
  int size = 0;
  MPI_Get_count(&status, MPI_BYTE, &size);
  Message m{status.MPI_SOURCE, status.MPI_TAG, std::string(static_cast<std::size_t>(size), '\0')};
  MPI_Recv(m.bytes.data(), size, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return m;
}

// A few threads of this rank evaluating the indices submitted to them; the main thread takes
// the finished samples. An exception from evaluate is rethrown by take_finished.
class LocalSlots {
 public:
  LocalSlots(int threads, std::function<StudySample(long)> evaluate) : evaluate_(std::move(evaluate)) {
    for (int t = 0; t < threads; ++t) pool_.emplace_back([this] { work(); });
  }
  ~LocalSlots() {
    {
      const std::lock_guard lock(mutex_);
      closing_ = true;
    }
    wake_.notify_all();
  }  // the pool's jthreads join here, after their sample under way
  LocalSlots(const LocalSlots&) = delete;
  LocalSlots& operator=(const LocalSlots&) = delete;

  // Threads with nothing to do.
  [[nodiscard]] int idle() const {
    const std::lock_guard lock(mutex_);
    return static_cast<int>(pool_.size()) - static_cast<int>(queued_.size()) - running_;
  }
  // Submitted and not yet taken back.
  [[nodiscard]] std::size_t unfinished() const {
    const std::lock_guard lock(mutex_);
    return queued_.size() + static_cast<std::size_t>(running_) + finished_.size();
  }
  void submit(long index) {
    {
      const std::lock_guard lock(mutex_);
      queued_.push_back(index);
    }
    wake_.notify_one();
  }
  std::vector<StudySample> take_finished() {
    const std::lock_guard lock(mutex_);
    if (failure_) std::rethrow_exception(failure_);
    std::vector<StudySample> out(std::make_move_iterator(finished_.begin()), std::make_move_iterator(finished_.end()));
    finished_.clear();
    return out;
  }
  // Waits until a sample has finished, or `timeout`.
  void wait(std::chrono::microseconds timeout) {
    std::unique_lock lock(mutex_);
    done_.wait_for(lock, timeout, [&] { return !finished_.empty() || failure_; });
  }

 private:
  void work() {
    std::unique_lock lock(mutex_);
    while (true) {
      wake_.wait(lock, [&] { return closing_ || !queued_.empty(); });
      if (closing_) return;
      const long index = queued_.front();
      queued_.pop_front();
      ++running_;
      lock.unlock();
      std::optional<StudySample> s;
      std::exception_ptr failure;
      try {
        s = evaluate_(index);
      } catch (...) {
        failure = std::current_exception();
      }
      lock.lock();
      --running_;
      if (s) finished_.push_back(std::move(*s));
      if (failure && !failure_) failure_ = failure;
      done_.notify_all();
    }
  }

  std::function<StudySample(long)> evaluate_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::deque<long> queued_;
  std::vector<StudySample> finished_;
  int running_ = 0;
  bool closing_ = false;
  std::exception_ptr failure_;
  std::vector<std::jthread> pool_;  // last: joined first, while the rest still exists
};

// The exit code and the sentence run_reporting_failures would give the exception.
std::pair<int, std::string> failure_of(const std::exception_ptr& failure) {
  try {
    std::rethrow_exception(failure);
  } catch (const CaseError& e) {
    return {kExitBadInput, e.what()};
  } catch (const UsageError& e) {
    return {kExitBadInput, e.what()};
  } catch (const OutputError& e) {
    return {kExitBadInput, e.what()};
  } catch (const SolverFailure& e) {
    return {kExitSolverFailed, e.what()};
  } catch (const std::exception& e) {
    return {kExitInternalError, fmt::format("internal error: {}", e.what())};
  } catch (...) {
    return {kExitInternalError, "internal error: unknown exception"};
  }
}

std::string assignment(const std::vector<long>& indices) {
  std::string b;
  for (long i : indices) put<std::int64_t>(b, i);
  return b;
}

}  // namespace

struct StudyMpi::State {
  bool initialised = false;
  int rank = 0, size = 1;
  // Rank 0's view of each worker: whether its first request has come, the indices it holds.
  std::vector<bool> asked;
  std::vector<long> holding;
  std::string hash;
  int threads = 1;

  // Handles one worker message on rank 0: answers it with indices from `take` and hands a
  // returned sample to `hand_back`. Throws a worker's error, or on a message out of protocol.
  void handle(const Message& m, const std::function<std::optional<long>()>& take,
              const std::function<void(StudySample)>& hand_back) {
    const auto w = static_cast<std::size_t>(m.source);
    Unpacker u{m.bytes};
    if (m.tag == kError) {
      const auto code = u.get<std::int32_t>();
      const std::string text = fmt::format("rank {}: {}", m.source, u.text());
      if (code == kExitBadInput) throw UsageError(text);
      if (code == kExitSolverFailed) throw SolverFailure(text);
      throw std::runtime_error(text);
    }
    std::vector<long> given;
    if (m.tag == kRequest && !asked[w]) {
      const auto wanted = u.get<std::int32_t>();
      const std::string worker_hash = u.text();
      if (!u.ok || worker_hash != hash) {
        throw UsageError(fmt::format("rank {} read another study (hash {}, rank 0's {}): every rank must see the same "
                                     "study file and case",
                                     m.source, worker_hash, hash));
      }
      asked[w] = true;
      for (int k = 0; k < wanted; ++k) {
        if (const std::optional<long> i = take()) given.push_back(*i);
      }
    } else if (m.tag == kResult && holding[w] > 0) {
      std::optional<StudySample> s = unpack_study_sample(m.bytes);
      if (!s) throw std::runtime_error(fmt::format("rank {} sent a sample that does not unpack", m.source));
      --holding[w];
      if (const std::optional<long> i = take()) given.push_back(*i);
      holding[w] += static_cast<long>(given.size());
      send(m.source, kAssign, assignment(given));  // the worker goes on while this one is written
      hand_back(std::move(*s));
      return;
    } else {
      throw std::runtime_error(fmt::format("rank {} sent message {} out of turn", m.source, m.tag));
    }
    holding[w] += static_cast<long>(given.size());
    send(m.source, kAssign, assignment(given));
  }

  [[nodiscard]] bool workers_hold_samples() const {
    for (long h : holding) {
      if (h > 0) return true;
    }
    return false;
  }
};

StudyMpi::StudyMpi() : state_(std::make_unique<State>()) {
  if (!launched_by_mpi_launcher()) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  state_->initialised = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &state_->rank);
  MPI_Comm_size(MPI_COMM_WORLD, &state_->size);
  state_->asked.assign(static_cast<std::size_t>(state_->size), true);
  for (std::size_t w = 1; w < state_->asked.size(); ++w) state_->asked[w] = false;
  state_->holding.assign(static_cast<std::size_t>(state_->size), 0);
}

StudyMpi::~StudyMpi() {
  if (state_->initialised) MPI_Finalize();
}

bool StudyMpi::active() const { return state_->initialised && state_->size > 1; }
int StudyMpi::rank() const { return state_->rank; }

int StudyMpi::run_worker(const std::string& study_path, int threads) {
  try {
    const StudyDefinition study = load_study(study_path);
    const SampleInputs inputs = study.sample_inputs();
    const SampleDesign design(inputs.dimension(), study.sampling);
    if (!design.usable()) throw UsageError(fmt::format("{}: {}", study_path, design.message()));
    const StudyCaseBuilder build = study_case_builder(study);
    const int slots = threads > 0 ? threads : 1;
    LocalSlots local(slots, [&](long i) { return evaluate_study_sample(i, design, inputs, build, study.analyses); });
    std::string request;
    put<std::int32_t>(request, slots + 1);
    put_text(request, study.hash);
    send(0, kRequest, request);
    int awaiting = 1;  // answers due from rank 0
    while (true) {
      bool progressed = false;
      for (const StudySample& s : local.take_finished()) {
        send(0, kResult, pack_study_sample(s));
        ++awaiting;
        progressed = true;
      }
      while (std::optional<Message> m = try_receive(0)) {
        if (m->tag != kAssign || m->bytes.size() % sizeof(std::int64_t) != 0) {
          throw std::runtime_error(fmt::format("rank 0 sent message {} out of turn", m->tag));
        }
        Unpacker u{m->bytes};
        while (u.at < m->bytes.size()) local.submit(static_cast<long>(u.get<std::int64_t>()));
        --awaiting;
        progressed = true;
      }
      if (awaiting == 0 && local.unfinished() == 0) return kExitOk;
      if (!progressed) local.wait(kIdleWait);
    }
  } catch (...) {
    const auto [code, text] = failure_of(std::current_exception());
    std::string error;
    put<std::int32_t>(error, code);
    put_text(error, text);
    send(0, kError, error);
    // Rank 0 prints the reason and aborts every rank.
    while (true) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

StudySampleScheduler StudyMpi::coordinator(const std::string& study_hash, int threads) {
  state_->hash = study_hash;
  state_->threads = threads > 0 ? threads : 1;
  return [this](const std::vector<long>& indices, const std::function<StudySample(long)>& evaluate,
                const std::function<bool(StudySample)>& completed) {
    State& st = *state_;
    std::size_t next = 0;
    bool more = true;  // completed has not asked to stop
    const auto take = [&]() -> std::optional<long> {
      if (!more || next >= indices.size()) return std::nullopt;
      return indices[next++];
    };
    const auto hand_back = [&](StudySample s) { more = completed(std::move(s)) && more; };
    LocalSlots local(st.threads, evaluate);
    while (true) {
      bool progressed = false;
      for (StudySample& s : local.take_finished()) {
        hand_back(std::move(s));
        progressed = true;
      }
      while (local.idle() > 0) {
        const std::optional<long> i = take();
        if (!i) break;
        local.submit(*i);
      }
      while (std::optional<Message> m = try_receive(MPI_ANY_SOURCE)) {
        st.handle(*m, take, hand_back);
        progressed = true;
      }
      const bool none_left = !more || next >= indices.size();
      if (none_left && local.unfinished() == 0 && !st.workers_hold_samples()) return;
      if (!progressed) local.wait(kIdleWait);
    }
  };
}

void StudyMpi::finish() {
  State& st = *state_;
  const auto nothing = []() -> std::optional<long> { return std::nullopt; };
  const auto unexpected = [](StudySample) { throw std::runtime_error("a sample came back after the study ended"); };
  for (std::size_t w = 1; w < st.asked.size(); ++w) {
    while (!st.asked[w]) {
      if (std::optional<Message> m = try_receive(MPI_ANY_SOURCE)) {
        st.handle(*m, nothing, unexpected);
      } else {
        std::this_thread::sleep_for(kIdleWait);
      }
    }
  }
}

void StudyMpi::abort(int exit_code) {
  MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::exit(exit_code);  // MPI_Abort does not return; this is for the compiler
}

#endif  // STALLFLUTTER_HAVE_MPI

}  // namespace stallflutter
