cmake_minimum_required(VERSION 3.20)
# The version is uvc.h's (one source): UVC_VERSION_MAJOR, _MINOR, _PATCH.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/libuvc/include/uvc/uvc.h UVC_VERSION_LINES REGEX "^#define UVC_VERSION_(MAJOR|MINOR|PATCH) ")
foreach(part MAJOR MINOR PATCH)
  string(REGEX REPLACE ".*#define UVC_VERSION_${part} ([0-9]+).*" "\\1" UVC_VERSION_${part} "${UVC_VERSION_LINES}")
endforeach()
# C is enabled because zfp's CMake config (used by the benchmark peers) and the C test of uvc.h need it.
project(uvc VERSION ${UVC_VERSION_MAJOR}.${UVC_VERSION_MINOR}.${UVC_VERSION_PATCH} LANGUAGES C CXX)

set(UVC_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(UVC_TOP_LEVEL ON)
endif()

option(UVC_BUILD_TOOLS "Build the uvc command line tool and the converters" ${UVC_TOP_LEVEL})
option(UVC_BUILD_DATAGEN "Build uvc-datagen, the seeded test-data generator" ${UVC_TOP_LEVEL})
option(UVC_BUILD_TESTS "Build the tests (ctest)" ${UVC_TOP_LEVEL})
option(UVC_WERROR "Treat compiler warnings as errors" OFF)
option(UVC_OPENMP "Encode and decode on several threads with OpenMP (off: one thread, same bytes)" ON)
option(UVC_BUILD_PYTHON "Build the Python module uvcodec (pybind11; what pip install . turns on)" OFF)

# Release by default, but only when uvc is the top-level project: a parent's choice is its own.
if(UVC_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# The flags below are GCC's and Clang's spelling; another compiler gets none of them.
set(UVC_GNU_LIKE OFF)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(UVC_GNU_LIKE ON)
endif()

option(UVC_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(UVC_SANITIZE AND UVC_GNU_LIKE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(UVC_SANITIZE)
  message(FATAL_ERROR "UVC_SANITIZE needs GCC or Clang")
endif()
# Same rounding in every target: no FMA contraction (the encoder's error check must match decoders).
if(UVC_GNU_LIKE)
  add_compile_options(-ffp-contract=off)
elseif(MSVC)
  add_compile_options(/fp:precise)
endif()

# Warnings for our own targets only (never for the packages we consume).
add_library(uvc_warnings INTERFACE)
if(UVC_GNU_LIKE)
  target_compile_options(uvc_warnings INTERFACE -Wall -Wextra $<$<BOOL:${UVC_WERROR}>:-Werror>
    $<$<NOT:$<BOOL:${UVC_OPENMP}>>:-Wno-unknown-pragmas>)  # without OpenMP its pragmas are meant to be ignored
elseif(MSVC)
  target_compile_options(uvc_warnings INTERFACE /W4 $<$<BOOL:${UVC_WERROR}>:/WX>)
endif()

add_subdirectory(libuvc)
if(UVC_BUILD_TOOLS OR UVC_BUILD_DATAGEN)
  add_subdirectory(tools/convert)
endif()
if(UVC_BUILD_DATAGEN OR UVC_BUILD_TOOLS)  # uvc bench generates its sets with data-gen's library
  add_subdirectory(data-gen)
endif()
if(UVC_BUILD_TOOLS)
  add_subdirectory(tools/bench)  # uvc bench, a library the command links
  add_subdirectory(tools/uvc)
  add_subdirectory(tools/experiments)
endif()
if(UVC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(UVC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
