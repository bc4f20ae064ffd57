# Measurement tools for design work (not installed): docs/image-codec.md's figures come from here.
find_package(glm REQUIRED CONFIG)
add_executable(uvc_image_bench image_bench.cpp)
target_include_directories(uvc_image_bench PRIVATE ${PROJECT_SOURCE_DIR}/libuvc/src)
get_target_property(UVC_EXP_GLM_INCLUDE glm::glm INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(uvc_image_bench SYSTEM PRIVATE ${UVC_EXP_GLM_INCLUDE})
target_link_libraries(uvc_image_bench PRIVATE uvc::uvc uvc_warnings)
# docs/cloud-codec.md's figures: the cloud codec on raw arrays against Draco's (tools/experiments/cloud_measure.py)
add_executable(uvc_cloud_bench cloud_bench.cpp)
target_link_libraries(uvc_cloud_bench PRIVATE uvc_internal uvc_warnings)
# docs/image-codec.md's decode speed table: uvc_image_decode against libpng on the oct8 PNG
# (tools/experiments/image_speed_ab.py runs a before and an after build alternately).
find_package(PNG)
if(PNG_FOUND)
  add_executable(uvc_image_speed image_speed.cpp)
  target_include_directories(uvc_image_speed PRIVATE ${PROJECT_SOURCE_DIR}/libuvc/src)
  target_link_libraries(uvc_image_speed PRIVATE uvc::uvc uvc_datagen_lib PNG::PNG uvc_warnings)
endif()
# SPEC.md 25.7's figures: fixed-rate tiles against plain per-pixel oct on data-gen's maps
add_executable(uvc_tiles_measure tiles_measure.cpp)
target_link_libraries(uvc_tiles_measure PRIVATE uvc_internal uvc_datagen_lib uvc_warnings)
# docs/cloud-codec.md's positions figures: Morton differences against the octree, in turns
add_executable(uvc_positions_bench positions_bench.cpp)
target_link_libraries(uvc_positions_bench PRIVATE uvc_internal uvc_warnings)
