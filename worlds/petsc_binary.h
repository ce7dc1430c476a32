#ifndef BELLMAN_WORLDS_PETSC_BINARY_H_
#define BELLMAN_WORLDS_PETSC_BINARY_H_

#include <optional>
#include <string>
#include <string_view>

#include "bellman/mdp/mdp.h"
#include "bellman/worlds/binary_io.h"
#include "bellman/worlds/model_file.h"

namespace bellman {

// An MDP as PETSc's own binary files, for exchange with PETSc programs
// (MatLoad, VecLoad, PetscBinaryRead in Python or MATLAB), written and read
// without PETSc. Three files with one stem:
//
//   lake.petsc   the sidecar, JSON (what --mdp names):
//                  {"format": "bellman-petsc", "version": 1,
//                   "states": 16, "actions": 4,
//                   "matrix": "lake.P", "rewards": "lake.r",
//                   "terminal": [15], "start": [[0, 1]],
//                   "discount": 0.9, "state_names": [...],
//                   "action_names": [...]}
//                "matrix" and "rewards" are paths relative to the sidecar's
//                folder (or absolute); "terminal" (default none), "start"
//                as (state, probability) pairs of its nonzero entries
//                (default all mass on state 0), "discount" and the names are
//                optional; any other key is an error.
//   lake.P       P as a PETSc Mat of S*A rows and S columns: row s*A + a is
//                P(.|s,a) (state-major: the rows of a state are adjacent, as
//                a distributed matrix splits them). A terminal state's rows
//                are empty, as in Mdp; a file from elsewhere may give them
//                their absorbing self-loop instead (probability 1).
//   lake.r       r(s,a), the expected reward, as a PETSc Vec of S*A entries
//                in the same order (0 for a terminal state).
//
// PETSc's binary format, as MatView and VecView write it with 32-bit
// PetscInt and real double PetscScalar (Debian's petsc-dev), every number
// big-endian:
//   Mat: int32 1211216 (MAT_FILE_CLASSID), int32 rows M, int32 columns N,
//        int32 nonzeros nz, int32[M] the length of each row, int32[nz]
//        column indices (from 0, row after row), double[nz] values.
//   Vec: int32 1211214 (VEC_FILE_CLASSID), int32 n, double[n] values.
// PETSc's .info file beside a matrix is neither written nor needed.
//
// Rewards per transition r(s,a,s') become their expectation r(s,a): a model
// read back pays r(s,a) on every outcome of (s, a), which gives the same
// values and policies.

// The three paths of the stem of `sidecar_path`, which must end in .petsc
// (any case): lake.petsc gives lake.P and lake.r. InvalidInput otherwise.
struct PetscPaths {
  std::string sidecar;
  std::string matrix;
  std::string rewards;
};
PetscPaths PetscPathsOf(const std::string& sidecar_path);

// The writers; the sidecar names `paths`' matrix and rewards by their file
// names (they are written beside it).
void WritePetscMatrix(const Mdp& mdp, const ByteSink& sink);
void WritePetscRewards(const Mdp& mdp, const ByteSink& sink);
std::string WritePetscSidecar(const Mdp& mdp, std::optional<double> discount,
                              const PetscPaths& paths);

// Reads the sidecar at `path` and the two files it names, through
// MdpBuilder's checks. Errors name the file and the place ("lake.P:
// truncated: the file ends at byte 1000, inside the column indices (bytes
// 272 to 1472)", "lake.P: row 9 (state 2, action 1): column 40 out of range
// [0, 16) (byte 620)"); sizes are checked against the files' sizes before
// anything is allocated.
ModelFile ReadPetscMdp(const std::string& path,
                       double row_sum_tolerance = 1e-9);
// The same from bytes in memory (tests, fuzzing); `source` names the
// sidecar, and the matrix and vector are called source.P and source.r in
// messages.
ModelFile ParsePetscMdp(std::string_view sidecar, std::string_view matrix,
                        std::string_view rewards, const std::string& source,
                        double row_sum_tolerance = 1e-9);

}  // namespace bellman

#endif  // BELLMAN_WORLDS_PETSC_BINARY_H_
