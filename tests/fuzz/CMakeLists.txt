# libFuzzer targets of the parsers of user files (DESIGN §8), built with clang when AREQ_FUZZ is
# on (scripts/fuzz.sh configures and runs them under ASan + UBSan). Each links the libraries it
# exercises; trainer_state.cc is plain C++ and compiled in directly.
set(fuzz_targets scenario map_file episode_record checkpoint_meta sweep_file)
foreach(name ${fuzz_targets})
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(fuzz_${name} PRIVATE areq_env areq_config areq_options)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
target_sources(fuzz_checkpoint_meta PRIVATE ${PROJECT_SOURCE_DIR}/src/run/trainer_state.cc)
target_link_libraries(fuzz_sweep_file PRIVATE areq_sweep)
