# uvcodec._core: the pybind11 extension over libuvc's public C API (uvc.h), linked to the static
# libuvc of this tree. pybind11 rather than nanobind: Debian ships it (pybind11-dev), so the module
# builds and is tested (tools/scripts/test.sh) with no package index; nanobind would need PyPI.
# pip install . gets pybind11 from PyPI instead (pyproject.toml), for this same code.
get_target_property(UVC_LIBRARY_TYPE uvc TYPE)
if(NOT UVC_LIBRARY_TYPE STREQUAL "STATIC_LIBRARY")
  message(FATAL_ERROR "UVC_BUILD_PYTHON links libuvc statically: configure with BUILD_SHARED_LIBS=OFF")
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)  # the thread count of one decode call
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
# Debian's /usr/lib/cmake/pybind11, or PyPI's in pip's build environment; else ask the interpreter.
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE pybind11_DIR ERROR_QUIET)
  find_package(pybind11 2.10 CONFIG)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "UVC_BUILD_PYTHON needs pybind11 >= 2.10 for ${Python_EXECUTABLE} (Debian: pybind11-dev), or use pip install .")
  endif()
endif()

pybind11_add_module(_core MODULE src/module.cpp src/image.cpp src/cloud.cpp)
target_link_libraries(_core PRIVATE uvc::uvc OpenMP::OpenMP_CXX uvc_warnings)
install(TARGETS _core LIBRARY DESTINATION uvcodec COMPONENT python)

# A build-tree package for PYTHONPATH=<build>/python: the module beside links to the sources.
file(GLOB UVC_PY_SOURCES LIST_DIRECTORIES false CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uvcodec/*)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/uvcodec)
foreach(f ${UVC_PY_SOURCES})
  get_filename_component(name ${f} NAME)
  file(CREATE_LINK ${f} ${CMAKE_CURRENT_BINARY_DIR}/uvcodec/${name} SYMBOLIC COPY_ON_ERROR)
endforeach()
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/uvcodec)
