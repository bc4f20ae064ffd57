cmake_minimum_required(VERSION 3.20)
# C is enabled because zfp's CMake config (used by the benchmark peers) needs it.
project(uvc VERSION 0.1.0 LANGUAGES C CXX)

set(UVC_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(UVC_TOP_LEVEL ON)
endif()

option(UVC_BUILD_TOOLS "Build the uvc command line tool and the converters" ${UVC_TOP_LEVEL})
option(UVC_BUILD_DATAGEN "Build uvc-datagen, the seeded test-data generator" ${UVC_TOP_LEVEL})
option(UVC_BUILD_TESTS "Build the tests (ctest)" ${UVC_TOP_LEVEL})
option(UVC_WERROR "Treat compiler warnings as errors" OFF)
option(UVC_BUILD_PYTHON "Build the Python module uvcodec (nanobind; what pip install . turns on)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(UVC_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(UVC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# Same rounding in every target: no FMA contraction (the encoder's error check must match decoders).
add_compile_options(-ffp-contract=off)

# Warnings for our own targets only (never for the packages we consume).
add_library(uvc_warnings INTERFACE)
target_compile_options(uvc_warnings INTERFACE -Wall -Wextra $<$<BOOL:${UVC_WERROR}>:-Werror>)

add_subdirectory(libuvc)
if(UVC_BUILD_TOOLS OR UVC_BUILD_DATAGEN)
  add_subdirectory(tools/convert)
endif()
if(UVC_BUILD_DATAGEN OR UVC_BUILD_TOOLS)  # uvc bench generates its sets with data-gen's library
  add_subdirectory(data-gen)
endif()
if(UVC_BUILD_TOOLS)
  add_subdirectory(tools/uvc)
endif()
if(UVC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(UVC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
