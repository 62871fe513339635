# genzi_pose2d: top-down 2D keypoints for a person box (ViTPose-style heatmap networks; ONNX SimCC/heatmap
# models through OpenCV's dnn module).
genzi_module(pose2d
  SOURCES person_box.cpp estimator.cpp vitpose_processing.cpp mmpose_codec.cpp onnx_top_down.cpp
  TORCH_SOURCES heatmap_top_down_estimator.cpp estimator_loader.cpp
  DEPS genzi_nn genzi_body genzi_lift
)
# OpenCV's dnn module is only this backend's (GenziDeps finds core, imgproc and imgcodecs).
find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
target_link_libraries(genzi_pose2d PUBLIC opencv_dnn opencv_imgproc)
