cmake_minimum_required(VERSION 3.18)
project(kessler LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -march=x86-64-v2 -DNDEBUG")

find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(HDF5_MPI_INCLUDE hdf5.h PATHS /usr/include/hdf5/openmpi REQUIRED NO_DEFAULT_PATH)
find_library(HDF5_MPI_LIB NAMES hdf5_openmpi hdf5 PATHS /usr/lib/x86_64-linux-gnu/hdf5/openmpi /usr/lib/x86_64-linux-gnu REQUIRED)
find_path(METIS_INCLUDE metis.h REQUIRED)
find_library(METIS_LIB metis REQUIRED)

# Pointwise physics: plain C++ (Eigen), no PETSc. Unit tests link only this.
file(GLOB KESSLER_PHYSICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/physics/*.cpp)
add_library(kessler_physics STATIC ${KESSLER_PHYSICS_SOURCES})
target_include_directories(kessler_physics PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_link_libraries(kessler_physics PUBLIC Eigen3::Eigen)

# The application: PETSc objects at the edges (state, TS, swarm, output).
file(GLOB KESSLER_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/app/*.cpp)
add_library(kessler_app STATIC ${KESSLER_APP_SOURCES})
target_include_directories(kessler_app PUBLIC ${CMAKE_SOURCE_DIR}/include ${HDF5_MPI_INCLUDE} ${METIS_INCLUDE})
target_link_libraries(kessler_app PUBLIC kessler_physics PkgConfig::PETSC MPI::MPI_C MPI::MPI_CXX ${HDF5_MPI_LIB} ${METIS_LIB})

add_executable(kessler ${CMAKE_SOURCE_DIR}/src/main.cpp)
target_link_libraries(kessler PRIVATE kessler_app)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
