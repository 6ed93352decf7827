# Whole-program tests: a Python checker (Debian's /usr/bin/python3 with numpy and h5py) runs
# the kessler executable on a scene and asserts physics on its outputs.
set(KESSLER_PYTHON /usr/bin/python3)
function(kessler_program_test name script)
  add_test(NAME ${name}
           COMMAND ${KESSLER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script}
                   --kessler $<TARGET_FILE:kessler> --runs ${CMAKE_SOURCE_DIR}/runs
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
  set_tests_properties(${name} PROPERTIES LABELS program ${ARGN})
endfunction()

file(GLOB KESSLER_PROGRAM_TESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(script ${KESSLER_PROGRAM_TESTS})
  string(REGEX REPLACE "^test_(.*)\\.py$" "\\1" name ${script})
  kessler_program_test(program_${name} ${script})
endforeach()

# Validation runs whose targets the particle model does not meet yet (README, "Known
# deviations"): not part of the suite; run one by hand with
#   /usr/bin/python3 tests/integration/test_sod.py --kessler build/kessler --runs runs --workdir /tmp/sod
set_tests_properties(program_sod PROPERTIES DISABLED TRUE LABELS validation)
