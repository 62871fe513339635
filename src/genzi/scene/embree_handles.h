#pragma once
// Embree 3 handles owned by RAII: every user of the C API (the scene's RayIndex, the body's self-collision search)
// holds its device, scenes and geometries in these.
#include <embree3/rtcore.h>

#include <memory>

namespace genzi::scene {

struct EmbreeDeviceDeleter {
  void operator()(RTCDeviceTy* device) const { rtcReleaseDevice(device); }
};
struct EmbreeSceneDeleter {
  void operator()(RTCSceneTy* scene) const { rtcReleaseScene(scene); }
};
struct EmbreeGeometryDeleter {
  void operator()(RTCGeometryTy* geometry) const { rtcReleaseGeometry(geometry); }
};
using EmbreeDevice = std::unique_ptr<RTCDeviceTy, EmbreeDeviceDeleter>;
using EmbreeScene = std::unique_ptr<RTCSceneTy, EmbreeSceneDeleter>;
using EmbreeGeometry = std::unique_ptr<RTCGeometryTy, EmbreeGeometryDeleter>;

}  // namespace genzi::scene
