# A program that uses SimModHeli as an installed C++ library.
#   cmake -S examples/cpp -B build/example -DCMAKE_PREFIX_PATH=<install prefix>
cmake_minimum_required(VERSION 3.18)
project(simmodheli_example LANGUAGES CXX)
find_package(simmodheli CONFIG REQUIRED)
add_executable(simmodheli_example main.cpp)
target_link_libraries(simmodheli_example PRIVATE simmodheli::simmodheli)
# A Monte Carlo batch on the thread pool (simmodheli::run_batch), bit-identical to serial.
add_executable(simmodheli_monte_carlo monte_carlo.cpp)
target_link_libraries(simmodheli_monte_carlo PRIVATE simmodheli::simmodheli)
