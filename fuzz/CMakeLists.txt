# libFuzzer targets, one per loader, one for the scene parser and one for
# the preview's request handler
# (docs/robustness.md). Configure with clang and -DVF_FUZZ=ON; the library
# is then built with -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt) and each target links libFuzzer's main. In the sanitizer
# build (-DVF_SANITIZE=ON, any compiler) the same targets link
# replay_main.cpp instead: they run given inputs once each, which is all CI's
# replay needs, without a second whole build of the library.
if(VF_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VF_FUZZ needs clang: cmake -DCMAKE_CXX_COMPILER=clang++ -DVF_FUZZ=ON")
endif()

set(VF_FUZZ_TARGETS nrrd nhdr mha mhd vti nifti desc vdb dicom scene preview)
set(VF_FUZZ_BINARIES)
foreach(t ${VF_FUZZ_TARGETS})
  if(VF_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${t} fuzz_${t}.cpp replay_main.cpp)
  endif()
  target_include_directories(fuzz_${t} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(fuzz_${t} PRIVATE vfcore)
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  list(APPEND VF_FUZZ_BINARIES fuzz_${t})
endforeach()

# Writes the .vdb seeds (Python cannot write OpenVDB); make_seeds.py the rest.
add_executable(fuzz_vdb_seeds make_vdb_seeds.cpp)
target_link_libraries(fuzz_vdb_seeds PRIVATE vfcore)
set_target_properties(fuzz_vdb_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

# The DICOM seeds come from the tests' GDCM fixture.
add_executable(fuzz_dicom_seeds make_dicom_seeds.cpp ${CMAKE_SOURCE_DIR}/tests/dicom_fixture.cpp)
target_include_directories(fuzz_dicom_seeds PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests ${GDCM_INCLUDE_DIRS})
target_link_libraries(fuzz_dicom_seeds PRIVATE vfcore)
set_target_properties(fuzz_dicom_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

add_custom_target(fuzz_all DEPENDS ${VF_FUZZ_BINARIES} fuzz_vdb_seeds fuzz_dicom_seeds)
