#include "tools/progress.h"

#include <unistd.h>

#include <cstdio>

#include "mdp/strings.h"
#include "tools/command_line.h"

namespace bellman {
namespace {

constexpr double kSecondsBetweenDraws = 0.1;

std::string Duration(double seconds) {
  if (seconds < 60.0) return StrFormat("%.0f s", seconds);
  const long whole = static_cast<long>(seconds);
  return StrFormat("%ld min %02ld s", whole / 60, whole % 60);
}

}  // namespace

ProgressLine::ProgressLine(bool quiet)
    : shown_(!quiet && ::isatty(STDERR_FILENO) == 1) {}

ProgressLine::~ProgressLine() { Clear(); }

void ProgressLine::Update(const std::string& what, double done, double total,
                          const std::string& unit, const std::string& detail) {
  if (!shown_) return;
  const double now = since_start_.Seconds();
  if (drawn_ && now - last_drawn_ < kSecondsBetweenDraws) return;
  last_drawn_ = now;
  const double rate = now > 0.0 ? done / now : 0.0;
  std::string line = StrFormat(
      "%s: %.0f/%.0f (%.0f%%), %s %s/s", what.c_str(), done, total,
      100.0 * done / total,
      (rate >= 100.0 ? StrFormat("%.0f", rate) : StrFormat("%.3g", rate))
          .c_str(),
      unit.c_str());
  if (!detail.empty()) line += ", " + detail;
  if (rate > 0.0 && done < total) {
    line += ", ~" + Duration((total - done) / rate) + " left";
  }
  // \r returns to the start of the line; \033[K clears what a longer previous
  // line left.
  std::fprintf(stderr, "\r%s\033[K", line.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressLine::Show(const std::string& text) {
  if (!shown_) return;
  std::fprintf(stderr, "\r%s\033[K", text.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressLine::Finish(const std::string& text) {
  if (!shown_) return;
  std::fprintf(stderr, "\r%s\033[K\n", text.c_str());
  std::fflush(stderr);
  drawn_ = false;
}

void ProgressLine::Clear() {
  if (!shown_ || !drawn_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  drawn_ = false;
}

boost::program_options::options_description ProgressDescription(bool& quiet) {
  boost::program_options::options_description progress =
      OptionGroup("Progress");
  progress.add_options()(
      "quiet,q", boost::program_options::bool_switch(&quiet),
      "no progress line on stderr (it is shown only when stderr is a "
      "terminal, and never mixes with the output on stdout)");
  return progress;
}

}  // namespace bellman
