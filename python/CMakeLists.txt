# The Python module rdmesh._rdmesh (pybind11 from Debian: pybind11-dev). Built by setup.py
# (`pip install --no-build-isolation .`), which passes the interpreter as Python_EXECUTABLE;
# FindPython then takes its headers, never the first python3 on PATH.
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_rdmesh MODULE src/module.cpp)
target_link_libraries(_rdmesh PRIVATE rdmesh_report rdmesh::pipeline rdmesh::core
                      rdmesh::verify rdmesh::oracle_implicit rdmesh::tetgen
                      nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(_rdmesh PRIVATE ${RDMESH_WARNINGS})
