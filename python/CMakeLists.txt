# uvcodec._core: the nanobind extension over libuvc's public C API (uvc.h), linked to the static
# libuvc of this tree. nanobind rather than pybind11: its ndarray type states dtype, shape and
# contiguity in the signature and never copies when told not to convert, and its calls cost
# several times less, which is what keeps the module's overhead small next to the codec.
get_target_property(UVC_LIBRARY_TYPE uvc TYPE)
if(NOT UVC_LIBRARY_TYPE STREQUAL "STATIC_LIBRARY")
  message(FATAL_ERROR "UVC_BUILD_PYTHON links libuvc statically: configure with BUILD_SHARED_LIBS=OFF")
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)  # the thread count of one decode call
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT RESULT_VARIABLE UVC_NANOBIND_FOUND)
if(NOT UVC_NANOBIND_FOUND EQUAL 0)
  message(FATAL_ERROR "UVC_BUILD_PYTHON needs nanobind for ${Python_EXECUTABLE} (pip install nanobind), or use pip install .")
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_core NB_STATIC src/module.cpp)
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
