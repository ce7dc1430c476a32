# libFuzzer targets, one per input path (README: "Fuzzing"). Built only with
# BELLMAN_FUZZ=ON and clang, which instrument the whole project for coverage
# (top-level CMakeLists.txt); scripts/fuzz.sh configures, builds and runs them.
foreach(target lake_map mdp_json gym_json policy cli lp cassandra csv csr_arrays
               binary)
  add_executable(${target}_fuzzer ${target}_fuzzer.cc)
  target_link_libraries(${target}_fuzzer PRIVATE bellman::tools)
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()
