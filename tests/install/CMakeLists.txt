# A program outside gv's tree that uses the installed package: find_package(gv) and gv::gv.
# Built by tests/install_test.cmake against a fresh install (and again with pkg-config).
cmake_minimum_required(VERSION 3.25)
project(gv_example LANGUAGES CXX)
find_package(gv 0.1 REQUIRED)
add_executable(decode_md5 decode_md5.cpp)
target_link_libraries(decode_md5 PRIVATE gv::gv)
