# areq_python_package_dir(PACKAGE OUT_VAR): the folder of an importable package of
# Python3_EXECUTABLE, found without importing it ("" when absent). Used by
# python_package_deps.cmake and torch_from_python.cmake.
function(areq_python_package_dir package out_var)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
            "import importlib.util as u; s = u.find_spec('${package}'); print(s.submodule_search_locations[0] if s and s.submodule_search_locations else '')"
    OUTPUT_VARIABLE dir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    set(dir "")
  endif()
  set(${out_var} "${dir}" PARENT_SCOPE)
endfunction()

