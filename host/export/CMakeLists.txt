bodybooth_library(bodybooth_export
  SOURCES mesh.cpp vrml.cpp preview.cpp texture.cpp skin.cpp gltf.cpp x3d.cpp
  DEPS bodybooth_recon bodybooth_camera bodybooth::opencv opencv_stitching Eigen3::Eigen
       PRIVATE nlohmann_json::nlohmann_json)
