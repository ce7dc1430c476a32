#ifndef BELLMAN_BELLMAN_H_
#define BELLMAN_BELLMAN_H_

// Every public header of Bellman's libraries, for a program that links
// Bellman::bellman: #include <bellman/bellman.h>. A program that links only
// some of the libraries (Bellman::planning, say) includes their headers one by
// one.
//
// Installed but left out here, being helpers of the library's own code rather
// than its interface: bellman/mdp/base/strings.h and
// bellman/mdp/base/read_file.h (message formatting, reading files),
// bellman/mdp/base/quoted_field.h (quoting file contents in messages),
// bellman/mdp/base/name_table.h (the names of enum values),
// bellman/mdp/huge_pages.h (transparent huge pages for big arrays),
// bellman/worlds/text_fields.h (the text formats' numbers and quotes),
// bellman/worlds/binary_io.h (the binary formats' bytes; its ByteSink comes
// with binary_format.h),
// bellman/algorithms/planning/backup.h (the inner loop of a Bellman backup),
// bellman/algorithms/planning/sweeps.h (the threaded sweeps over the model) and
// bellman/algorithms/planning/iteration_settings.h (the checks the Options
// structs share).
//
// Not installed, and not here: the distributed engine, bellman/engine/petsc/
// (built with BELLMAN_WITH_PETSC, for `bellman solve --engine petsc`), whose
// headers need PETSc's and MPI's.

// Errors, seeded random numbers, stopwatches.
#include "bellman/mdp/base/error.h"
#include "bellman/mdp/base/random.h"
#include "bellman/mdp/base/stopwatch.h"

// The model.
#include "bellman/mdp/analysis.h"
#include "bellman/mdp/csr_arrays.h"
#include "bellman/mdp/grid_layout.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/mdp_builder.h"
#include "bellman/mdp/policy.h"

// Worlds and model files.
#include "bellman/worlds/binary_format.h"
#include "bellman/worlds/cassandra_format.h"
#include "bellman/worlds/csv_format.h"
#include "bellman/worlds/frozen_lake.h"
#include "bellman/worlds/lake_sources.h"
#include "bellman/worlds/mdp_json.h"
#include "bellman/worlds/model_file.h"
#include "bellman/worlds/model_sources.h"
#include "bellman/worlds/parameters.h"
#include "bellman/worlds/petsc_binary.h"
#include "bellman/worlds/russell_norvig.h"
#include "bellman/worlds/world_registry.h"

// Linear programs and their solvers (a backend's own header only when the
// library was built with it; CreateLpSolver reaches every one by name).
#include "bellman/backends/lp_problem.h"
#include "bellman/backends/lp_registry.h"
#include "bellman/backends/lp_solver.h"
#ifdef BELLMAN_HAVE_GLPK
#include "bellman/backends/glpk_solver.h"
#endif
#ifdef BELLMAN_HAVE_CLP
#include "bellman/backends/clp_solver.h"
#endif

// Planning and evaluation of a known model.
#include "bellman/algorithms/planning/average_reward.h"
#include "bellman/algorithms/planning/finite_horizon.h"
#include "bellman/algorithms/planning/greedy.h"
#include "bellman/algorithms/planning/inexact_policy_iteration.h"
#include "bellman/algorithms/planning/planning.h"
#include "bellman/algorithms/planning/policy_evaluation.h"
#include "bellman/algorithms/planning/q_values.h"
#include "bellman/algorithms/planning/sampling.h"
#include "bellman/algorithms/planning/summary.h"
#include "bellman/algorithms/planning/threads.h"

// Linear programming: planning and inverse RL.
#include "bellman/algorithms/lp/irl.h"
#include "bellman/algorithms/lp/lp_planning.h"

// Learning from samples: TD, policy gradient, model-free control, and
// Monte-Carlo simulation of a policy.
#include "bellman/algorithms/learning/control.h"
#include "bellman/algorithms/learning/estimator_comparison.h"
#include "bellman/algorithms/learning/policy_gradient.h"
#include "bellman/algorithms/learning/simulation.h"
#include "bellman/algorithms/learning/td.h"
#include "bellman/algorithms/learning/value_function.h"

// The registries of planners and evaluation methods, and the course study.
#include "bellman/algorithms/evaluation_methods.h"
#include "bellman/algorithms/planners.h"
#include "bellman/algorithms/study.h"

#endif  // BELLMAN_BELLMAN_H_
