# Converters: files in, unit vectors out (and back). Kept out of libuvc so the codec stays light.
#
# Vector files (.f32, .npy) need nothing else. Normal maps (OpenImageIO) and point clouds (Open3D)
# are read by two loadable modules, uvc_images.so and uvc_clouds.so, which the converters open on
# first use: OpenImageIO brings in some 260 shared libraries, bound at load time, costing about
# 0.3 s at every process start that every uvc and uvc-datagen run and every test would otherwise
# pay (see formats_api.hpp). UVC_CONVERT_MODULE=OFF links that code into uvc_convert instead
# (whatever links uvc_convert then links both packages).
include(GNUInstallDirs)
option(UVC_CONVERT_MODULE "Load OpenImageIO and Open3D from modules on first use (else link them)" ON)

# Debian's OpenImageIO 2.4 config lists /usr/include/opencv4 among its include directories (so
# libopencv-dev must be installed) and finds Imath itself; Open3D's config finds Eigen3 and fmt.
find_package(OpenImageIO CONFIG REQUIRED)
find_package(Open3D CONFIG REQUIRED)

set(UVC_FORMATS_TAG "uvc ${PROJECT_VERSION} formats api 1, ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")

add_library(uvc_convert STATIC vector_bytes.cpp vector_io.cpp sources.cpp image_io.cpp heatmap.cpp pointcloud_io.cpp cloud_data.cpp cloud_codec.cpp
                               formats_loader.cpp)
target_include_directories(uvc_convert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvc_convert PUBLIC uvc PRIVATE uvc_warnings)
target_compile_definitions(uvc_convert PRIVATE "UVC_FORMATS_TAG=\"${UVC_FORMATS_TAG}\"")

if(UVC_CONVERT_MODULE)
  set(UVC_MODULE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/uvc)
  file(RELATIVE_PATH UVC_MODULE_INSTALL_REL ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_PREFIX}/${UVC_MODULE_INSTALL_DIR})
  foreach(m images clouds)
    add_library(uvc_${m} MODULE formats_${m}.cpp)
    set_target_properties(uvc_${m} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
    target_compile_definitions(uvc_${m} PRIVATE "UVC_FORMATS_TAG=\"${UVC_FORMATS_TAG}\"")
    target_link_libraries(uvc_${m} PRIVATE uvc_warnings)
    install(TARGETS uvc_${m} LIBRARY DESTINATION ${UVC_MODULE_INSTALL_DIR})
    add_dependencies(uvc_convert uvc_${m})  # whatever links the converters gets modules to load
  endforeach()
  target_link_libraries(uvc_images PRIVATE OpenImageIO::OpenImageIO)
  target_link_libraries(uvc_clouds PRIVATE Open3D::Open3D)
  file(RELATIVE_PATH UVC_MODULE_LIB_REL ${CMAKE_INSTALL_FULL_LIBDIR} ${CMAKE_INSTALL_PREFIX}/${UVC_MODULE_INSTALL_DIR})
  target_compile_definitions(uvc_convert PRIVATE UVC_CONVERT_MODULE=1 "UVC_MODULE_INSTALL_REL=\"${UVC_MODULE_INSTALL_REL}\""
                                                 "UVC_MODULE_LIB_REL=\"${UVC_MODULE_LIB_REL}\""
                                                 "UVC_MODULE_BUILD_DIR=\"$<TARGET_FILE_DIR:uvc_images>\"")
  target_link_libraries(uvc_convert PRIVATE ${CMAKE_DL_LIBS})
else()
  # Linked into a static library, the packages' targets are named again wherever uvc_convert is
  # linked (tools/uvc, data-gen, tests), and imported targets are only visible below the folder that
  # found them: Open3D::Open3D's INTERFACE_LINK_OPTIONS ($<TARGET_PROPERTY:Open3D::Open3D,TYPE>)
  # then fails to generate, and OpenImageIO's $<TARGET_NAME_IF_EXISTS:Imath::...> silently drops
  # Imath. So make them global (find_package(... GLOBAL) needs CMake 3.24).
  foreach(t OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util Imath::Imath Imath::ImathConfig Imath::Half
            Open3D::Open3D Open3D::3rdparty_eigen3 Open3D::3rdparty_fmt Eigen3::Eigen fmt::fmt fmt::fmt-header-only)
    if(TARGET ${t})
      get_target_property(global ${t} IMPORTED_GLOBAL)
      if(NOT global)
        set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
      endif()
    endif()
  endforeach()
  target_sources(uvc_convert PRIVATE formats_images.cpp formats_clouds.cpp)
  target_compile_definitions(uvc_convert PRIVATE UVC_CONVERT_MODULE=0)
  target_link_libraries(uvc_convert PRIVATE OpenImageIO::OpenImageIO Open3D::Open3D)
endif()

# uvc::convert, the installed library for pipelines (include/uvc/convert.hpp; README.md). Shared:
# the module loader finds <libdir>/uvc beside the library's own file (dladdr), wherever the
# package is installed or moved, and a consumer needs neither OpenImageIO nor Open3D to build or
# link (a static archive would carry both, or the modules' path from build time). It exports
# uvc::convert's functions only: the converters and the libuvc it links are hidden inside.
add_library(uvc_convert_shared SHARED convert.cpp)
add_library(uvc::convert ALIAS uvc_convert_shared)
set_target_properties(uvc_convert_shared PROPERTIES OUTPUT_NAME uvcconvert EXPORT_NAME convert VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR} CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON INSTALL_RPATH "$ORIGIN")
target_include_directories(uvc_convert_shared PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(uvc_convert_shared PUBLIC uvc PRIVATE uvc_convert uvc_warnings)
if(UVC_GNU_LIKE AND NOT APPLE)
  target_link_options(uvc_convert_shared PRIVATE "LINKER:--exclude-libs,ALL")
endif()
install(TARGETS uvc_convert_shared EXPORT uvcTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES include/uvc/convert.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/uvc)
