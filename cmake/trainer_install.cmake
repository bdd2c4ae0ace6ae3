# pip install with AREQ_TRAINER=ON (scripts/install_trainer.sh; docs/install.md "The trainer from
# the package index"): installs the areq command into the venv's bin/ (scikit-build-core's
# scripts folder) and configs/ (presets, scenarios, sweeps) into the areq package. The command
# finds both its LibTorch and its configs relative to itself, through the path from the
# interpreter's scripts folder to its platlib (bin/ -> lib/python3.X/site-packages in a venv):
# RPATH $ORIGIN/REL/torch/lib and $ORIGIN/REL/cmeel.prefix/lib, configs at REL/areq/configs.
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import os, sysconfig; print(os.path.relpath(sysconfig.get_path('platlib'), sysconfig.get_path('scripts')))"
  OUTPUT_VARIABLE scripts_to_platlib OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT scripts_to_platlib)
  message(FATAL_ERROR "AREQ_TRAINER: cannot ask ${Python3_EXECUTABLE} for its scripts and "
                      "platlib folders")
endif()
if(NOT AREQ_TORCH_PACKAGE_DIR MATCHES "/torch$")
  message(FATAL_ERROR "AREQ_TRAINER: the torch package at '${AREQ_TORCH_PACKAGE_DIR}' is not a "
                      "folder named torch")
endif()
set_target_properties(areq PROPERTIES
  INSTALL_RPATH "$ORIGIN/${scripts_to_platlib}/torch/lib;$ORIGIN/${scripts_to_platlib}/cmeel.prefix/lib")
target_compile_definitions(areq PRIVATE
  AREQ_INSTALLED_CONFIG_DIR_FROM_BINARY="${scripts_to_platlib}/areq/configs")
if(SKBUILD)
  set(scripts_dir ${SKBUILD_SCRIPTS_DIR})
else()
  set(scripts_dir bin)
endif()
install(TARGETS areq RUNTIME DESTINATION ${scripts_dir} COMPONENT trainer)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION areq/configs COMPONENT trainer
        FILES_MATCHING PATTERN "*.yaml")
message(STATUS "areq command: installed into ${scripts_dir}, LibTorch and configs through "
               "${scripts_to_platlib} from there")
