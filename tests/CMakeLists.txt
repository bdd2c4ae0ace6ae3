# Tests (GoogleTest through ctest). Sources mirror src/: tests/env, tests/config, tests/bench.
find_package(GTest REQUIRED)
include(GoogleTest)

# Each folder's *_test.cc files form one test binary.
function(areq_test_binary name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main areq_options)
  target_compile_definitions(${name} PRIVATE AREQ_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             AREQ_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
endfunction()

areq_test_binary(env_tests env areq_env)
areq_test_binary(config_tests config areq_config)
areq_test_binary(bench_tests bench areq_bench)
areq_test_binary(plan_tests plan areq_plan areq_config)
if(NOT AREQ_ENV_ONLY)
  areq_test_binary(learn_tests learn areq_run)
endif()
