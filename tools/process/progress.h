#ifndef BELLMAN_TOOLS_PROCESS_PROGRESS_H_
#define BELLMAN_TOOLS_PROCESS_PROGRESS_H_

#include <optional>
#include <string>
#include <vector>

#include "bellman/mdp/base/stopwatch.h"
#include "bellman/tools/process/atomic_file.h"

namespace bellman {

// Progress of a long run, for a person watching: one line on stderr rewritten
// in place, shown only when stderr is a terminal and the user did not ask for
// --quiet, so that logs, pipes and the JSON on stdout never see it. Updates
// are drawn at most 10 times a second; the line is cleared when the run ends,
// and by SIGINT, SIGTERM and SIGHUP (TerminalLineCleanup).
class ProgressLine {
 public:
  explicit ProgressLine(bool quiet);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  bool shown() const { return shown_; }
  // "what: done/total unit (p%), rate unit/s, detail, ~t left", the rate
  // since the last Show() (or the construction), or since the first update of
  // `what` when another count came before it in the stage; a total <= 0 is
  // unknown and leaves out the share and the time left.
  void Update(const std::string& what, double done, double total,
              const std::string& unit, const std::string& detail);
  // The same with a total that is an estimate, shown as "done/~total".
  void UpdateTowardEstimate(const std::string& what, double done,
                            double estimated_total, const std::string& unit,
                            const std::string& detail);
  // Replaces the line with `text` at once: a stage starting, whose count (if
  // any) starts now.
  void Show(const std::string& text);
  // Replaces the line with `text` and a newline (a finished stage).
  void Finish(const std::string& text);
  // Removes the line.
  void Clear();

 private:
  void Draw(const std::string& what, double done, double total, bool estimated,
            const std::string& unit, const std::string& detail);

  bool shown_;
  bool drawn_ = false;
  // Ctrl-C erases the line too.
  std::optional<TerminalLineCleanup> cleanup_;
  Stopwatch since_start_;
  double last_drawn_ = -1.0;
  void BeginStage();
  void SetDrawn(bool drawn);

  // When the stage began (construction, Show or Finish); what is being
  // counted, since when, and from how many.
  double stage_start_ = 0.0;
  std::string counted_;
  double count_start_ = 0.0;
  double done_at_start_ = 0.0;
};

// Clears the line of the progress line alive now, if one is drawn, so that a
// warning written to stderr starts a line of its own.
void ClearProgressForWarning();

// For runs that stop when a quantity shrinking about geometrically (value
// iteration's change, fitted TD's residual) falls below a tolerance: the
// iteration at which the trend of log(value) crosses log(tolerance). The trend
// is the least-squares line through the last tenth of the values seen (at
// least 8), not the line through the last two: one sweep's change can sit 2x
// off the trend, which swings a two-point estimate by most of the run from
// one sweep to the next, while a tenth averages the wobble and, unlike a
// longer window, still follows the contraction rate as it drifts. 0 while
// unknown: before two values, or while the trend does not fall. Infinite and
// NaN values are skipped.
class GeometricEstimate {
 public:
  explicit GeometricEstimate(double tolerance);
  double TotalIterations(int iteration, double value);

 private:
  // Sums from the first value on, so that the last tenth is a difference of
  // two and each call costs O(1): the current ones, and those after every
  // `stride_` values. The stride doubles whenever the checkpoints would pass
  // kMaxCheckpoints, so a run of any length keeps 33 kB, and the window starts
  // at most 1/512 of the run early. x and y count from the first value seen,
  // so that the sums stay small and a flat run sums to exactly 0.
  struct Sums {
    double x = 0.0, xx = 0.0, y = 0.0, xy = 0.0;
  };
  static constexpr size_t kMaxCheckpoints = 1024;
  double tolerance_;
  int first_iteration_ = 0;
  double first_log_value_ = 0.0;
  Sums total_;
  size_t count_ = 0;
  size_t stride_ = 1;
  std::vector<Sums> checkpoints_;
};

}  // namespace bellman

#endif  // BELLMAN_TOOLS_PROCESS_PROGRESS_H_
