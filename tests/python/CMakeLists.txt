# The Python package's pytest suites (tests/python/test_*.py, one ctest entry per file, label
# `python`), the random-policy example and a smoke run of areq.bench, run with the interpreter
# the module was built for, against this build's package (BUILD/python), `areq` binary and
# build folder.
set(python_test_env
  PYTHONPATH=${CMAKE_BINARY_DIR}/python
  AREQ_BIN=$<TARGET_FILE:areq>
  AREQ_BUILD_DIR=${CMAKE_BINARY_DIR}
  PYTHONDONTWRITEBYTECODE=1)
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file ${python_tests})
  get_filename_component(name ${test_file} NAME_WE)
  add_test(NAME python.${name}
           COMMAND ${AREQ_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.${name} PROPERTIES LABELS python ENVIRONMENT "${python_test_env}")
endforeach()

add_test(NAME python.example_random_policy
         COMMAND ${AREQ_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/random_policy.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.example_random_policy PROPERTIES
  LABELS python ENVIRONMENT "${python_test_env}"
  PASS_REGULAR_EXPRESSION "pool: [0-9]+ episodes finished")

# The benchmark's plumbing (not its figures): one short turn of C++ and Python.
add_test(NAME python.bench_smoke
         COMMAND ${AREQ_PYTHON_EXECUTABLE} -m areq.bench --scenario small --threads 1
                 --seconds 0.1 --repeats 1
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.bench_smoke PROPERTIES
  LABELS python ENVIRONMENT "${python_test_env}"
  PASS_REGULAR_EXPRESSION "\"python_vs_cpp\": [0-9.]+")
