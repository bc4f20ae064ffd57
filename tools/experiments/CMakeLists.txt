# Measurement tools for design work (not installed): docs/image-codec.md's figures come from here.
find_package(glm REQUIRED CONFIG)
add_executable(uvc_image_bench image_bench.cpp)
target_include_directories(uvc_image_bench PRIVATE ${PROJECT_SOURCE_DIR}/libuvc/src)
get_target_property(UVC_EXP_GLM_INCLUDE glm::glm INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(uvc_image_bench SYSTEM PRIVATE ${UVC_EXP_GLM_INCLUDE})
target_link_libraries(uvc_image_bench PRIVATE uvc::uvc uvc_warnings)
