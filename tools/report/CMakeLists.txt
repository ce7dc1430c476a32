# bellman::report: the course study's report folder (report.md, report.html,
# results.json, pictures), for `bellman report` and the Python module.
bellman_module(report
  DEPS bellman::cli bellman::drawing bellman::process
  PRIVATE_DEPS PkgConfig::CmarkGfm)
