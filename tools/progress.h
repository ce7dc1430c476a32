#ifndef BELLMAN_TOOLS_PROGRESS_H_
#define BELLMAN_TOOLS_PROGRESS_H_

#include <boost/program_options.hpp>
#include <string>

#include "mdp/stopwatch.h"

namespace bellman {

// Progress of a long run, for a person watching: one line on stderr rewritten
// in place, shown only when stderr is a terminal and the user did not ask for
// --quiet, so that logs, pipes and the JSON on stdout never see it. Updates
// are drawn at most 10 times a second; the line is cleared when the run ends.
class ProgressLine {
 public:
  explicit ProgressLine(bool quiet);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  bool shown() const { return shown_; }
  // "what: done/total (p%), rate/s, detail, ~t left", from the time since the
  // line was made.
  void Update(const std::string& what, double done, double total,
              const std::string& unit, const std::string& detail);
  // Replaces the line with `text` at once (a stage starting).
  void Show(const std::string& text);
  // Replaces the line with `text` and a newline (a finished stage).
  void Finish(const std::string& text);
  // Removes the line.
  void Clear();

 private:
  bool shown_;
  bool drawn_ = false;
  Stopwatch since_start_;
  double last_drawn_ = -1.0;
};

// The --quiet option of commands that show progress.
boost::program_options::options_description ProgressDescription(bool& quiet);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_PROGRESS_H_
