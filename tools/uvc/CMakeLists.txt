find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)

# The subcommands as a library, so tests can drive them without a process. They use libuvc's
# public API (uvc/uvc.h) only; uvc bench is tools/bench's library.
add_library(uvc_cli STATIC commands.cpp image_commands.cpp cloud_commands.cpp)
target_include_directories(uvc_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvc_cli PUBLIC uvc::uvc uvc_convert PRIVATE nlohmann_json::nlohmann_json uvc_warnings)

add_executable(uvc_tool main.cpp)
set_target_properties(uvc_tool PROPERTIES OUTPUT_NAME uvc)
target_link_libraries(uvc_tool PRIVATE uvc_cli uvc_bench CLI11::CLI11 uvc_warnings)
install(TARGETS uvc_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
