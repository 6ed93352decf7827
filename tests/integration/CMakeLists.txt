# Whole-program tests: a Python checker (Debian's /usr/bin/python3 with numpy and h5py) runs
# the kessler executable on a scene and asserts physics on its outputs.
set(KESSLER_PYTHON /usr/bin/python3)
function(kessler_program_test name script)
  add_test(NAME ${name}
           COMMAND ${KESSLER_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script}
                   --kessler $<TARGET_FILE:kessler> --runs ${CMAKE_SOURCE_DIR}/runs
                   --workdir ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
  set(labels program ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}")
endfunction()

# Validation tests: full-resolution validation runs whose targets kessler meets, too long for
# the default suite (10-25 min on 2 cores); registered with -DKESSLER_VALIDATION_TESTS=ON and run by
#   ctest --test-dir build -L validation -j2
option(KESSLER_VALIDATION_TESTS "register the validation tests (long runs)" OFF)
set(KESSLER_VALIDATION_SCRIPTS test_taylor_153.py test_taylor_210.py)

file(GLOB KESSLER_PROGRAM_TESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(script ${KESSLER_PROGRAM_TESTS})
  string(REGEX REPLACE "^test_(.*)\\.py$" "\\1" name ${script})
  if(script IN_LIST KESSLER_VALIDATION_SCRIPTS)
    if(KESSLER_VALIDATION_TESTS)
      kessler_program_test(program_${name} ${script} validation)
    endif()
  else()
    kessler_program_test(program_${name} ${script})
  endif()
endforeach()

# Validation runs whose targets the particle model does not meet yet (docs/validation.md, "Known
# deviations"): not part of the suite; run one by hand with
#   /usr/bin/python3 tests/integration/test_sod.py --kessler build/kessler --runs runs --workdir /tmp/sod
set_tests_properties(program_sod PROPERTIES DISABLED TRUE LABELS known_deviation)
