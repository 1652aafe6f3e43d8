#include "mpi_executor.hpp"

#include <mpi.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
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

constexpr int kValuesPerRequest = 7;  // model, the four variables, the cutoff, the mode

std::vector<double> encode(const std::vector<RunRequest>& requests) {
  std::vector<double> flat;
  for (const RunRequest& r : requests) {
    flat.push_back(r.model);
    flat.insert(flat.end(), r.x.begin(), r.x.end());
    flat.push_back(r.cutoff);
    flat.push_back(static_cast<double>(r.mode));
  }
  return flat;
}

std::vector<RunRequest> decode(const std::vector<double>& flat) {
  std::vector<RunRequest> requests(flat.size() / kValuesPerRequest);
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const double* v = flat.data() + i * kValuesPerRequest;
    requests[i] = {static_cast<std::uint32_t>(v[0]), {v[1], v[2], v[3], v[4]}, v[5], static_cast<RunMode>(static_cast<int>(v[6]))};
  }
  return requests;
}

// This rank's share (i % size == rank), run and packed in index order.
std::vector<char> run_share(LocalRunner& local, const std::vector<RunRequest>& requests, int rank, int size) {
  std::vector<DesignEvaluation> mine;
  try {
    local.run(requests, static_cast<std::size_t>(rank), static_cast<std::size_t>(size), mine);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "absorber-opt: rank %d: %s\n", rank, e.what());  // std::cerr is muted on workers
    MPI_Abort(MPI_COMM_WORLD, 4);
  }
  std::vector<char> bytes;
  for (std::size_t i = static_cast<std::size_t>(rank); i < requests.size(); i += static_cast<std::size_t>(size)) pack(bytes, mine[i]);
  return bytes;
}

constexpr std::uint64_t kEndOfWork = UINT64_MAX;  // no batch has that many runs

}  // namespace

bool launched_by_mpirun() { return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE"); }

Session::Session(int* argc, char*** argv) {
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);  // MPI calls from the main thread only
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}
Session::~Session() { MPI_Finalize(); }

Executor::Executor(const SearchModels& models, const OptimizeOptions& options, int size)
    : local_(models, options), options_(options), models_(models), size_(size), runs_per_rank_(static_cast<std::size_t>(size), 0) {}
Executor::~Executor() { stop(); }

std::vector<DesignEvaluation> Executor::run(const std::vector<RunRequest>& requests) {
  std::uint64_t n = requests.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  std::vector<double> flat = encode(requests);
  MPI_Bcast(flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  const std::vector<char> bytes = run_share(local_, requests, 0, size_);
  int count = static_cast<int>(bytes.size());
  std::vector<int> counts(static_cast<std::size_t>(size_)), offsets(static_cast<std::size_t>(size_));
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  int total = 0;
  for (int r = 0; r < size_; ++r) {
    offsets[static_cast<std::size_t>(r)] = total;
    total += counts[static_cast<std::size_t>(r)];
  }
  std::vector<char> all(static_cast<std::size_t>(total));
  MPI_Gatherv(bytes.data(), count, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  for (int r = 0; r < size_; ++r)  // request i runs on rank i % size
    runs_per_rank_[static_cast<std::size_t>(r)] += static_cast<long>((requests.size() + static_cast<std::size_t>(size_ - 1 - r)) / static_cast<std::size_t>(size_));
  std::vector<DesignEvaluation> out(requests.size());
  const AbsorberDesign& base = models_.nominal->scenario().absorber.design;
  for (int r = 0; r < size_; ++r) {
    const char* p = all.data() + offsets[static_cast<std::size_t>(r)];
    for (std::size_t i = static_cast<std::size_t>(r); i < requests.size(); i += static_cast<std::size_t>(size_))
      out[i] = unpack(p, options_.bounds.to_design(requests[i].x, base));
  }
  return out;
}

void Executor::stop() {
  if (stopped_) return;
  stopped_ = true;
  std::uint64_t done = kEndOfWork;
  MPI_Bcast(&done, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
}

void serve(const SearchModels& models, const OptimizeOptions& options, int rank, int size) {
  LocalRunner local(models, options);
  for (;;) {
    std::uint64_t n = 0;
    MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    if (n == kEndOfWork) return;
    std::vector<double> flat(n * kValuesPerRequest);
    MPI_Bcast(flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
    const std::vector<char> bytes = run_share(local, decode(flat), rank, size);
    int count = static_cast<int>(bytes.size());
    MPI_Gather(&count, 1, MPI_INT, nullptr, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Gatherv(bytes.data(), count, MPI_CHAR, nullptr, nullptr, nullptr, MPI_CHAR, 0, MPI_COMM_WORLD);
  }
}

}  // namespace absorber::mpi
