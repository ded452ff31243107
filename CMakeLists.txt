cmake_minimum_required(VERSION 3.18)
project(VolumeFlies VERSION 0.1.0 LANGUAGES CXX)
enable_testing()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Hostile-input checks (docs/robustness.md). VF_SANITIZE builds everything
# with ASan+UBSan for scripts/test-sanitize.sh; VF_FUZZ (clang) instruments
# the library for libFuzzer and adds the targets under fuzz/.
option(VF_SANITIZE "build with -fsanitize=address,undefined" OFF)
option(VF_FUZZ "build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(VF_SANITIZE OR VF_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # TBB's concurrent_hash_map (inlined from OpenVDB's headers) casts marker
  # values such as 0x3 to node pointers, which UBSan's alignment check
  # reports. Clang skips the system headers; GCC has no ignore list, so
  # there the alignment check is off (our loaders read through memcpy).
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_compile_options(-fsanitize-ignorelist=${CMAKE_SOURCE_DIR}/fuzz/ubsan-ignore.txt)
  else()
    add_compile_options(-fno-sanitize=alignment)
  endif()
endif()
if(VF_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Debian's OpenVDB ships only a Find module.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)

find_package(OpenVDB REQUIRED)
find_package(OpenCL REQUIRED)
find_package(embree 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(pugixml REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg cairo-pdf cairo-png)

# OpenCL kernels are compiled into the binary so the tool runs from anywhere.
file(GLOB VF_KERNELS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl)
set(VF_EMBEDDED ${CMAKE_BINARY_DIR}/generated/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${VF_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${VF_EMBEDDED} -DDIR=${CMAKE_SOURCE_DIR}/kernels -DPATTERNS=*.cl
          -DHEADER=compute/embedded_kernels.h -DTYPE=EmbeddedKernel -DFUNCTION=embeddedKernels
          -P ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${VF_KERNELS} ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding OpenCL kernels")

# The preview's page likewise (tools/preview/: HTML, script, style).
file(GLOB VF_PREVIEW_ASSETS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/preview/*)
set(VF_ASSETS ${CMAKE_BINARY_DIR}/generated/preview_assets.cpp)
add_custom_command(
  OUTPUT ${VF_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DOUT=${VF_ASSETS} -DDIR=${CMAKE_SOURCE_DIR}/tools/preview
          "-DPATTERNS=*.html\\;*.js\\;*.css" -DHEADER=preview/preview_http.h -DTYPE=EmbeddedPageFile
          -DFUNCTION=previewPageFiles -P ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${VF_PREVIEW_ASSETS} ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding the preview page")

file(GLOB_RECURSE VF_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/*.cpp)
# An object library keeps the self-registering plugins: a static archive
# would let the linker drop their registration objects.
add_library(vfcore OBJECT ${VF_LIB_SOURCES} ${VF_EMBEDDED} ${VF_ASSETS})
target_include_directories(vfcore PUBLIC ${CMAKE_SOURCE_DIR}/lib)
target_compile_definitions(vfcore PUBLIC CL_TARGET_OPENCL_VERSION=120)
target_compile_options(vfcore PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(vfcore PUBLIC
  OpenVDB::openvdb OpenCL::OpenCL embree CLI11::CLI11
  tomlplusplus::tomlplusplus pugixml::pugixml ZLIB::ZLIB PkgConfig::CAIRO
  Threads::Threads)
target_link_libraries(vfcore PUBLIC nlohmann_json::nlohmann_json)
# DICOM through GDCM (docs/dicom.md). Its include path goes only to the
# sources that use it, and its libraries are linked by file: the imported
# targets would put the path on every source's command line and rebuild all.
find_package(GDCM REQUIRED)
file(GLOB VF_GDCM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/volume/loaders/dicom*.cpp
     ${CMAKE_SOURCE_DIR}/tests/*dicom*.cpp)
set_source_files_properties(${VF_GDCM_SOURCES} PROPERTIES INCLUDE_DIRECTORIES "${GDCM_INCLUDE_DIRS}")
foreach(lib gdcmMSFF gdcmIOD gdcmDICT gdcmDSED gdcmCommon)
  target_link_libraries(vfcore PUBLIC $<TARGET_FILE:${lib}>)
endforeach()

# The plotter file's text as Hershey glyphs (Debian's libhersheyfont-dev, its
# fonts in hershey-fonts-data; docs/plotter.md): optional, without it the
# plotter file leaves the annotations' text out, as before. The define goes
# only to the one source that reads the fonts.
find_path(HERSHEYFONT_INCLUDE_DIR hersheyfont.h)
find_library(HERSHEYFONT_LIBRARY hersheyfont)
if(HERSHEYFONT_INCLUDE_DIR AND HERSHEYFONT_LIBRARY)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/lib/output/hershey_text.cpp PROPERTIES
    COMPILE_DEFINITIONS VF_HAVE_HERSHEY)
  if(NOT HERSHEYFONT_INCLUDE_DIR STREQUAL "/usr/include")  # -isystem /usr/include breaks <cstdlib>
    set_source_files_properties(${CMAKE_SOURCE_DIR}/lib/output/hershey_text.cpp PROPERTIES
      INCLUDE_DIRECTORIES "${HERSHEYFONT_INCLUDE_DIR}")
  endif()
  target_link_libraries(vfcore PUBLIC ${HERSHEYFONT_LIBRARY})
else()
  message(STATUS "libhersheyfont-dev not found: plotter files leave annotation text out (docs/plotter.md)")
endif()

# The Python module (python/, docs/python.md): built whenever pybind11 and
# Python's headers are there. It links the library into a shared object, so
# the library is then compiled position-independent; -fno-semantic-
# interposition keeps its calls as direct (and as inlinable) as in the
# executable's default PIE code, so the tool is no slower for it.
option(VF_PYTHON "build the Python module when pybind11 and Python's headers are found" ON)
if(VF_PYTHON)
  # Debian's interpreter, the one python3-numpy and python3-pytest serve,
  # unless the caller names another (a pyenv python3 may come first on PATH).
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(pybind11_FOUND)
    set_target_properties(vfcore PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(vfcore PRIVATE -fno-semantic-interposition)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11-dev or python3-dev not found: no Python module (docs/python.md)")
  endif()
endif()

file(GLOB VF_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/*.cpp)
add_executable(volumeflies ${VF_TOOL_SOURCES})
target_link_libraries(volumeflies PRIVATE vfcore)
# The preview's HTTP server (Debian's libcpp-httplib-dev); without it the
# command says what to install.
pkg_check_modules(HTTPLIB IMPORTED_TARGET cpp-httplib)
if(HTTPLIB_FOUND)
  target_link_libraries(volumeflies PRIVATE PkgConfig::HTTPLIB)
  target_compile_definitions(volumeflies PRIVATE VF_HAVE_HTTPLIB)
else()
  message(STATUS "libcpp-httplib-dev not found: volumeflies preview will say so")
endif()
set_target_properties(volumeflies PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS volumeflies RUNTIME DESTINATION bin)
# Converts volumes and particles for scripts/compare-puller.sh (Teem's puller).
add_executable(puller_bridge ${CMAKE_SOURCE_DIR}/tools/puller_bridge/puller_bridge.cpp)
target_link_libraries(puller_bridge PRIVATE vfcore)
set_target_properties(puller_bridge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(VF_FUZZ OR VF_SANITIZE)
  add_subdirectory(fuzz)
endif()

file(GLOB VF_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
add_executable(vf_tests ${VF_TEST_SOURCES})
target_link_libraries(vf_tests PRIVATE vfcore GTest::gtest_main)
target_compile_definitions(vf_tests PRIVATE
  VF_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  VF_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data"
  VF_BINARY="$<TARGET_FILE:volumeflies>")
add_dependencies(vf_tests volumeflies)
include(GoogleTest)
gtest_discover_tests(vf_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
# The layout's rules (README, Layout): includes follow the stages, no hidden
# mutable statics, no file over 600 lines.
add_test(NAME Layout.FollowsTheHouseRules COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/check-layout.py)
# The marks render alike in rsvg-convert, pdftocairo and headless Chromium
# (each skipped when absent; the whole test when all are).
add_test(NAME Viewers.RenderTheMarksAlike COMMAND python3 ${CMAKE_SOURCE_DIR}/tests/check_viewers.py $<TARGET_FILE:volumeflies>)
# The preview in a real browser (tests/browser, puppeteer-core and chromium;
# skipped when either or node is absent).
add_test(NAME Browser.PreviewTunesAFigure COMMAND sh -c
  "command -v node >/dev/null || { echo 'SKIP: node is not installed'; exit 77; }; exec node ${CMAKE_SOURCE_DIR}/tests/browser/preview.test.mjs --binary $<TARGET_FILE:volumeflies> --scene ${CMAKE_SOURCE_DIR}/samples/phantom-stipple-scaled.toml")
set_tests_properties(Browser.PreviewTunesAFigure PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
  ENVIRONMENT "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
# Dragging the demo (47k dots): prints how soon the picture follows the hand
# and the exact SVG comes (docs/benchmarks.md), fails only far past the goals.
add_test(NAME Browser.PreviewDragFollowsTheHand COMMAND sh -c
  "command -v node >/dev/null || { echo 'SKIP: node is not installed'; exit 77; }; exec node ${CMAKE_SOURCE_DIR}/tests/browser/preview.test.mjs --binary $<TARGET_FILE:volumeflies> --drag")
set_tests_properties(Browser.PreviewDragFollowsTheHand PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
  ENVIRONMENT "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
# The cohort workflow (samples/workflow) on generated scans of three storage types; skipped
# without snakemake.
# Debian's interpreter when the module found it: the test writes DICOM with
# its pydicom.
if(Python_EXECUTABLE)
  set(VF_TEST_PYTHON ${Python_EXECUTABLE})
else()
  set(VF_TEST_PYTHON python3)
endif()
add_test(NAME Workflow.CohortOfMixedScans COMMAND ${VF_TEST_PYTHON} ${CMAKE_SOURCE_DIR}/tests/workflow_test.py $<TARGET_FILE:volumeflies>)
set_tests_properties(Workflow.CohortOfMixedScans PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
  ENVIRONMENT "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
set_tests_properties(Viewers.RenderTheMarksAlike PROPERTIES SKIP_RETURN_CODE 77
  ENVIRONMENT "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache")
