# uvc bench as a library (linked into the uvc command as its bench subcommand, and into
# tests/test_bench.cpp): against the public API (uvc/uvc.h) only, plus the probe for the library's
# internals that the stability sweep measures (probe/probe.hpp says why).
find_package(nlohmann_json REQUIRED CONFIG)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(glm REQUIRED CONFIG)

add_library(uvc_bench STATIC
  bench.cpp           # measurement of one configuration, tables, charts, uvc bench --paper
  bench_sweep.cpp     # uvc bench [input]: the sweep and the peers on the same vectors
  bench_peers.cpp     # the peers: meshoptimizer, Draco, zfp, LZ4, zstd
  bench_stability.cpp # uvc bench --stability: where each method breaks
  bench_layouts.cpp   # uvc bench --images / --clouds: the 1.1 layouts against their peers
  bench_image_peers.cpp  # the image peers: PNG, JPEG XL, OpenEXR, BC5
)
target_include_directories(uvc_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(uvc_bench PUBLIC uvc::uvc uvc_convert PRIVATE uvc_bench_probe uvc_datagen_lib nlohmann_json::nlohmann_json
  OpenMP::OpenMP_CXX uvc_warnings)
get_target_property(UVC_BENCH_GLM_INCLUDE glm::glm INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(uvc_bench SYSTEM PRIVATE ${UVC_BENCH_GLM_INCLUDE})  # the stability sets' geometry

# The probe: the one bench source that reaches libuvc's private headers (uvc_internal, never
# installed); its header passes plain types only.
add_library(uvc_bench_probe STATIC probe/probe.cpp)
target_link_libraries(uvc_bench_probe PRIVATE uvc_internal OpenMP::OpenMP_CXX uvc_warnings)

# ---- the benchmark's peers: each is optional; a missing one is reported by uvc bench ----------
find_package(PkgConfig QUIET)
set(UVC_BENCH_PEERS "")

find_package(meshoptimizer CONFIG QUIET)
if(TARGET meshoptimizer::meshoptimizer)
  target_link_libraries(uvc_bench PRIVATE meshoptimizer::meshoptimizer)
  target_compile_definitions(uvc_bench PRIVATE UVC_BENCH_MESHOPT=1)
  list(APPEND UVC_BENCH_PEERS meshoptimizer)
endif()

find_package(draco CONFIG QUIET)
if(TARGET draco::draco)
  target_link_libraries(uvc_bench PRIVATE draco::draco)
  target_compile_definitions(uvc_bench PRIVATE UVC_BENCH_DRACO=1)
  list(APPEND UVC_BENCH_PEERS draco)
endif()

find_package(zfp CONFIG QUIET)  # its config needs the C language (enabled by the root project)
if(TARGET zfp::zfp)
  target_link_libraries(uvc_bench PRIVATE zfp::zfp)
  target_compile_definitions(uvc_bench PRIVATE UVC_BENCH_ZFP=1)
  list(APPEND UVC_BENCH_PEERS zfp)
endif()

find_package(OpenEXR CONFIG QUIET)  # half ZIP / PXR24 / DWAA, the image peers
if(TARGET OpenEXR::OpenEXR)
  target_link_libraries(uvc_bench PRIVATE OpenEXR::OpenEXR)
  target_compile_definitions(uvc_bench PRIVATE UVC_BENCH_OPENEXR=1)
  list(APPEND UVC_BENCH_PEERS openexr)
endif()

# A lossless peer by pkg-config, else by its header and library; defines UVC_BENCH_<NAME>.
function(uvc_bench_lossless_peer name module header library)
  string(TOUPPER ${name} upper)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(UVC_${upper} QUIET IMPORTED_TARGET ${module})
  endif()
  if(TARGET PkgConfig::UVC_${upper})
    target_link_libraries(uvc_bench PRIVATE PkgConfig::UVC_${upper})
  else()
    find_path(UVC_${upper}_INCLUDE ${header})
    find_library(UVC_${upper}_LIBRARY ${library})
    if(NOT UVC_${upper}_INCLUDE OR NOT UVC_${upper}_LIBRARY)
      return()
    endif()
    target_include_directories(uvc_bench SYSTEM PRIVATE ${UVC_${upper}_INCLUDE})
    target_link_libraries(uvc_bench PRIVATE ${UVC_${upper}_LIBRARY})
  endif()
  target_compile_definitions(uvc_bench PRIVATE UVC_BENCH_${upper}=1)
  set(UVC_BENCH_PEERS ${UVC_BENCH_PEERS} ${name} PARENT_SCOPE)
endfunction()
uvc_bench_lossless_peer(lz4 liblz4 lz4.h lz4)
uvc_bench_lossless_peer(png libpng png.h png)  # oct codes in PNG, the image peers
uvc_bench_lossless_peer(zstd libzstd zstd.h zstd)
uvc_bench_lossless_peer(nvtt nvtt nvtt/nvtt.h nvtt)  # BC5 (Debian's libnvtt-dev has no pkg-config file)
# JPEG XL lossless (the image peers): the codec and its thread runner, both by pkg-config.
if(PKG_CONFIG_FOUND)
  pkg_check_modules(UVC_JXL QUIET IMPORTED_TARGET libjxl libjxl_threads)
endif()
if(TARGET PkgConfig::UVC_JXL)
  target_link_libraries(uvc_bench PRIVATE PkgConfig::UVC_JXL)
  target_compile_definitions(uvc_bench PRIVATE UVC_BENCH_JXL=1)
  list(APPEND UVC_BENCH_PEERS jxl)
endif()
message(STATUS "uvc bench peers found: ${UVC_BENCH_PEERS}")

# The chart script: found next to the sources in a build tree, in share/uvc once installed.
include(GNUInstallDirs)
target_compile_definitions(uvc_bench PRIVATE
  UVC_BENCH_CHARTS_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/bench_charts.py"
  UVC_BENCH_CHARTS_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/uvc/bench_charts.py")
install(FILES bench_charts.py DESTINATION ${CMAKE_INSTALL_DATADIR}/uvc)

