#include "bellman/tools/process/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bellman/mdp/base/strings.h"
#include "bellman/tools/process/atomic_file.h"

namespace bellman {
namespace {

constexpr double kSecondsBetweenDraws = 0.1;

// A time left, which is an estimate: rounded, and never "0 s".
std::string Duration(double seconds) {
  if (seconds < 1.0) return "<1 s";
  if (seconds < 60.0) return internal::StrFormat("~%.0f s", seconds);
  const long whole = static_cast<long>(seconds);
  return internal::StrFormat("~%ld min %02ld s", whole / 60, whole % 60);
}

// The progress line alive now: a command has one at a time.
ProgressLine* active_line = nullptr;

// A count or rate for reading at a glance: whole below 10^5, else three
// digits with k or M.
std::string Count(double value) {
  if (value < 1e5) {
    return value >= 100.0 || value == std::floor(value)
               ? internal::StrFormat("%.0f", value)
               : internal::StrFormat("%.3g", value);
  }
  if (value < 1e6) return internal::StrFormat("%.3gk", value / 1e3);
  return internal::StrFormat("%.3gM", value / 1e6);
}

}  // namespace

ProgressLine::ProgressLine(bool quiet)
    : shown_(!quiet && ::isatty(STDERR_FILENO) == 1) {
  if (shown_) cleanup_.emplace();
  active_line = this;
}

ProgressLine::~ProgressLine() {
  Clear();
  if (active_line == this) active_line = nullptr;
}

void ProgressLine::SetDrawn(bool drawn) {
  drawn_ = drawn;
  TerminalLineCleanup::MarkDrawn(drawn);
}

void ProgressLine::BeginStage() {
  stage_start_ = since_start_.Seconds();
  counted_.clear();
}

void ClearProgressForWarning() {
  if (active_line != nullptr) active_line->Clear();
}

void ProgressLine::Update(const std::string& what, double done, double total,
                          const std::string& unit, const std::string& detail) {
  Draw(what, done, total, false, unit, detail);
}

void ProgressLine::UpdateTowardEstimate(const std::string& what, double done,
                                        double estimated_total,
                                        const std::string& unit,
                                        const std::string& detail) {
  Draw(what, done, estimated_total, true, unit, detail);
}

void ProgressLine::Draw(const std::string& what, double done, double total,
                        bool estimated, const std::string& unit,
                        const std::string& detail) {
  if (!shown_) return;
  const double now = since_start_.Seconds();
  // The rate is of this count alone: from the Show() that began its stage,
  // or, when it follows another count, from its own first update.
  if (what != counted_) {
    count_start_ = counted_.empty() ? stage_start_ : now;
    done_at_start_ = counted_.empty() ? 0.0 : done;
    counted_ = what;
  }
  if (drawn_ && now - last_drawn_ < kSecondsBetweenDraws) return;
  last_drawn_ = now;
  const double counting = now - count_start_;
  const double rate = counting > 0.0 ? (done - done_at_start_) / counting : 0.0;
  const bool known = total > 0.0;
  std::string line = what + ": " + Count(done);
  if (known) {
    line += estimated ? "/~" : "/";
    line += Count(total);
  }
  // "1 sweep", not "1 sweeps"; "1/~88 sweeps" reads as a share.
  const bool singular =
      !known && done == 1.0 && !unit.empty() && unit.back() == 's';
  line += " " + (singular ? unit.substr(0, unit.size() - 1) : unit);
  if (known)
    line +=
        internal::StrFormat(" (%.0f%%)", 100.0 * std::min(done / total, 1.0));
  if (rate > 0.0) line += ", " + Count(rate) + " " + unit + "/s";
  if (!detail.empty()) line += ", " + detail;
  if (known && rate > 0.0 && done < total) {
    line += ", " + Duration((total - done) / rate) + " left";
  }
  // \r returns to the start of the line; \033[K clears what a longer previous
  // line left.
  std::fprintf(stderr, "\r%s\033[K", line.c_str());
  std::fflush(stderr);
  SetDrawn(true);
}

void ProgressLine::Show(const std::string& text) {
  if (!shown_) return;
  BeginStage();
  std::fprintf(stderr, "\r%s\033[K", text.c_str());
  std::fflush(stderr);
  SetDrawn(true);
}

void ProgressLine::Finish(const std::string& text) {
  if (!shown_) return;
  BeginStage();
  std::fprintf(stderr, "\r%s\033[K\n", text.c_str());
  std::fflush(stderr);
  SetDrawn(false);
}

void ProgressLine::Clear() {
  if (!shown_ || !drawn_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  SetDrawn(false);
}

GeometricEstimate::GeometricEstimate(double tolerance) : tolerance_(tolerance) {
  checkpoints_.reserve(kMaxCheckpoints + 1);
  checkpoints_.push_back(Sums{});
}

double GeometricEstimate::TotalIterations(int iteration, double value) {
  if (!std::isfinite(value)) return 0.0;
  if (value < tolerance_) return iteration;
  if (count_ == 0) {
    first_iteration_ = iteration;
    first_log_value_ = std::log(value);
  }
  const double x = iteration - first_iteration_;
  const double y = std::log(value) - first_log_value_;
  total_ = Sums{.x = total_.x + x,
                .xx = total_.xx + x * x,
                .y = total_.y + y,
                .xy = total_.xy + x * y};
  ++count_;
  if (count_ % stride_ == 0) {
    checkpoints_.push_back(total_);
    if (checkpoints_.size() > kMaxCheckpoints) {
      for (size_t k = 0; 2 * k < checkpoints_.size(); ++k) {
        checkpoints_[k] = checkpoints_[2 * k];
      }
      checkpoints_.resize((checkpoints_.size() + 1) / 2);
      stride_ *= 2;
    }
  }
  if (count_ < 2) return 0.0;
  constexpr size_t kLeastWindow = 8;
  const size_t window = std::max(std::min(kLeastWindow, count_), count_ / 10);
  const size_t checkpoint = (count_ - window) / stride_;
  const Sums& from = checkpoints_[checkpoint];
  const double n = static_cast<double>(count_ - checkpoint * stride_);
  const double mean_x = (total_.x - from.x) / n;
  const double mean_y = (total_.y - from.y) / n;
  const double sxx = (total_.xx - from.xx) - n * mean_x * mean_x;
  const double sxy = (total_.xy - from.xy) - n * mean_x * mean_y;
  const double slope = sxy / sxx;
  // A fall of less than 1e-9 (in log) over the window is flat, whatever
  // rounding in the sums says: a real rate that slow would take beyond 10^9
  // iterations anyway.
  const double fall = slope * 2.0 * (x - mean_x);
  if (!(fall < -1e-9)) return 0.0;
  // The first whole iteration past the crossing, as the stopping rule is
  // value < tolerance; never one already done.
  const double crossing =
      mean_x + (std::log(tolerance_) - first_log_value_ - mean_y) / slope;
  return std::max(std::floor(crossing) + 1.0, x + 1.0) + first_iteration_;
}

}  // namespace bellman
