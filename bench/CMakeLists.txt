# Benchmarks: not part of `all` and not ctest tests. `make bench` (or `cmake --build . --target bench`)
# runs the particle-rate benchmark on the freshly built kessler; see bench/README.md.
# Extra script options as a CMake list, e.g. -DKESSLER_BENCH_ARGS="--repeat;3".
set(KESSLER_BENCH_ARGS "" CACHE STRING "extra options of bench/particle_rate.py for the bench target")
add_custom_target(bench
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/particle_rate.py $<TARGET_FILE:kessler>
          --workdir ${CMAKE_CURRENT_BINARY_DIR}/work --markdown ${CMAKE_CURRENT_BINARY_DIR}/particle_rate.md
          ${KESSLER_BENCH_ARGS}
  DEPENDS kessler
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  USES_TERMINAL
  COMMENT "kessler particle-rate benchmark (about a minute per repeat; run on an idle machine)"
  VERBATIM)
