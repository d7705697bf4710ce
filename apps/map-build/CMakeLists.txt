find_package(nlohmann_json REQUIRED)
add_executable(map-build
  Cli.cpp
  CloudFolderSource.cpp
  CloudFragments.cpp
  Config.cpp
  Executors.cpp
  Input.cpp
  Interrupt.cpp
  MapSet.cpp
  MapSetTiles.cpp
  OutputCommit.cpp
  Planner.cpp
  PosedFrames.cpp
  Progress.cpp
  RawlogSource.cpp
  ScanGraphSource.cpp
  Run.cpp
  TilePlan.cpp
  TileSteps.cpp
  main.cpp)
target_link_libraries(map-build PRIVATE
  rangemap::integration rangemap::maps_io rangemap::observation_io CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(map-build PRIVATE RANGEMAP_VERSION="${PROJECT_VERSION}")
rangemap_set_warnings(map-build)
install(TARGETS map-build RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
