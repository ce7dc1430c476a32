#include "bellman/engine/petsc/runtime.h"

#include <cstdint>
#include <cstdlib>
#include <sstream>

#include "bellman/mdp/base/error.h"

namespace bellman::petsc {
namespace {

// PETSc's message of the error being returned: its default handler prints a
// traceback on every rank instead, which a one-line error cannot carry.
thread_local std::string last_error;

PetscErrorCode KeepMessage(MPI_Comm, int, const char*, const char*,
                           PetscErrorCode code, PetscErrorType type,
                           const char* message, void*) {
  if (type == PETSC_ERROR_INITIAL) last_error = message ? message : "";
  return code;
}

// FNV-1a: ranks compare a hash of their texts, not the texts.
uint64_t Fingerprint(const std::string& text) {
  uint64_t hash = 1469598103934665603ull;
  for (const unsigned char c : text) {
    hash = (hash ^ c) * 1099511628211ull;
  }
  return hash;
}

}  // namespace

void Check(PetscErrorCode code) {
  if (code == 0) return;
  std::string message = last_error;
  if (message.empty()) {
    const char* text = nullptr;
    PetscErrorMessage(code, &text, nullptr);
    message = text ? text : "error " + std::to_string(code);
  }
  last_error.clear();
  throw InvalidInput("PETSc: " + message);
}

Runtime::Runtime(const std::string& options) {
  arguments_.push_back("bellman");
  std::istringstream words(options);
  for (std::string word; words >> word;) arguments_.push_back(word);
  for (std::string& argument : arguments_) argv_.push_back(argument.data());
  argv_.push_back(nullptr);
  int argc = static_cast<int>(arguments_.size());
  char** argv = argv_.data();
  Check(PetscOptionsSetValue(nullptr, "-no_signal_handler", nullptr));
  Check(PetscInitialize(&argc, &argv, nullptr, nullptr));
  Check(PetscPushErrorHandler(KeepMessage, nullptr));
  Check(MPI_Comm_rank(PETSC_COMM_WORLD, &rank_));
  Check(MPI_Comm_size(PETSC_COMM_WORLD, &size_));
}

Runtime::~Runtime() {
  PetscPopErrorHandler();
  PetscFinalize();
}

std::vector<std::string> Runtime::UnusedOptions() const {
  PetscInt count = 0;
  char** names = nullptr;
  char** values = nullptr;
  Check(PetscOptionsLeftGet(nullptr, &count, &names, &values));
  std::vector<std::string> unused;
  for (PetscInt i = 0; i < count; ++i) {
    std::string option = std::string("-") + names[i];
    if (values[i] != nullptr) option += std::string(" ") + values[i];
    unused.push_back(option);
  }
  Check(PetscOptionsLeftRestore(nullptr, &count, &names, &values));
  return unused;
}

std::string Runtime::FirstError(const std::string& error) const {
  int failing = error.empty() ? size_ : rank_;
  Check(MPI_Allreduce(MPI_IN_PLACE, &failing, 1, MPI_INT, MPI_MIN,
                      PETSC_COMM_WORLD));
  if (failing == size_) return {};
  std::string message = rank_ == failing ? error : std::string();
  int length = static_cast<int>(message.size());
  Check(MPI_Bcast(&length, 1, MPI_INT, failing, PETSC_COMM_WORLD));
  message.resize(length);
  Check(MPI_Bcast(message.data(), length, MPI_CHAR, failing, PETSC_COMM_WORLD));
  return failing == 0 ? message
                      : "rank " + std::to_string(failing) + ": " + message;
}

int Runtime::FirstDisagreeingRank(const std::string& text) const {
  uint64_t first = Fingerprint(text);
  Check(MPI_Bcast(&first, 1, MPI_UINT64_T, 0, PETSC_COMM_WORLD));
  int disagreeing = Fingerprint(text) == first ? size_ : rank_;
  Check(MPI_Allreduce(MPI_IN_PLACE, &disagreeing, 1, MPI_INT, MPI_MIN,
                      PETSC_COMM_WORLD));
  return disagreeing == size_ ? -1 : disagreeing;
}

void Runtime::Barrier() const { Check(MPI_Barrier(PETSC_COMM_WORLD)); }

void Runtime::Abort(int exit_code) const {
  MPI_Abort(PETSC_COMM_WORLD, exit_code);
  std::exit(exit_code);
}

}  // namespace bellman::petsc
