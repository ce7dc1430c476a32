#ifndef BELLMAN_TOOLS_REPORT_STUDY_REPORT_H_
#define BELLMAN_TOOLS_REPORT_STUDY_REPORT_H_

#include <filesystem>
#include <string>

#include "bellman/algorithms/study.h"
#include "bellman/mdp/mdp.h"
#include "bellman/tools/drawing/picture.h"
#include "bellman/tools/process/atomic_file.h"

namespace bellman {

// The course study's write-up (RunStudy's result, algorithms/study.h), as
// `bellman report` and the Python module's report() make it: one folder with
// report.md, the same as report.html, every number in results.json, and the
// pictures.

// The folder `out` names, checked before any work: a Bellman report there is
// replaced; anything else is refused. The report is made beside it and put in
// its place at the end (PendingFolder), so an error or Ctrl-C leaves no
// half-written report. `option` names `out` in the messages ("--out"). Throws
// InvalidInput for a path with no folder name of its own, one that exists and
// is not a folder or holds something other than a report, or whose parent
// folder does not exist.
std::filesystem::path CheckedReportTarget(const std::string& out,
                                          const std::string& option);

// Writes the report of `study`, run on `mdp` (called `name`: the world or the
// file it came from) with discount `gamma`, into `folder`, the pictures in
// `format`. Throws InvalidInput where a file cannot be written.
void WriteStudyReport(const Mdp& mdp, const std::string& name, double gamma,
                      const StudyResult& study, PictureFormat format,
                      PendingFolder& folder);

}  // namespace bellman

#endif  // BELLMAN_TOOLS_REPORT_STUDY_REPORT_H_
