if(UVC_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()
find_package(glm REQUIRED CONFIG)
include(${PROJECT_SOURCE_DIR}/cmake/uvcXxhash.cmake)
if(NOT TARGET uvc::xxhash)
  message(FATAL_ERROR "xxhash not found (Debian: libxxhash-dev)")
endif()
set(UVC_SHARED ${BUILD_SHARED_LIBS})
if(NOT UVC_SHARED)
  set(UVC_SHARED OFF)
endif()

# The sources compile once, every symbol hidden but the C API's (UVC_API in uvc.h). Two libraries
# are made of these objects: uvc, the public one, and uvc_internal, for the tests and the bench's
# probe, which reach the private headers and hidden functions (never installed).
add_library(uvc_objects OBJECT
  src/api.cpp
  src/codecs.cpp      # the codec table: (layout, codec) -> a codec's check, stats and operations
  src/codec_fixed.cpp
  src/codec_orderfree.cpp
  src/describe.cpp    # names, parameter ranges and version for callers (uvc_quantizer_name, ...)
  src/entropy.cpp
  src/measure.cpp     # uvc_angular_errors: the encoder's own error measure, for callers
  src/rings.cpp
  src/kernels.cpp
  src/container.cpp
  src/morton.cpp
  src/quant_oct.cpp
  src/quant_sf.cpp
  src/windows.cpp
  src/image/image_api.cpp    # the C API of layout 1
  src/image/image_codec.cpp
  src/image/image_file.cpp   # layout 1 in the container
  src/image/lattice.cpp
  src/image/token_coder.cpp  # token stripes (format 1.4)
  src/image/tangent.cpp
  src/image/tiles.cpp        # codec 4: fixed-rate tiles (format 1.2)
  src/cloud/cloud_layout.cpp  # the cloud layout (SPEC.md section 24) and its C API
  src/cloud/cloud_api.cpp
  src/cloud/cloud_codec.cpp
  src/cloud/knn.cpp
  src/cloud/normals.cpp
  src/cloud/octree.cpp
  src/cloud/positions.cpp
  src/cloud/property.cpp
)
set_target_properties(uvc_objects PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_definitions(uvc_objects PRIVATE UVC_BUILDING $<$<BOOL:${UVC_SHARED}>:UVC_SHARED>)
target_include_directories(uvc_objects PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
# glm and xxhash are build-time details: neither appears in the public header.
get_target_property(UVC_GLM_INCLUDE glm::glm INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(uvc_objects SYSTEM PUBLIC ${UVC_GLM_INCLUDE})
set(UVC_PRIVATE_LIBS uvc::xxhash)
if(UVC_OPENMP)
  list(APPEND UVC_PRIVATE_LIBS OpenMP::OpenMP_CXX)
endif()
target_link_libraries(uvc_objects PRIVATE ${UVC_PRIVATE_LIBS} uvc_warnings)
# The batch kernels must vectorize: no errno from sqrt, no trapping-math barrier to if-conversion
# (neither changes any rounding).
if(UVC_GNU_LIKE)
  set_source_files_properties(src/kernels.cpp src/rings.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
  # The image codec's stripe loops: the same (its square roots need no errno branch).
  set_source_files_properties(src/image/tangent.cpp src/image/lattice.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
  # The cloud codec's decoder recomputes the encoder's predictions: no contraction into FMA, so
  # every build rounds them alike.
  set_source_files_properties(src/cloud/normals.cpp src/cloud/knn.cpp src/cloud/positions.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()

add_library(uvc $<TARGET_OBJECTS:uvc_objects>)
add_library(uvc::uvc ALIAS uvc)
target_include_directories(uvc PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(uvc PRIVATE ${UVC_PRIVATE_LIBS})
if(UVC_SHARED)
  target_compile_definitions(uvc INTERFACE UVC_SHARED)  # dllimport on Windows; nothing elsewhere
endif()
set_target_properties(uvc PROPERTIES LINKER_LANGUAGE CXX VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# A shared libuvc exports the C API only (uvc.map says why a script besides hidden visibility).
function(uvc_export_c_api_only target)
  if(UVC_GNU_LIKE AND NOT APPLE AND NOT WIN32)
    target_link_options(${target} PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/uvc.map")
    set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uvc.map)
  endif()
endfunction()
if(UVC_SHARED)
  uvc_export_c_api_only(uvc)
endif()

# Not the public surface: the private headers and every hidden symbol, for tests and the bench's
# probe only (see tools/bench/probe/).
add_library(uvc_internal STATIC)
target_link_libraries(uvc_internal PUBLIC uvc_objects ${UVC_PRIVATE_LIBS})  # the objects, their include paths
set_target_properties(uvc_internal PROPERTIES LINKER_LANGUAGE CXX)

# What a shared libuvc exports, checked by tests/abi/exports.sh: uvc itself when shared, else the
# same objects linked as a shared library for the test only (linking is all it costs).
set(UVC_EXPORTS_TARGET uvc)
if(NOT UVC_SHARED AND UVC_BUILD_TESTS)
  add_library(uvc_exports SHARED $<TARGET_OBJECTS:uvc_objects>)
  target_link_libraries(uvc_exports PRIVATE ${UVC_PRIVATE_LIBS})
  set_target_properties(uvc_exports PROPERTIES LINKER_LANGUAGE CXX)
  uvc_export_c_api_only(uvc_exports)
  set(UVC_EXPORTS_TARGET uvc_exports)
endif()
set(UVC_EXPORTS_TARGET ${UVC_EXPORTS_TARGET} PARENT_SCOPE)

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
  ${PROJECT_SOURCE_DIR}/cmake/uvcXxhash.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvc)
