find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(glm REQUIRED CONFIG)
find_path(UVC_XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_library(UVC_XXHASH_LIBRARY NAMES xxhash REQUIRED)

add_library(uvc
  src/api.cpp
  src/codec_fixed.cpp
  src/codec_multiset.cpp
  src/entropy.cpp
  src/rings.cpp
  src/kernels.cpp
  src/container.cpp
  src/morton.cpp
  src/quant_oct.cpp
  src/quant_sf.cpp
  src/windows.cpp
  src/image/image_codec.cpp
  src/image/lattice.cpp
  src/image/tangent.cpp
)
add_library(uvc::uvc ALIAS uvc)
target_include_directories(uvc
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# glm and xxhash are build-time details: neither appears in the public header.
get_target_property(UVC_GLM_INCLUDE glm::glm INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(uvc SYSTEM PRIVATE ${UVC_GLM_INCLUDE} ${UVC_XXHASH_INCLUDE_DIR})
target_link_libraries(uvc PRIVATE OpenMP::OpenMP_CXX ${UVC_XXHASH_LIBRARY} $<BUILD_INTERFACE:uvc_warnings>)
# No FMA contraction: the encoder's error check and the decoder must round identically.
target_compile_options(uvc PRIVATE -ffp-contract=off)
set_target_properties(uvc PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS uvc EXPORT uvcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/uvc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT uvcTargets NAMESPACE uvc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvc)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/uvcConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/uvcConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/uvcConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/uvcConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/uvcConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvc)
# The batch kernels must vectorize: no errno from sqrt, no trapping-math barrier to if-conversion
# (neither changes any rounding).
set_source_files_properties(src/kernels.cpp src/rings.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
