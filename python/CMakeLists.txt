# The Python module `gv` (pybind11) over libgv: decode to NumPy arrays, encode from them, evaluate.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 REQUIRED CONFIG)
pybind11_add_module(gv_python gv.cpp)
set_target_properties(gv_python PROPERTIES OUTPUT_NAME gv)
target_link_libraries(gv_python PRIVATE gv_lib)
# Installed beside the other site packages of the prefix; finds libgv two folders up.
set(GV_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
set_target_properties(gv_python PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
install(TARGETS gv_python LIBRARY DESTINATION ${GV_PYTHON_DIR})
set(GV_PYTHON_DIR ${GV_PYTHON_DIR} PARENT_SCOPE)
