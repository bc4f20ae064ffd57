find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# The subcommands as a library, so tests can drive them without a process.
add_library(uvc_cli STATIC bench.cpp commands.cpp error_stats.cpp)
target_include_directories(uvc_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvc_cli PUBLIC uvc::uvc uvc_convert PRIVATE uvc_datagen_lib nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX uvc_warnings)

add_executable(uvc_tool main.cpp)
set_target_properties(uvc_tool PROPERTIES OUTPUT_NAME uvc)
target_link_libraries(uvc_tool PRIVATE uvc_cli CLI11::CLI11 uvc_warnings)
install(TARGETS uvc_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
