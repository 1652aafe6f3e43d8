#include "mpi_executor.hpp"

#include <mpi.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace absorber::mpi {

namespace {

// Each run's result as bytes: the numbers rank 0 needs to rebuild the evaluation (the design is
// rebuilt from its request, as LocalRunner does).
static_assert(std::is_trivially_copyable_v<Metrics>, "Metrics travels as bytes");
static_assert(std::is_trivially_copyable_v<ConstraintViolations>, "ConstraintViolations travels as bytes");

template <class T>
void put(std::vector<char>& b, const T& v) {
  const char* p = reinterpret_cast<const char*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}
template <class T>
T take(const char*& p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

void pack(std::vector<char>& b, const DesignEvaluation& e) {
  put(b, static_cast<std::int32_t>(e.status));
  put(b, e.objective);
  put(b, e.metrics);
  put(b, static_cast<std::uint8_t>(e.residual_exact));
  put(b, static_cast<std::int64_t>(e.rhs_evaluations));
  put(b, e.k22_N_m_per_rad);
  put(b, e.violations);
  put(b, static_cast<std::uint8_t>(e.feasible));
  put(b, static_cast<std::uint32_t>(e.reason.size()));
  b.insert(b.end(), e.reason.begin(), e.reason.end());
}

DesignEvaluation unpack(const char*& p, const AbsorberDesign& design) {
  DesignEvaluation e;
  e.design = design;
  e.status = static_cast<EvaluationStatus>(take<std::int32_t>(p));
  e.objective = take<double>(p);
  e.metrics = take<Metrics>(p);
  e.residual_exact = take<std::uint8_t>(p) != 0;
  e.rhs_evaluations = static_cast<long>(take<std::int64_t>(p));
  e.k22_N_m_per_rad = take<double>(p);
  e.violations = take<ConstraintViolations>(p);
  e.feasible = take<std::uint8_t>(p) != 0;
  const auto n = take<std::uint32_t>(p);
  e.reason.assign(p, n);
  p += n;
  return e;
}

// A request travels as its model, its design vector's length and values, the cutoff, the mode:
// 4 + length doubles (a batch of absorber-compare's searches in lockstep mixes families), the
// batch's size and its values' count broadcast before them.
std::vector<double> encode(const std::vector<RunRequest>& requests) {
  std::vector<double> flat;
  for (const RunRequest& r : requests) {
    flat.push_back(r.model);
    flat.push_back(static_cast<double>(r.x.size()));
    flat.insert(flat.end(), r.x.begin(), r.x.end());
    flat.push_back(r.cutoff);
    flat.push_back(static_cast<double>(r.mode));
  }
  return flat;
}

std::vector<RunRequest> decode(const std::vector<double>& flat, std::size_t count) {
  std::vector<RunRequest> requests(count);
  const double* v = flat.data();
  for (RunRequest& r : requests) {
    const auto width = static_cast<std::size_t>(v[1]);
    r = {static_cast<std::uint32_t>(v[0]), std::vector<double>(v + 2, v + 2 + width), v[2 + width], static_cast<RunMode>(static_cast<int>(v[3 + width]))};
    v += 4 + width;
  }
  return requests;
}

// The batch is handed out in chunks on request (guided self-scheduling: each chunk is
// ceil(remaining / (2 size)) runs), because the runs vary 5-50 fold (early stops) and a fixed
// split waits for the slowest rank at every batch. Each worker holds two chunks at a time, so it
// computes while rank 0, which works too, is busy with its own chunk; a worker's result for a
// chunk asks for its next one, and an empty chunk ends its batch. Which rank ran a request
// changes none of its numbers (results are placed by index).
constexpr std::uint64_t kEndOfWork = UINT64_MAX;  // no batch has that many runs
// A new context (a run-wide executor's next search or sweep): its description's length follows,
// then its bytes; the batches after it are that context's.
constexpr std::uint64_t kNewContext = UINT64_MAX - 1;
constexpr int kTagWork = 1, kTagResult = 2;
constexpr int kChunksAhead = 2;

std::size_t guided_chunk(std::size_t remaining, int size) {
  const std::size_t d = 2 * static_cast<std::size_t>(size);
  return std::max<std::size_t>(1, (remaining + d - 1) / d);
}

// A search's LocalRunner as a context's runs (absorber-opt's one context).
class RunnerRuns : public LocalRuns {
 public:
  RunnerRuns(const SearchModels& models, const OptimizeOptions& options) : runner_(models, options), models_(models), options_(options) {}
  void run(const std::vector<RunRequest>& requests, std::vector<DesignEvaluation>& out) override { runner_.run(requests, 0, 1, out); }
  AbsorberDesign design(const RunRequest& r) const override {
    return options_.bounds.to_design(r.x, models_.nominal->scenario().absorber.design);
  }

 private:
  LocalRunner runner_;
  const SearchModels& models_;
  const OptimizeOptions& options_;
};

// A worker's failure ends the job (std::cerr is muted on workers): mpirun names the rank.
[[noreturn]] void abort_job(int rank, const char* what) {
  std::fprintf(stderr, "%s: rank %d: %s\n", program_invocation_short_name, rank, what);
  MPI_Abort(MPI_COMM_WORLD, 4);
  std::abort();
}

// Requests [begin, end) run on this rank's threads, packed in index order.
std::vector<char> run_chunk(LocalRuns& local, const std::vector<RunRequest>& requests, std::size_t begin, std::size_t end, int rank) {
  const std::vector<RunRequest> chunk(requests.begin() + static_cast<std::ptrdiff_t>(begin), requests.begin() + static_cast<std::ptrdiff_t>(end));
  std::vector<DesignEvaluation> done;
  try {
    local.run(chunk, done);
  } catch (const std::exception& e) {
    abort_job(rank, e.what());
  }
  std::vector<char> bytes;
  for (const DesignEvaluation& e : done) pack(bytes, e);
  return bytes;
}

}  // namespace

bool launched_by_mpirun() { return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE"); }

Session::Session(int* argc, char*** argv) {
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);  // MPI calls from the main thread only
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}
Session::~Session() { MPI_Finalize(); }

void start(std::optional<Session>* session, int* argc, char*** argv) {
  if (!launched_by_mpirun()) return;
  session->emplace(argc, argv);
  if ((*session)->rank() != 0) {
    std::cout.setstate(std::ios::failbit);
    std::cerr.setstate(std::ios::failbit);
  }
}

namespace {

// Rank 0's side of one batch: broadcast, handed out in chunks, rank 0 running chunks too; each
// result placed by its index (its design rebuilt by `local`), runs counted per rank.
std::vector<DesignEvaluation> run_batch(LocalRuns& local, const std::vector<RunRequest>& requests, int size, std::vector<long>& runs_per_rank) {
  std::vector<double> flat = encode(requests);
  std::uint64_t header[2] = {requests.size(), flat.size()};  // the batch's size and values
  MPI_Bcast(header, 2, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  MPI_Bcast(flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  std::vector<DesignEvaluation> out(requests.size());
  const auto place = [&](const char* p, std::size_t begin, std::size_t end, int rank) {
    for (std::size_t i = begin; i < end; ++i) out[i] = unpack(p, local.design(requests[i]));
    runs_per_rank[static_cast<std::size_t>(rank)] += static_cast<long>(end - begin);
  };
  std::size_t next = 0;
  std::vector<int> held(static_cast<std::size_t>(size), 0);  // chunks a worker holds
  int finished = 0;                                            // workers sent their empty chunk
  const auto hand_out = [&](int w) {  // the next chunk to worker w, or its end of the batch
    std::uint64_t range[2] = {next, next};
    if (next < requests.size()) {
      range[1] = next + guided_chunk(requests.size() - next, size);
      next = range[1];
      ++held[static_cast<std::size_t>(w)];
    } else if (held[static_cast<std::size_t>(w)] > 0) {
      return;  // its end comes after its last result
    } else {
      ++finished;
    }
    MPI_Send(range, 2, MPI_UINT64_T, w, kTagWork, MPI_COMM_WORLD);
  };
  for (int k = 0; k < kChunksAhead; ++k)
    for (int w = 1; w < size; ++w)
      if (k == 0 || next < requests.size()) hand_out(w);
  const auto receive = [&](const MPI_Status& st) {  // a worker's result, then its next chunk
    int count = 0;
    MPI_Get_count(&st, MPI_CHAR, &count);
    std::vector<char> msg(static_cast<std::size_t>(count));
    MPI_Recv(msg.data(), count, MPI_CHAR, st.MPI_SOURCE, kTagResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    std::uint64_t range[2];
    std::memcpy(range, msg.data(), sizeof range);
    place(msg.data() + sizeof range, range[0], range[1], st.MPI_SOURCE);
    --held[static_cast<std::size_t>(st.MPI_SOURCE)];
    hand_out(st.MPI_SOURCE);
  };
  for (;;) {
    int flag = 1;
    MPI_Status st;
    while (MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &st), flag) receive(st);
    if (next < requests.size()) {  // rank 0's own chunk
      const std::size_t begin = next, end = next + guided_chunk(requests.size() - next, size);
      next = end;
      const std::vector<char> bytes = run_chunk(local, requests, begin, end, 0);
      place(bytes.data(), begin, end, 0);
    } else if (finished < size - 1) {
      MPI_Probe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &st);
      receive(st);
    } else {
      break;
    }
  }
  return out;
}

void release_workers() {
  std::uint64_t done[2] = {kEndOfWork, 0};
  MPI_Bcast(done, 2, MPI_UINT64_T, 0, MPI_COMM_WORLD);
}

// A worker's loop over contexts and batches until rank 0 ends the work.
void serve_batches(std::shared_ptr<LocalRuns> local, const ContextFactory& factory, int rank) {
  for (;;) {
    std::uint64_t header[2] = {0, 0};  // the batch's size and its values' count (or a new context)
    MPI_Bcast(header, 2, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    if (header[0] == kEndOfWork) return;
    if (header[0] == kNewContext) {
      std::string context(static_cast<std::size_t>(header[1]), '\0');
      MPI_Bcast(context.data(), static_cast<int>(context.size()), MPI_CHAR, 0, MPI_COMM_WORLD);
      local.reset();  // the last context's runs go before the next one's are built
      try {
        if (factory) local = factory(context);
      } catch (const std::exception& e) {
        abort_job(rank, e.what());
      }
      if (!local) abort_job(rank, "a new context without a way to build its runs");
      continue;
    }
    if (!local) abort_job(rank, "a batch before its context");
    std::vector<double> flat(static_cast<std::size_t>(header[1]));
    MPI_Bcast(flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
    const std::vector<RunRequest> requests = decode(flat, static_cast<std::size_t>(header[0]));
    std::vector<char> sending;  // the result in flight (its buffer lives until the send completes)
    MPI_Request pending = MPI_REQUEST_NULL;
    for (;;) {
      std::uint64_t range[2];
      MPI_Recv(range, 2, MPI_UINT64_T, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (range[0] == range[1]) break;
      std::vector<char> msg(sizeof range);
      std::memcpy(msg.data(), range, sizeof range);
      const std::vector<char> bytes = run_chunk(*local, requests, range[0], range[1], rank);
      msg.insert(msg.end(), bytes.begin(), bytes.end());
      MPI_Wait(&pending, MPI_STATUS_IGNORE);
      sending = std::move(msg);
      MPI_Isend(sending.data(), static_cast<int>(sending.size()), MPI_CHAR, 0, kTagResult, MPI_COMM_WORLD, &pending);
    }
    MPI_Wait(&pending, MPI_STATUS_IGNORE);
  }
}

}  // namespace

Executor::Executor(const SearchModels& models, const OptimizeOptions& options, int size)
    : local_(std::make_unique<RunnerRuns>(models, options)), size_(size), runs_per_rank_(static_cast<std::size_t>(size), 0) {}
Executor::~Executor() { stop(); }

std::vector<DesignEvaluation> Executor::run(const std::vector<RunRequest>& requests) {
  return run_batch(*local_, requests, size_, runs_per_rank_);
}

void Executor::stop() {
  if (stopped_) return;
  stopped_ = true;
  release_workers();
}

void serve(const SearchModels& models, const OptimizeOptions& options, int rank, int size) {
  (void)size;
  serve_batches(std::make_shared<RunnerRuns>(models, options), {}, rank);
}

// A context's executor: its batches while it is the open one.
class RunWideExecutor::Context : public RunExecutor {
 public:
  Context(RunWideExecutor& owner, std::shared_ptr<LocalRuns> local, long id) : owner_(owner), local_(std::move(local)), id_(id) {}
  std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) override {
    if (id_ != owner_.opened_ || owner_.stopped_) throw std::logic_error("mpi executor: a batch of a context no longer open");
    return run_batch(*local_, requests, owner_.size_, owner_.runs_per_rank_);
  }

 private:
  RunWideExecutor& owner_;
  std::shared_ptr<LocalRuns> local_;
  long id_;
};

RunWideExecutor::RunWideExecutor(int size) : size_(size), runs_per_rank_(static_cast<std::size_t>(size), 0) {}
RunWideExecutor::~RunWideExecutor() { stop(); }

std::shared_ptr<RunExecutor> RunWideExecutor::open(std::shared_ptr<LocalRuns> local, const std::string& context) {
  if (stopped_) throw std::logic_error("mpi executor: a context opened after the workers were released");
  std::uint64_t header[2] = {kNewContext, context.size()};
  MPI_Bcast(header, 2, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  std::string bytes = context;
  MPI_Bcast(bytes.data(), static_cast<int>(bytes.size()), MPI_CHAR, 0, MPI_COMM_WORLD);
  return std::make_shared<Context>(*this, std::move(local), ++opened_);
}

void RunWideExecutor::stop() {
  if (stopped_) return;
  stopped_ = true;
  release_workers();
}

void serve(const ContextFactory& factory, int rank) { serve_batches(nullptr, factory, rank); }

}  // namespace absorber::mpi
