find_package(GTest REQUIRED)
find_package(glm REQUIRED CONFIG)
include(GoogleTest)

# One executable per test_*.cpp file in this folder; each links the library's internals (tests
# reach the private headers) and, when built, the CLI's library.
file(GLOB UVC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${UVC_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/libuvc/src ${CMAKE_CURRENT_SOURCE_DIR})
  get_target_property(glm_inc glm::glm INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(${name} SYSTEM PRIVATE ${glm_inc})
  target_link_libraries(${name} PRIVATE uvc::uvc GTest::gtest_main uvc_warnings)
  if(TARGET uvc_cli)
    target_link_libraries(${name} PRIVATE uvc_cli)
  endif()
  if(TARGET uvc_datagen_lib)
    target_link_libraries(${name} PRIVATE uvc_datagen_lib)
    target_compile_definitions(${name} PRIVATE UVC_HAVE_DATAGEN=1)
  endif()
  target_compile_definitions(${name} PRIVATE UVC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" UVC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "UVC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()

# Shell tests of the command line (exit codes, messages, no partial output).
file(GLOB UVC_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
if(TARGET uvc_tool)
  foreach(script ${UVC_CLI_TESTS})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME cli.${name} COMMAND bash ${script})
    set_tests_properties(cli.${name} PROPERTIES ENVIRONMENT
      "UVC=$<TARGET_FILE:uvc_tool>;UVC_DATAGEN=$<$<TARGET_EXISTS:uvc_datagen>:$<TARGET_FILE:uvc_datagen>>;UVC_SOURCE_DIR=${PROJECT_SOURCE_DIR};UVC_BUILD_DIR=${PROJECT_BINARY_DIR}")
  endforeach()
endif()

add_subdirectory(fuzz)  # fuzz targets: the corpus replay in every test run (fuzz/CMakeLists.txt)
