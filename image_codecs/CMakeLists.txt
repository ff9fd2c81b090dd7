# OpenCV's image codecs behind a module the programs load on first use (core/image_codec.h),
# beside the executables (bin/), so that only the commands that read or write images pay
# for imgcodecs' hundred libraries.
add_library(hslam_image_codecs MODULE image_codecs_module.cpp)
target_include_directories(hslam_image_codecs SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(hslam_image_codecs PRIVATE ${OPENCV_imgcodecs_LIBRARY}
                      ${OPENCV_core_LIBRARY})
set_target_properties(hslam_image_codecs PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
