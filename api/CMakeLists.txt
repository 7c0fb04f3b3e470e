# The embedding API (procsdf/procsdf.h): scene builder, renderer facade, live session (its program
# builds run on a thread of their own), frame tracks. Installed with core and vk_backend as
# procsdf::procsdf (cmake/ProcsdfInstall.cmake).
add_library(procsdf_api STATIC src/procsdf.cpp src/live_session.cpp src/program_worker.cpp)
add_library(procsdf::procsdf ALIAS procsdf_api)
target_include_directories(procsdf_api PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(procsdf_api PUBLIC procsdf_vk procsdf_core Threads::Threads)
target_compile_features(procsdf_api PUBLIC cxx_std_20)  # as core's: what the installed headers need
set_target_properties(procsdf_api PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME procsdf)
