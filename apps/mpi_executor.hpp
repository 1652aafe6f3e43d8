#pragma once
// The MPI batch executor of absorber-opt and absorber-compare, built when CMake finds MPI. Under mpirun,
// rank 0 runs the search and writes every file; each batch's runs are broadcast and handed out in
// chunks on request (guided: ceil(remaining / (2 size)) runs, two held by each worker at a time),
// every rank (rank 0 too) running its chunks on its OpenMP threads (LocalRunner); the results are
// placed by request index on rank 0: the same numbers as a threaded run, whichever rank ran them.
// A failed simulation comes back as a failed evaluation (counted as ever); a rank that dies ends
// the job through Open MPI's fatal error handler (mpirun names the rank), never a hang.
#include <memory>
#include <optional>
#include <vector>

#include <string>

#include "absorber/search/executor.hpp"
#include "absorber/search/shared_executor.hpp"

namespace absorber::mpi {

// Whether this process was started by mpirun (Open MPI or a PMI launcher): only then is MPI initialised.
bool launched_by_mpirun();

// MPI_Init_thread on construction, MPI_Finalize on destruction.
class Session {
 public:
  Session(int* argc, char*** argv);
  ~Session();
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

// A program's start under mpirun: the session (none when not launched by mpirun), and only rank 0
// speaks (a worker's own failure goes to stderr through MPI_Abort).
void start(std::optional<Session>* session, int* argc, char*** argv);

// Rank 0's executor of one search's models and options (absorber-opt); stop() (also on
// destruction) releases the workers.
class Executor : public RunExecutor {
 public:
  Executor(const SearchModels& models, const OptimizeOptions& options, int size);
  ~Executor() override;
  std::vector<DesignEvaluation> run(const std::vector<RunRequest>& requests) override;
  void stop();
  // How many runs each rank made so far.
  const std::vector<long>& runs_per_rank() const { return runs_per_rank_; }

 private:
  std::unique_ptr<LocalRuns> local_;
  int size_;
  std::vector<long> runs_per_rank_;
  bool stopped_ = false;
};

// A worker rank's loop: runs its share of each batch until rank 0 stops.
void serve(const SearchModels& models, const OptimizeOptions& options, int rank, int size);

// Rank 0's run-wide executor (absorber-compare: every search and sweep of the study). Each
// open() broadcasts the context's description, from which every worker builds the same runs
// (serve()'s factory); the batches are then handed out as Executor's are. stop() (also on
// destruction) releases the workers.
class RunWideExecutor : public SharedExecutor {
 public:
  explicit RunWideExecutor(int size);
  ~RunWideExecutor() override;
  std::shared_ptr<RunExecutor> open(std::shared_ptr<LocalRuns> local, const std::string& context) override;
  void stop();
  const std::vector<long>& runs_per_rank() const { return runs_per_rank_; }

 private:
  class Context;
  int size_;
  std::vector<long> runs_per_rank_;
  long opened_ = 0;  // the open context's number
  bool stopped_ = false;
};

// A worker rank's loop under a run-wide executor: each context's runs built by `factory` from
// its description, its share of each batch run, until rank 0 stops.
void serve(const ContextFactory& factory, int rank);

}  // namespace absorber::mpi
