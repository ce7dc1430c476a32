#include "algorithms/summary.h"

#include <cmath>

#include "mdp/strings.h"

namespace bellman {
namespace {

std::string Number(double value) {
  return std::isnan(value) ? std::string("none") : StrFormat("%.3g", value);
}

}  // namespace

const char* TerminationName(Termination termination) {
  switch (termination) {
    case Termination::kNotRun:
      return "not-run";
    case Termination::kConverged:
      return "converged";
    case Termination::kIterationLimit:
      return "iteration-limit";
    case Termination::kFailed:
      return "failed";
  }
  return "unknown";
}

std::string Summary::BriefReport() const {
  std::string report = algorithm + ": " + message;
  // Policy gradient and TD have no Bellman residual of their own.
  if (!std::isnan(bellman_residual)) {
    report +=
        StrFormat("; Bellman residual %s", Number(bellman_residual).c_str());
  }
  if (!std::isnan(value_error_bound)) {
    report += StrFormat("; |V - V*| <= %s, policy loss <= %s",
                        Number(value_error_bound).c_str(),
                        Number(policy_loss_bound).c_str());
  }
  report += StrFormat("; %.3g s", seconds);
  return report;
}

std::string Summary::FullReport() const {
  std::string report;
  report += "algorithm          " + algorithm + "\n";
  report +=
      std::string("termination        ") + TerminationName(termination) + "\n";
  report += "message            " + message + "\n";
  report += StrFormat("iterations         %d\n", iterations);
  report += "last change        " + Number(last_change) + "\n";
  report += "Bellman residual   " + Number(bellman_residual) + "\n";
  report += "|V - V*| bound     " + Number(value_error_bound) + "\n";
  report += "policy loss bound  " + Number(policy_loss_bound) + "\n";
  report += StrFormat("seconds            %.6f\n", seconds);
  return report;
}

}  // namespace bellman
