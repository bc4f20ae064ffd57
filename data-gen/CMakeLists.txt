# uvc-datagen: seeded, platform-independent test sets of unit vectors (see README.md).
find_package(CLI11 REQUIRED CONFIG)
include(GNUInstallDirs)

# The generators as a library, so tests call them directly.
add_library(uvc_datagen_lib STATIC generators.cpp normal_maps.cpp clouds.cpp)
target_include_directories(uvc_datagen_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Reproducibility needs IEEE rounding of every operation: no FMA contraction (also set globally by
# the root project; repeated here so the library keeps it wherever it is built).
if(UVC_GNU_LIKE)
  target_compile_options(uvc_datagen_lib PRIVATE -ffp-contract=off)
endif()
target_link_libraries(uvc_datagen_lib PRIVATE uvc_warnings)

add_executable(uvc_datagen main.cpp)
set_target_properties(uvc_datagen PROPERTIES OUTPUT_NAME uvc-datagen)
target_link_libraries(uvc_datagen PRIVATE uvc_datagen_lib uvc_convert CLI11::CLI11 uvc_warnings)
install(TARGETS uvc_datagen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
