# A program that needs planning alone: it asks for the planning component, so
# find_package() looks for neither Ceres nor an LP solver, and the program
# links neither (scripts/test.sh configures it with those packages disabled and
# reads the libraries it needs).
cmake_minimum_required(VERSION 3.25)
project(BellmanPlanningOnly LANGUAGES CXX)

find_package(Bellman 0.1 REQUIRED COMPONENTS planning)

add_executable(plan_inventory plan_inventory.cc ../inventory.cc)
target_include_directories(plan_inventory PRIVATE ..)
target_link_libraries(plan_inventory PRIVATE Bellman::planning)
