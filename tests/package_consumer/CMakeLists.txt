# A project outside rdmesh's build that uses the installed package, as a user's would:
#   cmake --install build --prefix P
#   cmake -S tests/package_consumer -B consumer -DCMAKE_PREFIX_PATH=P && cmake --build consumer
# scripts/package-check.sh does this and runs the result.
cmake_minimum_required(VERSION 3.20)
project(rdmesh_package_consumer LANGUAGES CXX)

find_package(rdmesh 0.1 CONFIG REQUIRED)

add_executable(rdmesh_package_consumer main.cpp)
target_link_libraries(rdmesh_package_consumer PRIVATE rdmesh::rdmesh)
