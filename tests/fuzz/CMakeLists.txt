# Fuzz targets for every reader of untrusted bytes (README.md here). Two builds of the same sources:
#  - by default, one replay driver per target (replay.cpp in place of libFuzzer), and a ctest per
#    target that replays its committed corpus and findings: every test run, sanitized or not;
#  - with UVC_FUZZ=ON (tools/scripts/fuzz.sh: clang, -fsanitize=fuzzer,address,undefined given
#    through CMAKE_CXX_FLAGS so the library is instrumented too), the libFuzzer executables.
option(UVC_FUZZ "Build the libFuzzer targets (clang) instead of the corpus replay tests" OFF)

set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})
include(${PROJECT_SOURCE_DIR}/cmake/uvcXxhash.cmake)  # uvc::xxhash: the targets reseal files

# uvc_fuzz_target(name SOURCES files... [DEFINES definitions...])
function(uvc_fuzz_target name)
  cmake_parse_arguments(arg "" "" "SOURCES;DEFINES" ${ARGN})
  if(UVC_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${arg_SOURCES})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_replay_${name})
    add_executable(${exe} ${arg_SOURCES} replay.cpp)
    add_test(NAME fuzz.${name} COMMAND ${exe} ${fuzz_dir}/corpus/${name} ${fuzz_dir}/findings/${name} --manifest ${fuzz_dir}/findings/MANIFEST.tsv)
  endif()
  target_compile_definitions(${exe} PRIVATE UVC_FUZZ_TARGET="${name}" ${arg_DEFINES})
  target_include_directories(${exe} PRIVATE ${fuzz_dir} ${PROJECT_SOURCE_DIR}/tools/convert)
  target_link_libraries(${exe} PRIVATE uvc::uvc uvc::xxhash uvc_warnings)
  if(TARGET OpenMP::OpenMP_CXX)  # the concurrency checks set one thread per region
    target_link_libraries(${exe} PRIVATE OpenMP::OpenMP_CXX)
  endif()
  set_property(GLOBAL APPEND PROPERTY UVC_FUZZ_TARGETS ${name})
endfunction()

set(vector_bytes ${PROJECT_SOURCE_DIR}/tools/convert/vector_bytes.cpp)
uvc_fuzz_target(inspect SOURCES inspect.cpp)
uvc_fuzz_target(decode SOURCES decode.cpp)
uvc_fuzz_target(reseal_oct SOURCES decode.cpp DEFINES UVC_FUZZ_CODEC=0 UVC_FUZZ_QUANTIZER=0)
uvc_fuzz_target(reseal_sf SOURCES decode.cpp DEFINES UVC_FUZZ_CODEC=0 UVC_FUZZ_QUANTIZER=1)
uvc_fuzz_target(reseal_set SOURCES decode.cpp DEFINES UVC_FUZZ_CODEC=1 UVC_FUZZ_QUANTIZER=2)
uvc_fuzz_target(file_order SOURCES file_order.cpp)
uvc_fuzz_target(roundtrip SOURCES roundtrip.cpp)
uvc_fuzz_target(image SOURCES image.cpp)
uvc_fuzz_target(npy SOURCES npy.cpp ${vector_bytes})
uvc_fuzz_target(f32 SOURCES f32.cpp ${vector_bytes})
# The PLY reader and writer (cloud_data.cpp); the file and Open3D functions it also calls are
# stubs in ply.cpp, which the parser never reaches.
uvc_fuzz_target(ply SOURCES ply.cpp ${PROJECT_SOURCE_DIR}/tools/convert/cloud_data.cpp ${vector_bytes})

# fuzz.sh reads the list of targets from here.
get_property(names GLOBAL PROPERTY UVC_FUZZ_TARGETS)
string(REPLACE ";" "\n" names "${names}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "${names}\n")
