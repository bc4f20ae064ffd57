# Converters: files in, unit vectors out (and back). Kept out of libuvc so the codec stays light.
add_library(uvc_convert STATIC vector_io.cpp)
target_include_directories(uvc_convert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvc_convert PRIVATE uvc_warnings)
