# An outside project using the installed fpeg package (tests/test_install.sh):
#   cmake -S tests/data/install -B B -DCMAKE_PREFIX_PATH=PREFIX
cmake_minimum_required(VERSION 3.25)
project(fpeg_consumer LANGUAGES C)
find_package(fpeg REQUIRED)
add_executable(run_otto_shared run_otto.c)
target_link_libraries(run_otto_shared PRIVATE fpeg::fpeg)
add_executable(run_otto_static run_otto.c)
target_link_libraries(run_otto_static PRIVATE fpeg::fpeg_static)
