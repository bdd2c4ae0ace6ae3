# The Python package's pytest suites (tests/python/test_*.py, one ctest entry per file, label
# `python`), the random-policy example and a smoke run of areq.bench, against this build's
# package (BUILD/python), `areq` binary and build folder.
#
# The interpreter: the project's virtual environment (AREQ_PYTHON_VENV, default .venv, made by
# scripts/setup.sh: Debian's python3 with the pinned gymnasium, pettingzoo and supersuit) when it
# runs the same Python as the module, else the module's interpreter; suites whose packages are
# missing then show as skipped ("areq-skip:"). test_spaces.py and test_gap_env.py also run with
# those packages hidden (AREQ_TEST_HIDE_GYMNASIUM=1, conftest.py): the plain-spaces fallback.
set(AREQ_PYTHON_VENV ${PROJECT_SOURCE_DIR}/.venv CACHE PATH
    "Virtual environment whose python runs the Python tests (scripts/setup.sh makes it)")
set(test_python ${AREQ_PYTHON_EXECUTABLE})
if(EXISTS ${AREQ_PYTHON_VENV}/bin/python)
  execute_process(COMMAND ${AREQ_PYTHON_VENV}/bin/python -c
                          "import platform, numpy; print(platform.python_version())"
                  OUTPUT_VARIABLE venv_version OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE venv_rc ERROR_QUIET)
  if(venv_rc EQUAL 0 AND venv_version STREQUAL AREQ_PYTHON_VERSION)
    set(test_python ${AREQ_PYTHON_VENV}/bin/python)
  else()
    message(WARNING "Python tests: ${AREQ_PYTHON_VENV} runs Python '${venv_version}' (or lacks "
                    "NumPy), the module is built for ${AREQ_PYTHON_VERSION}: using "
                    "${AREQ_PYTHON_EXECUTABLE} (recreate the venv with scripts/setup.sh)")
  endif()
else()
  message(STATUS "Python tests: no ${AREQ_PYTHON_VENV} (scripts/setup.sh makes it): the "
                 "gymnasium/pettingzoo/supersuit suites will be skipped")
endif()
message(STATUS "Python tests: run by ${test_python}")

# An interpreter of the module's CPython version with NumPy >= 2 for test_numpy2.py (scripts/test.sh
# makes one); unset, that suite is skipped.
set(AREQ_NUMPY2_PYTHON "" CACHE FILEPATH
    "A python of the module's version with NumPy >= 2, for tests/python/test_numpy2.py")
set(python_test_env
  AREQ_NUMPY2_PYTHON=${AREQ_NUMPY2_PYTHON}
  PYTHONPATH=${CMAKE_BINARY_DIR}/python
  AREQ_BIN=$<TARGET_FILE:areq>
  AREQ_BUILD_DIR=${CMAKE_BINARY_DIR}
  PYTHONDONTWRITEBYTECODE=1)
function(add_pytest name test_file)
  add_test(NAME ${name}
           COMMAND ${test_python} -m pytest -q -rs -p no:cacheprovider ${test_file}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set(env ${python_test_env} ${ARGN})  # ARGN: extra VAR=value entries
  set_tests_properties(${name} PROPERTIES LABELS python ENVIRONMENT "${env}"
                                          SKIP_REGULAR_EXPRESSION "areq-skip:")
endfunction()

file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file ${python_tests})
  get_filename_component(name ${test_file} NAME_WE)
  add_pytest(python.${name} ${test_file})
endforeach()
foreach(name test_spaces test_gap_env)
  add_pytest(python.${name}.without_gymnasium ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
             AREQ_TEST_HIDE_GYMNASIUM=1)
endforeach()

add_test(NAME python.example_random_policy
         COMMAND ${test_python} ${PROJECT_SOURCE_DIR}/examples/random_policy.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.example_random_policy PROPERTIES
  LABELS python ENVIRONMENT "${python_test_env}"
  PASS_REGULAR_EXPRESSION "pool: [0-9]+ episodes finished")

# The benchmark's plumbing (not its figures): one short turn of C++ and Python.
add_test(NAME python.bench_smoke
         COMMAND ${test_python} -m areq.bench --scenario small --threads 1
                 --seconds 0.1 --repeats 1
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(python.bench_smoke PROPERTIES
  LABELS python ENVIRONMENT "${python_test_env}"
  PASS_REGULAR_EXPRESSION "\"python_vs_cpp\": [0-9.]+")
