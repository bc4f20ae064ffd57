find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test_*.cpp file in this folder; each links the library's internals (tests
# reach the private headers and hidden functions) and what else it names below. A test whose
# part of the project is not configured is not built (a library-only build runs the rest).
set(UVC_TEST_NEEDS_test_bench uvc_bench)
set(UVC_TEST_NEEDS_test_convert uvc_cli)
set(UVC_TEST_NEEDS_test_datagen uvc_datagen_lib uvc_convert)
set(UVC_TEST_NEEDS_test_image_cli uvc_cli)
set(UVC_TEST_NEEDS_test_cloud_datagen uvc_datagen_lib)
set(UVC_TEST_NEEDS_test_cloud_convert uvc_convert)
set(UVC_TEST_NEEDS_test_bench_layouts uvc_bench)
file(GLOB UVC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
set(UVC_TESTS_LEFT_OUT "")
foreach(src ${UVC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  set(needs ${UVC_TEST_NEEDS_${name}})
  set(missing "")
  foreach(t ${needs})
    if(NOT TARGET ${t})
      list(APPEND missing ${t})
    endif()
  endforeach()
  if(missing)
    list(APPEND UVC_TESTS_LEFT_OUT "${name} (needs ${missing})")
    continue()
  endif()
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE uvc_internal ${needs} GTest::gtest_main uvc_warnings)
  if(name STREQUAL "test_datagen")
    target_compile_definitions(${name} PRIVATE UVC_HAVE_DATAGEN=1)
  endif()
  target_compile_definitions(${name} PRIVATE UVC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" UVC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "UVC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()
if(UVC_TESTS_LEFT_OUT)
  message(STATUS "uvc tests not built in this configuration: ${UVC_TESTS_LEFT_OUT}")
endif()

# The public surface (tests/abi): uvc.h compiled and used as C, and a shared libuvc exporting
# exactly the UVC_API functions of uvc.h.
add_executable(test_c_api abi/c_api.c)
set_target_properties(test_c_api PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(test_c_api PRIVATE uvc::uvc uvc_warnings)
add_test(NAME abi.c_api COMMAND test_c_api)
if(UVC_GNU_LIKE AND NOT WIN32)
  add_test(NAME abi.exports COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/abi/exports.sh
    $<TARGET_FILE:${UVC_EXPORTS_TARGET}> ${PROJECT_SOURCE_DIR}/libuvc/include/uvc/uvc.h)
endif()

# Shell tests of the command line (exit codes, messages, no partial output).
file(GLOB UVC_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${UVC_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  if(TARGET uvc_tool OR name STREQUAL "install")  # the installed package needs no command line
    add_test(NAME cli.${name} COMMAND bash ${script})
    set_tests_properties(cli.${name} PROPERTIES ENVIRONMENT
      "UVC=$<$<TARGET_EXISTS:uvc_tool>:$<TARGET_FILE:uvc_tool>>;UVC_DATAGEN=$<$<TARGET_EXISTS:uvc_datagen>:$<TARGET_FILE:uvc_datagen>>;UVC_SOURCE_DIR=${PROJECT_SOURCE_DIR};UVC_BUILD_DIR=${PROJECT_BINARY_DIR}")
  endif()
endforeach()

add_subdirectory(fuzz)  # fuzz targets: the corpus replay in every test run (fuzz/CMakeLists.txt)
