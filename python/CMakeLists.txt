# The `volumeflies` Python module (docs/python.md): one binding over the
# library, importable from the build tree (PYTHONPATH=build/python) and
# installed by `cmake --install` into VF_PYTHON_INSTALL_DIR under the prefix.
file(GLOB VF_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(vf_python MODULE ${VF_PYTHON_SOURCES})
target_link_libraries(vf_python PRIVATE vfcore)
target_compile_options(vf_python PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_compile_definitions(vf_python PRIVATE VF_VERSION="${PROJECT_VERSION}")
set_target_properties(vf_python PROPERTIES OUTPUT_NAME volumeflies
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
# Debian's layout: PREFIX/lib/python3.X/dist-packages is on the path of
# Debian's python3 for the prefixes /usr/local and /usr.
set(VF_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages CACHE STRING
    "where `cmake --install` puts the Python module, relative to the prefix")
install(TARGETS vf_python LIBRARY DESTINATION ${VF_PYTHON_INSTALL_DIR})

# The module's tests, with the interpreter it was built for; skipped (77)
# when that interpreter lacks numpy or pytest.
add_test(NAME Python.Module COMMAND ${Python_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/python/run_pytest.py
  ${CMAKE_SOURCE_DIR}/tests/python)
set_tests_properties(Python.Module PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
  ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VF_BINARY=$<TARGET_FILE:volumeflies>;VF_SOURCE_DIR=${CMAKE_SOURCE_DIR};VF_BUILD_DIR=${CMAKE_BINARY_DIR};VF_SHARED_DATA=${CMAKE_SOURCE_DIR}/../shared/data;POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
