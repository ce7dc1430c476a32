#ifndef BELLMAN_ALGORITHMS_EVALUATION_METHODS_H_
#define BELLMAN_ALGORITHMS_EVALUATION_METHODS_H_

#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bellman/algorithms/learning/td.h"
#include "bellman/algorithms/learning/value_function.h"
#include "bellman/mdp/mdp.h"
#include "bellman/mdp/policy.h"

namespace bellman {

// Everything an evaluation method may read; each reads its part.
struct EvaluationInputs {
  FeatureSpec features;  // f(s; theta); exact evaluation has none
  // Batch methods: learn from the model's expected transitions under the
  // uniform nu instead of samples.
  bool expected = false;
  // Online TD's options; its sampling fields (seed, samples, nu, horizon) also
  // draw the batch methods' samples, and its gamma is every method's.
  OnlineTdOptions online;
  FittedTdOptions fitted;  // gamma and seed are taken from `online`
  LstdOptions lstd;        // gamma is taken from `online`
  // Called with a short line before each stage ("collecting samples..."),
  // for a progress display; empty: not called.
  std::function<void(const std::string& stage)> on_stage;
};

using EvaluationFunction = TdResult (*)(const Mdp& mdp,
                                        const StochasticPolicy& policy,
                                        const EvaluationInputs& inputs);

// One way to compute or learn V^pi.
struct EvaluationMethod {
  const char* name = nullptr;         // the --method value, kebab-case
  const char* description = nullptr;  // for --help
  EvaluationFunction run = nullptr;
  bool uses_features = false;   // learns f(s; theta) rather than computing V^pi
  bool draws_samples = false;   // learns from samples (unless `expected` below)
  bool takes_expected = false;  // can learn from the expected transitions
  bool linear_features = false;  // needs linear features
};

// Every evaluation method, the only list of them.
std::span<const EvaluationMethod> EvaluationMethods();
std::vector<std::string> EvaluationMethodNames();
// Throws InvalidInput naming the valid methods.
const EvaluationMethod& FindEvaluationMethod(std::string_view name);

// Whether `method` with these inputs draws samples.
inline bool DrawsSamples(const EvaluationMethod& method, bool expected) {
  return method.draws_samples && !(method.takes_expected && expected);
}

// Runs `method`. Throws InvalidInput for inputs it cannot take (non-linear
// features for a linear method included). A run that fails or diverges is a
// status in the summary; LSTD's singular matrix adds to the message which
// features would fit.
TdResult RunEvaluation(const EvaluationMethod& method, const Mdp& mdp,
                       const StochasticPolicy& policy,
                       const EvaluationInputs& inputs);

}  // namespace bellman

#endif  // BELLMAN_ALGORITHMS_EVALUATION_METHODS_H_
