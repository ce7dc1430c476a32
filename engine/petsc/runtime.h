#ifndef BELLMAN_ENGINE_PETSC_RUNTIME_H_
#define BELLMAN_ENGINE_PETSC_RUNTIME_H_

#include <petscsys.h>

#include <string>
#include <vector>

namespace bellman::petsc {

// PETSc, and MPI under it, for the lifetime of the object: started only when a
// command asks for the distributed engine, so that every other command runs
// without MPI (no MPI_Init). Once per process: MPI does not start twice. Under
// mpirun every process of the job makes one; without it the process is a job of
// one rank.
class Runtime {
 public:
  // `options` are PETSc options as on PETSc's own command lines ("-ksp_type
  // bcgs -pc_type jacobi"), read after those of the PETSC_OPTIONS
  // environment variable, so they win. PETSc's signal handlers stay off:
  // SIGINT and SIGTERM are the output writer's (tools/process/atomic_file.h).
  explicit Runtime(const std::string& options);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  // The PETSc options that nothing read (misspelt, or for a solver the run
  // does not use), as "-name value"; empty when every option was used.
  std::vector<std::string> UnusedOptions() const;

  // On every rank: `error` of the lowest rank whose `error` is not empty,
  // after "rank 3: " unless that is rank 0; empty when every `error` is.
  // Collective: every rank calls it at the same point.
  std::string FirstError(const std::string& error) const;
  // On every rank: the lowest rank other than 0 whose `text` differs from
  // rank 0's, else -1 (all agree). Collective.
  int FirstDisagreeingRank(const std::string& text) const;

  // Waits until every rank has come here.
  void Barrier() const;

  // Ends every process of the job with exit code `exit_code`: for a failure
  // on one rank that the others, waiting in a collective call, cannot learn
  // of. MPI_Abort kills the rest; mpirun reports it.
  [[noreturn]] void Abort(int exit_code) const;

 private:
  std::vector<std::string> arguments_;  // PETSc keeps pointers into these
  std::vector<char*> argv_;
  int rank_ = 0;
  int size_ = 1;
};

// Throws InvalidInput with PETSc's message when `code` is an error: "PETSc:
// Unknown type. ... Unable to find requested KSP type foo".
void Check(PetscErrorCode code);

}  // namespace bellman::petsc

#endif  // BELLMAN_ENGINE_PETSC_RUNTIME_H_
